"""Where the pressure pass's time goes, step by step (a knock-out study, not a test):
``python tests/measure_pressure_steps.py [--scene wet|water-only|flood] [--ticks 47]``.

``simulation/pressure.py``'s ``pressure_pass`` is loaded four more times with a ``return 0``
put before its step 1, 2, 3 and 4 (``tests/abref.py``), so each copy runs the steps before
that one only.  The scene (``tests/ab_pressure.py``'s scenes) runs tick by tick as
``water_ticks_with`` runs it; before each pass the state is saved and every copy runs on a copy
of it (fastest of 3).  Printed: median ms of each copy and the differences, what each step
costs.  The copies' results are not used (they stop half way).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from abref import load_modules, revision_source  # noqa: E402

STEPS = {
    "0": "    # -- 1. One sweep over the rows, top-down.",
    "0-1": "    # -- 2. Roots",
    "0-2": "    # -- 3. Each resting dirty body",
    "0-3": "    # -- 4. One move per resting dirty body",
}
NAMES = ("bit rows, dirty masks", "runs and unions", "roots", "sources and targets", "moves")


def main() -> int:
    import ab_pressure as AB

    from inprofundis_tui.simulation import pressure as P
    from inprofundis_tui.simulation import water as W

    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", default="wet")
    ap.add_argument("--ticks", type=int, default=47)
    ap.add_argument("--ref", default="HEAD", help="the revision of pressure.py to cut up")
    a = ap.parse_args()
    src = revision_source("pressure", a.ref)
    fns = {}
    for tag, mark in STEPS.items():
        if src.count(mark) != 1:
            raise SystemExit(f"step marker not found once: {mark.strip()!r}")
        cut = src.replace(mark, "    return 0\n" + mark)
        fns[tag] = load_modules(["pressure"], sources={"pressure": cut}, tag=f"ko{len(fns)}",
                                folder="ko_pressure")["pressure"].pressure_pass_jit
    fns["0-4"] = P.pressure_pass_jit
    world = AB.scenes(1024, 512, [a.scene])[a.scene]
    sim, opn, obits, cap = AB.pass_setup(world)
    wd = sim.world
    H, Wd = wd.water.shape
    seg = sim._segstate
    runs = np.empty((P.RUN_ROWS, cap), np.int64)
    best = np.empty((P.BEST_ROWS, cap), np.int64)
    plog = np.empty((5, 2 * cap), np.int64)
    pmark = np.zeros((H, Wd), np.uint8)
    seg_seen = np.full((H, seg.shape[2]), -1, np.int64)
    res = {k: [] for k in fns}
    for i in range(a.ticks):
        s0 = (wd.water.copy(), wd.flags.copy(), seg.copy(), seg_seen.copy())
        for k, f in fns.items():
            fastest = 1e9
            for _ in range(3):
                st = [x.copy() for x in s0]
                pmark[:] = 0
                t0 = time.perf_counter()
                f(opn, obits, st[0], st[1], st[2], runs, best, plog, pmark, P.UNITS, st[3])
                fastest = min(fastest, time.perf_counter() - t0)
            res[k].append(fastest)
        pmark[:] = 0
        nlog = P.pressure_pass_jit(opn, obits, wd.water, wd.flags, seg, runs, best, plog, pmark,
                                   P.UNITS, seg_seen)
        W.water_tick_level(wd.mat, wd.water, wd.flags, sim._solid, sim.seed32, wd.tick + i,
                           sim._mark, sim._touch, sim._tcnt, seg, i + 1)
        if nlog > 0:
            P.changed_correction_jit(wd.water, wd.flags, plog, pmark, nlog)
    med = [1e3 * float(np.median(res[k])) for k in ("0", "0-1", "0-2", "0-3", "0-4")]
    print(f"{a.scene} 1024x512, pressure pass, median of {a.ticks} passes (fastest of 3): "
          f"{med[-1]:.3f} ms")
    prev = 0.0
    for name, m in zip(NAMES, med):
        print(f"  {name:22s} {m - prev:.3f} ms")
        prev = m
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
