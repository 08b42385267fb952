"""A/B timing of the bottom-up pressure pass (``simulation/pressure_up.py``) against another git
revision's, in one process on the same states: ``python tests/ab_pressure_up.py [--ref main]
[--width 1024 --height 512] [--ticks 47] [--reps 3] [--band 16] [--scenes wet,flood]``.

Each scene is stepped one tick at a time under the default rules (``Simulator.step(1)``); the
state before each tick is what that tick's pass reads.  On every state both versions run a
whole pass (``up_begin``, then ``up_rows`` down ``--band`` rows at a time, as the wavefront
takes it, to row 0) on copies, ``--reps`` times each in alternating order, the fastest kept;
water, flags, write counters, the log (as a set), the marks and the bounds returned must be
identical, and equal to ``pressure.pressure_pass`` on the same state (not timed here:
``tests/ab_pressure.py`` times it).  Prints medians (ms) and the ratio.  Not a test: speed
belongs to ``inprofundis bench``.
"""

from __future__ import annotations

import time

import numpy as np

from abref import ab_arguments, load_modules
from test_pressure_up import reference


def states(world, ticks):
    """The world (water, flags) before each of ``ticks`` ticks under the default rules."""
    from inprofundis_tui.simulation.engine import Simulator

    sim = Simulator(world.copy(), rules="pressure", engine="numba")
    out = []
    for _ in range(ticks):
        out.append((sim.world.water.copy(), sim.world.flags.copy()))
        sim.step(1)
    return out


SCRATCH = {}


def run_pass(U, opn, ob, water, flags, band):
    """A whole bottom-up pass of module ``U`` on copies: (seconds, results).  Its scratch is
    kept from pass to pass, as the wavefront keeps it (fresh pages would fault while timed)."""
    h, w = water.shape
    seg = np.zeros((7, h + 1, (w + 63) // 64), np.int64)
    cap = U.run_cap(h, w, int(water.sum(dtype=np.int64)))
    s = SCRATCH.get(U)
    if s is None or not s.fits(h, w, cap):
        s = SCRATCH[U] = U.UpScratch(h, w, cap)
    s.pmark[:] = 0
    wa, fa = water.copy(), flags.copy()
    lows = []
    t0 = time.perf_counter()
    U.up_begin_jit(wa, s.fb, s.lhead, s.st)
    y = h
    while y > 0:
        y = max(y - band, 0)
        rid = (s.rid,) if hasattr(s, "rid") else ()  # (b91993b and before kept a run map)
        lows.append(int(U.up_rows_jit(opn, ob, wa, fa, seg, s.fb, s.runs, *rid, s.rowstart,
                                      s.rowend, s.body, s.pend, s.plog, s.pmark, s.lhead,
                                      s.lnext, s.st, y, 8)))
    dt = time.perf_counter() - t0
    n = int(s.st[3])
    log = sorted(tuple(int(v) for v in s.plog[:, i]) for i in range(n))
    return dt, (wa, fa, seg, log, s.pmark.copy(), lows)


def same(a, b) -> bool:
    return all((x == y) if isinstance(x, list) else np.array_equal(x, y) for x, y in zip(a, b))


def main() -> None:
    ap = ab_arguments()
    ap.add_argument("--band", type=int, default=16)
    ap.add_argument("--scenes", default="wet,flood")
    a = ap.parse_args()
    from inprofundis_tui.bench.scenes import flowing_cave, wet_cave
    from inprofundis_tui.core import materials as M
    from inprofundis_tui.simulation import pressure as P
    from inprofundis_tui.simulation import pressure_up as NEW

    REF = load_modules(["pressure_up"], ref=a.ref)["pressure_up"]
    makers = {"wet": wet_cave, "flood": flowing_cave}
    for name in a.scenes.split(","):
        world = makers[name](a.width, a.height, seed=1)
        opn, ob = P.open_mask_and_bits(world.mat, M.SOLID)
        sts = states(world, a.ticks)
        tr, tn = [], []
        for k, (water, flags) in enumerate(sts):
            whole = reference(world.mat, water, flags)  # (pressure_pass, not timed)
            best_r = best_n = 1e9
            for rep in range(a.reps + 1):  # (the first round compiles and warms)
                order = (REF, NEW) if rep % 2 == 0 else (NEW, REF)
                res = {}
                for U in order:
                    dt, r = run_pass(U, opn, ob, water, flags, a.band)
                    res[U] = r
                    if rep > 0:
                        if U is REF:
                            best_r = min(best_r, dt)
                        else:
                            best_n = min(best_n, dt)
                if not same(res[REF], res[NEW]) or not same(res[NEW][:5], whole):
                    raise SystemExit(f"{name} tick {k}: results differ")
            tr.append(best_r)
            tn.append(best_n)
        mr, mn = (1e3 * float(np.median(t)) for t in (tr, tn))
        print(f"{name}: ref {mr:.3f} ms, new {mn:.3f} ms (ref/new x{mr / mn:.2f}); "
              f"{len(sts)} states, results identical (and equal to pressure_pass)")


if __name__ == "__main__":
    main()
