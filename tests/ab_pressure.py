"""A/B timing of the water pressure pass (``simulation/pressure.py`` and its callers in
``water.py``) against another git revision's, in one process on the same states:
``python tests/ab_pressure.py [--ref main] [--width 1024 --height 512] [--ticks 47]
[--reps 3] [--calls 5] [--scenes wet,cave,water-only,flood] [--no-call]``.

The revision's ``pressure.py`` and ``water.py`` are written to a temporary directory and
imported under other names (its ``water.py`` bound to its ``pressure.py``).  Three measures:

- *pass*: the water-only scenes (the wet 4-5 cave, the water-only generated cave, the flood)
  run ``water_ticks_with``'s loop one tick at a time from Python (the working tree's kernels:
  pass, level tick, changed-count correction, the kept ``seg_seen``); before every pass its
  state is saved and both versions' ``pressure_pass`` run on copies of it (given the open bit
  rows, as ``water_ticks_with`` gives them), ``--reps`` times each in alternating order, the
  fastest kept; every result (water, flags, write counters, log, marks, the returned count)
  must be identical.
- *pre*: the generated cave ("cave, flowing": sand, boulders, wood, so the tick pipeline runs
  ``water.pressure_pre_kept`` each tick) stepped by ``Simulator.step``; before each water pass
  the state is saved and both versions' ``pressure_pre_kept`` run on copies (the reference
  with two validity words if it keeps no open bits), compared the same way.
- *call*: ``water_ticks_with`` over ``--ticks`` ticks in one call, as the bench's
  ``Simulator.step`` runs the water-only scenes: reference pressure, working tree pressure
  and level, interleaved ``--calls`` times from copies of the scene; the changed counts and
  the final world must be identical between the two pressure versions.

Prints medians (ms) and ratios.  Not a test: speed belongs to ``inprofundis bench``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from abref import ab_arguments, load_modules

REPO = Path(__file__).resolve().parents[1]


def scenes(width, height, names):
    from inprofundis_tui.bench.scenes import flowing_cave, water_only, wet_cave
    from inprofundis_tui.generation.caves import generate_cave

    cave = generate_cave(1, width, height)
    out = {"wet": wet_cave(width, height, seed=1), "water-only": water_only(cave),
           "flood": flowing_cave(width, height, seed=1), "cave": cave}
    return {k: out[k] for k in names}


def same(a, b) -> bool:
    return all(np.array_equal(x, y) for x, y in zip(a, b)) and len(a) == len(b)


def pass_setup(world):
    """A pressure Simulator on a copy of ``world`` with its sleep and log cleared, as a
    ``water_ticks_with`` call starts, and what its passes read: (sim, open mask, its bit
    rows, a run capacity no pass can exceed)."""
    from inprofundis_tui.simulation import pressure as P
    from inprofundis_tui.simulation.engine import Simulator

    sim = Simulator(world.copy(), rules="pressure", engine="numba")
    wd = sim.world
    H, Wd = wd.water.shape
    sim._segstate[:] = 0
    sim._touch[0:2] = 0
    sim._tcnt[:] = 0
    opn, obits = P.open_mask_and_bits(wd.mat, sim._solid)
    cap = H * ((Wd + 1) // 2) + 64  # (room for any runs: never -1, which the call measure has)
    return sim, opn, obits, cap


def measure_pass(world, ticks, reps, ref_p):
    """Per pass of a ``water_ticks_with`` call run tick by tick: (ref ms, new ms) lists."""
    from inprofundis_tui.simulation import pressure as P
    from inprofundis_tui.simulation import water as W

    sim, opn, obits, cap = pass_setup(world)
    wd = sim.world
    H, Wd = wd.water.shape
    seg = sim._segstate
    scratch = {v: (np.empty((P.RUN_ROWS, cap), np.int64), np.empty((P.BEST_ROWS, cap), np.int64),
                   np.empty((5, 2 * cap), np.int64), np.zeros((H, Wd), np.uint8))
               for v in ("ref", "new")}
    fns = {"ref": ref_p.pressure_pass_jit, "new": P.pressure_pass_jit}
    seg_seen = np.full((H, seg.shape[2]), -1, np.int64)
    quiet_at = -1
    times = {"ref": [], "new": []}
    for i in range(ticks):
        tw = P.total_writes_jit(seg)
        nlog = 0
        if tw != quiet_at:
            s0 = (wd.water.copy(), wd.flags.copy(), seg.copy(), seg_seen.copy())
            out = {}
            for rep in range(reps):
                for v in (("ref", "new") if (i + rep) % 2 == 0 else ("new", "ref")):
                    runs, best, plog, pmark = scratch[v]
                    st = [a.copy() for a in s0]
                    pmark[:] = 0
                    t0 = time.perf_counter()
                    n = fns[v](opn, obits, st[0], st[1], st[2], runs, best, plog, pmark, P.UNITS,
                               st[3])
                    dt = time.perf_counter() - t0
                    res = (np.array([n]), *st, plog[:, :max(n, 0)].copy(), pmark.copy())
                    if v in out and not same(out[v][0], res):
                        raise SystemExit(f"tick {i}: {v} is not deterministic")
                    out[v] = (res, min(out.get(v, (None, dt))[1], dt))
            if not same(out["ref"][0], out["new"][0]):
                what = [k for k, x, y in zip("n water flags segstate seg_seen plog pmark".split(),
                                             out["ref"][0], out["new"][0])
                        if not np.array_equal(x, y)]
                raise SystemExit(f"tick {i}: the two passes differ ({what}, "
                                 f"n {out['ref'][0][0]} {out['new'][0][0]})")
            times["ref"].append(out["ref"][1])
            times["new"].append(out["new"][1])
            nlog = int(P.pressure_pass_jit(opn, obits, wd.water, wd.flags, seg, *scratch["new"][:3],
                                           scratch["new"][3], P.UNITS, seg_seen))
            if nlog == 0:
                quiet_at = tw
        W.water_tick_level(wd.mat, wd.water, wd.flags, sim._solid, sim.seed32, wd.tick + i,
                           sim._mark, sim._touch, sim._tcnt, seg, i + 1)
        if nlog > 0:
            P.changed_correction_jit(wd.water, wd.flags, scratch["new"][2], scratch["new"][3],
                                     nlog)
    return times


def measure_pre(world, ticks, reps, ref_w, ref_p):
    """Per tick of the pipeline's water pass: both versions' ``pressure_pre_kept``."""
    from inprofundis_tui.simulation import water as W
    from inprofundis_tui.simulation.engine import Simulator

    sim = Simulator(world.copy(), rules="pressure", engine="numba")
    times = {"ref": [], "new": []}
    real = W.tick_function
    count = [0]

    def tick_function(rules, engine):
        fn = real(rules, engine)

        def tick(mat, water, flags, solid, seed, t, mark, touch, tcnt, segstate, tc):
            psave, pvalid = W.pressure_state(segstate, water)
            s0 = (mat.copy(), water.copy(), flags.copy(), segstate.copy(), psave.copy(),
                  pvalid.copy())
            i = count[0]
            count[0] += 1
            out = {}
            for rep in range(reps):
                for v in (("ref", "new") if (i + rep) % 2 == 0 else ("new", "ref")):
                    m, w, f, s, ps, pv = (a.copy() for a in s0)
                    if v == "ref" and not hasattr(ref_p, "kept_open_bits"):
                        pv = pv[:2].copy()  # (a reference that keeps no open bits)
                    pre = ref_w.pressure_pre_kept_jit if v == "ref" else W.pressure_pre_kept_jit
                    t0 = time.perf_counter()
                    n, plog = pre(m, w, f, solid, s, ps, pv)
                    dt = time.perf_counter() - t0
                    res = (np.array([n]), m, w, f, s, ps, pv[:2], plog[:, :n].copy())
                    out[v] = (res, min(out.get(v, (None, dt))[1], dt))
            if not same(out["ref"][0], out["new"][0]):
                raise SystemExit(f"pipeline tick {i}: the two pressure_pre_kept differ")
            if i > 0:  # (the first makes the kept rock and mask: once per world)
                times["ref"].append(out["ref"][1])
                times["new"].append(out["new"][1])
            return fn(mat, water, flags, solid, seed, t, mark, touch, tcnt, segstate, tc)

        return tick

    W.tick_function = tick_function
    try:
        sim.step(ticks)
    finally:
        W.tick_function = real
    return times


def measure_call(world, ticks, calls, ref_w):
    """Whole ``water_ticks_with`` calls: ms per tick of ref pressure, new pressure, level."""
    from inprofundis_tui.simulation import water as W
    from inprofundis_tui.simulation.engine import Simulator

    H, Wd = world.water.shape
    times = {"ref": [], "new": [], "level": []}
    results = {}
    for c in range(calls):
        order = ("ref", "new", "level") if c % 2 == 0 else ("level", "new", "ref")
        for v in order:
            w = world.copy()
            sim = Simulator(w, rules="pressure", engine="numba")
            out = np.zeros(ticks, np.int64)
            psave = np.zeros((4, H, Wd), np.uint8)
            if v == "new":
                pvalid = np.zeros(2 + (H + 2) * ((Wd + 31) >> 5), np.int64)
            else:
                pvalid = np.zeros(2, np.int64)
            fn = ref_w.water_ticks_with_jit if v == "ref" else W.water_ticks_with_jit
            rules = W.RULES_LEVEL if v == "level" else W.RULES_PRESSURE
            t0 = time.perf_counter()
            fn(w.mat, w.water, w.flags, sim._solid, sim.seed32, 0, rules, sim._mark, sim._touch,
               sim._tcnt, sim._segstate, out, W.P_UNITS, W.P_EVERY, psave, pvalid, 1)
            times[v].append((time.perf_counter() - t0) / ticks)
            results[v] = (out.copy(), w.water.copy(), w.flags.copy())
        if not same(results["ref"], results["new"]):
            raise SystemExit("water_ticks_with: the two pressure versions differ")
    return times


def main() -> int:
    ap = ab_arguments()
    ap.add_argument("--calls", type=int, default=5)
    ap.add_argument("--scenes", default="wet,cave,water-only,flood")
    ap.add_argument("--no-call", action="store_true", help="skip the whole-call measure")
    a = ap.parse_args()
    ref = load_modules(["pressure", "water"], a.ref, folder="ab_pressure")
    ref_p, ref_w = ref["pressure"], ref["water"]
    names = a.scenes.split(",")
    med = lambda v: 1000 * float(np.median(v))  # noqa: E731
    print(f"{a.width}x{a.height}, {a.ref} -> working tree, results identical throughout")
    for name, world in scenes(a.width, a.height, names).items():
        if name == "cave":
            t = measure_pre(world, a.ticks, a.reps, ref_w, ref_p)
            r, n = med(t["ref"]), med(t["new"])
            print(f"  cave, flowing: pressure_pre_kept {r:.3f} -> {n:.3f} ms (x{r / n:.2f}), "
                  f"median of {len(t['new'])} ticks, fastest of {a.reps}")
            continue
        t = measure_pass(world, a.ticks, a.reps, ref_p)
        r, n = med(t["ref"]), med(t["new"])
        print(f"  {name}: pressure_pass {r:.3f} -> {n:.3f} ms (x{r / n:.2f}), median of "
              f"{len(t['new'])} passes, fastest of {a.reps}")
        if a.no_call:
            continue
        t = measure_call(world, a.ticks, a.calls, ref_w)
        r, n, lv = med(t["ref"]), med(t["new"]), med(t["level"])
        print(f"  {name}: {a.ticks}-tick call, ms/tick: level {lv:.3f}, pressure {r:.3f} -> "
              f"{n:.3f} (x{r / lv:.2f} -> x{n / lv:.2f} level), median of {a.calls}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    raise SystemExit(main())
