"""Where a tick of the bench's "cave with every material, flowing" goes, pass by pass:
``python tests/measure_every_material.py [--rules level] [--ticks 47] [--calls 3]
[--width 1024 --height 512]``.

The scene is ``bench.scenes.with_every_material(generate_cave(1, W, H))``, stepped ``--ticks``
ticks in one ``Simulator.step(count="last")`` call as the bench steps it, ``--calls`` times
from copies of the scene after one warm call; each pass of the tick pipeline is wrapped with a
timer.  Prints, per call, the wall time a tick and each pass's share (ms a tick), and what is
left (the pipeline's own bookkeeping).  Not a test: speed belongs to ``inprofundis bench``.
"""

from __future__ import annotations

import argparse
import time


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rules", default="level")
    ap.add_argument("--ticks", type=int, default=47)
    ap.add_argument("--calls", type=int, default=3)
    ap.add_argument("--width", type=int, default=1024)
    ap.add_argument("--height", type=int, default=512)
    a = ap.parse_args()
    from inprofundis_tui.bench.scenes import with_every_material
    from inprofundis_tui.generation.caves import generate_cave
    from inprofundis_tui.simulation import passes as PS
    from inprofundis_tui.simulation.engine import Simulator

    scene = with_every_material(generate_cave(1, a.width, a.height), seed=1)
    spent: dict[str, float] = {}

    def timed(p):
        def run(ctx):
            t0 = time.perf_counter()
            n = p.run(ctx)
            spent[p.name] = spent.get(p.name, 0.0) + time.perf_counter() - t0
            return n
        return PS.Pass(p.name, run, p.wakes, p.makes, p.replaces)

    PS.PASSES[:] = [timed(p) for p in PS.PASSES]
    for call in range(a.calls + 1):  # (the first call warms)
        spent.clear()
        sim = Simulator(scene.copy(), rules=a.rules, engine="numba")
        t0 = time.perf_counter()
        sim.step(a.ticks, count="last")
        wall = (time.perf_counter() - t0) / a.ticks
        if call == 0:
            continue
        per = {k: 1e3 * v / a.ticks for k, v in spent.items()}
        rest = 1e3 * wall - sum(per.values())
        parts = ", ".join(f"{k} {v:.3f}" for k, v in per.items())
        print(f"{a.rules}: {1e3 * wall:.3f} ms a tick "
              f"({a.width * a.height / wall:.3g} cell-updates/s): {parts}, rest {rest:.3f}")


if __name__ == "__main__":
    main()
