"""The numbers behind docs/threads.md's lag and machine checks: one thread against two on the
flood (``bench.scenes.flowing_cave`` 4096x2048, water only), for several lags, and a control
that shares nothing: two independent worlds stepped on two threads at once (what the machine
gives two threads when nothing is shared).

    python tests/measure_threads.py [--lags 2,64,256,1024] [--rules level] [--ticks 8]

Each variant runs ``--ticks`` ticks from a copy of the same world, interleaved over 3 rounds;
prints median ms per tick (for the control: wall time over both worlds' ticks), the process's
CPU ms per tick (every thread), cores got (CPU / wall), the speed-up over one thread, and
whether the final hashes equal one thread's.  A script, not a test: machines are shared.
"""

from __future__ import annotations

import argparse
import os
import statistics
import threading
import time

from inprofundis_tui.bench.scenes import flowing_cave
from inprofundis_tui.simulation import wavefront as WF
from inprofundis_tui.simulation.engine import Simulator, compile_kernels


def one(base, rules, threads, ticks, lag):
    w = base.copy()
    WF.Wavefront.__init__.__defaults__ = (None, lag)  # (band, lag) of every Wavefront
    sim = Simulator(w, rules, threads=threads)
    c0, t0 = time.process_time(), time.perf_counter()
    sim.step(ticks)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return wall / ticks, cpu / ticks, w.state_hash()


def independent(base, rules, ticks):
    ws = [base.copy(), base.copy()]
    th = [threading.Thread(target=lambda w=w: Simulator(w, rules).step(ticks)) for w in ws]
    c0, t0 = time.process_time(), time.perf_counter()
    for t in th:
        t.start()
    for t in th:
        t.join()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return wall / (2 * ticks), cpu / (2 * ticks), ws[0].state_hash()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lags", default="2,64,256,1024")
    ap.add_argument("--rules", default="level")
    ap.add_argument("--ticks", type=int, default=8)
    ap.add_argument("--width", type=int, default=4096)
    ap.add_argument("--height", type=int, default=2048)
    a = ap.parse_args()
    compile_kernels()
    base = flowing_cave(a.width, a.height, seed=1)
    Simulator(base.copy(), a.rules, threads=2).step(2)  # load the row-range kernels
    lags = [int(x) for x in a.lags.split(",")]
    names = ["1 thread"] + [f"2 threads, lag {g}" for g in lags] + ["2 independent worlds"]
    res = {n: [] for n in names}
    for _ in range(3):
        res["1 thread"].append(one(base, a.rules, 1, a.ticks, WF.LAG))
        for g in lags:
            res[f"2 threads, lag {g}"].append(one(base, a.rules, 2, a.ticks, g))
        res["2 independent worlds"].append(independent(base, a.rules, a.ticks))
    WF.Wavefront.__init__.__defaults__ = (None, WF.LAG)
    ref = statistics.median(r[0] for r in res["1 thread"])
    hashes = {r[2] for r in res["1 thread"]}
    for n in names:
        ms = statistics.median(r[0] for r in res[n])
        cpu = statistics.median(r[1] for r in res[n])
        same = {r[2] for r in res[n]} == hashes
        print(f"{n:<22} {1e3 * ms:8.2f} ms/tick  cpu {1e3 * cpu:8.2f}  cores {cpu / ms:4.2f}  "
              f"speed-up {ref / ms:4.2f}  same {same}")
    print(f"load average {os.getloadavg()[0]:.2f}, {a.rules}, {a.width}x{a.height}, "
          f"{a.ticks} ticks a call")


if __name__ == "__main__":
    main()
