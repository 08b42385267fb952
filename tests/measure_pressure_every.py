"""What a pressure pass every E-th tick would buy and cost (issue 8/9 design study, not a test):
``python tests/measure_pressure_every.py [--reps 5] [--bodies]``.

Speed: the bench's wet 4-5 cave (``bench.scenes.wet_cave``, 1024x512), 47-tick calls of
``water.water_ticks_with`` with a pass on every E-th tick, against the level rules, variants
interleaved over ``--reps`` calls, medians.  Accuracy: the waterfall of ``levels/
waterfall_pool.txt`` (``tests/test_pressure.py``'s mound test: while the stream falls, after the
first splash, the pool's surface spread in units outside the stream's column; the test allows 8).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
EVERY = (1, 2, 3, 4, 8)


def speed(reps: int) -> dict:
    from inprofundis_tui.bench.scenes import wet_cave
    from inprofundis_tui.simulation import water as W
    from inprofundis_tui.simulation.engine import Simulator

    world0 = wet_cave(1024, 512, seed=1)
    h, w = world0.water.shape
    variants = [("level", 1)] + [("pressure", e) for e in EVERY]
    res: dict = {}
    for rep in range(reps):
        for name, e in (variants if rep % 2 == 0 else variants[::-1]):
            wd = world0.copy()
            sim = Simulator(wd, rules="pressure", engine="numba")
            out = np.zeros(47, np.int64)
            psave = np.zeros((4, h, w), np.uint8)
            pvalid = np.zeros(2 + (h + 2) * ((w + 31) >> 5), np.int64)
            rules = W.RULES_LEVEL if name == "level" else W.RULES_PRESSURE
            t0 = time.perf_counter()
            W.water_ticks_with_jit(wd.mat, wd.water, wd.flags, sim._solid, sim.seed32, 0, rules,
                                   sim._mark, sim._touch, sim._tcnt, sim._segstate, out,
                                   W.P_UNITS, e, psave, pvalid, 1)
            res.setdefault((name, e), []).append((time.perf_counter() - t0) / 47)
    return {k: float(np.median(v)) for k, v in res.items()}


def mound(every: int) -> int:
    from test_pressure import waterfall_mound

    from inprofundis_tui.bench.pressure import ParamSim
    from inprofundis_tui.core.levelfile import read_level

    world = read_level(REPO / "levels" / "waterfall_pool.txt")
    return waterfall_mound(world, ParamSim(world, "pressure", 8, every).step)[0]


def bodies() -> None:
    """The wet cave's bodies (4-connected full cells) at ticks 0, 20 and 46 under pressure: how
    many, how many rest (none over an open, not full cell), and their height in rows -- how far
    a tick's pressure pass reaches up from any row (what an exact pipelined pass would wait for)."""
    from naive import label_regions

    from inprofundis_tui.bench.scenes import wet_cave
    from inprofundis_tui.core import materials as M
    from inprofundis_tui.simulation.engine import Simulator

    w = wet_cave(1024, 512, seed=1)
    sim = Simulator(w, rules="pressure")
    for t in (0, 20, 46):
        if t > w.tick:
            sim.step(t - w.tick)
        full = w.water == 8
        lab, sizes = label_regions(full)
        n = len(sizes)
        below = np.zeros_like(full)
        below[:-1] = ~M.SOLID[w.mat[1:]] & (w.water[1:] < 8)
        falling = np.unique(lab[full & below])
        ys, ls = np.nonzero(full)[0], lab[full]
        top = np.full(n, 1 << 30)
        bot = np.full(n, -1)
        np.minimum.at(top, ls, ys)
        np.maximum.at(bot, ls, ys)
        ext = bot - top + 1
        resting = np.setdiff1d(np.arange(n), falling)
        print(f"  tick {t}: {n} bodies ({len(resting)} resting), {int(full.sum())} full cells; "
              f"rows a body spans: max {int(ext.max())}, resting max "
              f"{int(ext[resting].max()) if len(resting) else 0}, {int((ext > 8).sum())} over 8")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--bodies", action="store_true", help="also the wet cave's bodies (slow)")
    a = ap.parse_args()
    sys.path.insert(0, str(REPO / "tests"))
    if a.bodies:
        print("wet 4-5 cave 1024x512, bodies of full cells:")
        bodies()
    t = speed(a.reps)
    cells = 1024 * 512
    lv = t[("level", 1)]
    print(f"wet 4-5 cave 1024x512, ms/tick (median of {a.reps} 47-tick calls): level {lv * 1e3:.3f}"
          f" ({cells / lv:.3g}/s)")
    for e in EVERY:
        p = t[("pressure", e)]
        print(f"  pressure, a pass every {e} tick(s): {p * 1e3:.3f} ms ({cells / p:.3g}/s, "
              f"{p / lv:.2f}x level); waterfall mound {mound(e)} units (the test allows 8)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
