"""The costs behind docs/threads.md: a tick of a big flowing cave against what moving the
automaton onto tiles would add (halo rows copied, tiles sent between processes).

    python tests/measure_dist_costs.py [--width 4096] [--height 2048] [--ticks 5]

Prints one line per measurement, medians over a few repeats.  A script, not a test: the
numbers are the machine's, and machines are shared and noisy.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import statistics
import time

import numpy as np

from inprofundis_tui.bench.scenes import flowing_cave
from inprofundis_tui.simulation.engine import Simulator


def median_seconds(fn, repeats: int = 5) -> float:
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return statistics.median(out)


def _echo(conn) -> None:
    while True:
        data = conn.recv_bytes()
        if not data:
            return
        conn.send_bytes(data)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--width", type=int, default=4096)
    ap.add_argument("--height", type=int, default=2048)
    ap.add_argument("--ticks", type=int, default=5)
    a = ap.parse_args()
    w, h = a.width, a.height

    world = flowing_cave(w, h)
    layers = world.cells.shape[0]
    for rules in ("level", "pressure"):
        wd = world.copy()
        sim = Simulator(wd, rules=rules)
        sim.step(2)  # compile / load, and past the first all-awake tick
        sec = median_seconds(lambda: sim.step(a.ticks), repeats=3) / a.ticks
        print(f"tick {w}x{h} flowing ({rules}): {sec * 1e3:.2f} ms "
              f"({w * h / sec:.2e} cell-updates/s)")

    cells = world.cells
    halo = np.empty((layers, 2, w), np.uint8)

    def copy_halo():
        halo[...] = cells[:, h // 2 - 1:h // 2 + 1, :]
    sec = median_seconds(lambda: [copy_halo() for _ in range(1000)]) / 1000
    print(f"copy 2 halo rows x {layers} layers x {w} cells ({halo.nbytes} B): {sec * 1e6:.2f} us")

    ctx = mp.get_context("spawn")
    parent, child = ctx.Pipe()
    proc = ctx.Process(target=_echo, args=(child,))
    proc.start()
    try:
        for label, nbytes in (("halo message", halo.nbytes),
                              ("1024x512 tile", layers * 512 * 1024)):
            payload = bytes(nbytes)
            parent.send_bytes(payload)
            parent.recv_bytes()

            def roundtrip():
                parent.send_bytes(payload)
                parent.recv_bytes()
            sec = median_seconds(lambda: [roundtrip() for _ in range(20)]) / 20
            print(f"pipe round trip, {label} ({nbytes} B): {sec * 1e3:.3f} ms "
                  f"({2 * nbytes / sec / 1e9:.2f} GB/s)")
    finally:
        parent.send_bytes(b"")
        proc.join()


if __name__ == "__main__":
    main()
