"""A/B timing of the liquids pass (``simulation/liquids.py``, and ``pressure_liquids.py`` under
``pressure``) against another git revision's, in one process on the same worlds:
``python tests/ab_liquids.py [--ref main] [--scene every|oillava] [--rules level|pressure]
[--ticks 50] [--width 1024 --height 512]``.

The revision's two modules are written to a temporary directory and imported under other
names.  The pipeline runs the bench scene (``bench.scenes``: the living cave, or the cave with
oil and lava) tick by tick; before each liquids pass the state (cells, row sleep, the pass's
scratch) is saved, and the reference and the working tree's pass each run on it ``--reps``
times (alternating which goes first), the fastest kept; their results are compared bit for bit
(cells, row sleep, the return value) and the tick goes on from the working tree's.  Prints the
medians over the ticks: the pass, its pressure part, its kernel, the other passes (timed once a
tick) and their sum.  Not a test: speed belongs to ``inprofundis bench``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from abref import load_modules

REPO = Path(__file__).resolve().parents[1]


class _Timed:
    """The pressure module of one variant, with the time of its last ``run``."""

    def __init__(self, mod):
        self.mod = mod
        self.t = 0.0

    def run(self, sim):
        t0 = time.perf_counter()
        n = self.mod.run(sim)
        self.t = time.perf_counter() - t0
        return n

    def __getattr__(self, name):
        return getattr(self.mod, name)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ref", default="main")
    ap.add_argument("--scene", default="every", choices=["every", "oillava"])
    ap.add_argument("--rules", default="level")
    ap.add_argument("--ticks", type=int, default=50)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--width", type=int, default=1024)
    ap.add_argument("--height", type=int, default=512)
    a = ap.parse_args()

    from inprofundis_tui.bench.scenes import with_every_material, with_oil_and_lava
    from inprofundis_tui.generation.caves import generate_cave
    from inprofundis_tui.simulation import liquids as B
    from inprofundis_tui.simulation import passes as P
    from inprofundis_tui.simulation.engine import Simulator

    A = load_modules(["pressure_liquids", "liquids"], a.ref, folder="ab_liquids")["liquids"]
    cave = generate_cave(1, a.width, a.height)
    world = (with_every_material if a.scene == "every" else with_oil_and_lava)(cave, seed=1)
    sim = Simulator(world, rules=a.rules, engine="numba")
    chosen = sim.active_passes()
    rs = sim._rows
    timed = {"ref": _Timed(A.pressure_liquids), "new": _Timed(B.pressure_liquids)}
    A.pressure_liquids = timed["ref"]
    B.pressure_liquids = timed["new"]
    mods = {"ref": A, "new": B}

    def snap():
        sc = sim.scratch.get("pressure_liquids")
        return (world.cells.copy(), rs.wm.copy(), rs.wl.copy(), rs.wg.copy(),
                {k: v.copy() for k, v in rs.seen.items()}, rs.stats.copy(), rs.clock,
                getattr(sc, "quiet", None))

    def restore(s):
        world.cells[...] = s[0]
        rs.wm[:], rs.wl[:], rs.wg[:] = s[1], s[2], s[3]
        for k in list(rs.seen):
            if k not in s[4]:
                del rs.seen[k]
        for k, v in s[4].items():
            rs.seen[k][:] = v
        rs.stats[:] = s[5]
        rs.clock = s[6]
        sc = sim.scratch.get("pressure_liquids")
        if sc is not None:
            sc.quiet = s[7]

    res = {k: [] for k in ("ref", "new", "pref", "pnew", "other")}
    for i in range(a.ticks + 1):  # tick 0 warms up (numba: loads or compiles the kernels)
        ctx = P.TickContext(sim, world.tick, i + 1, rs)
        other = 0.0
        for p in chosen:
            if p.name != "liquids":
                t0 = time.perf_counter()
                p.run(ctx)
                other += time.perf_counter() - t0
                continue
            s0 = snap()
            out = {}
            for rep in range(a.reps):
                for v in (("ref", "new") if (i + rep) % 2 == 0 else ("new", "ref")):
                    restore(s0)
                    timed[v].t = 0.0
                    t0 = time.perf_counter()
                    n = mods[v].run(ctx)
                    dt = time.perf_counter() - t0
                    best = out.get(v, (None, None, dt, timed[v].t))
                    out[v] = (n, snap(), min(best[2], dt), min(best[3], timed[v].t))
            (na, sa, da, pa), (nb, sb, db, pb) = out["ref"], out["new"]
            same = (na == nb and sa[6] == sb[6]
                    and all(np.array_equal(sa[j], sb[j]) for j in (0, 1, 2, 3, 5))
                    and sa[4].keys() == sb[4].keys()
                    and all(np.array_equal(sa[4][k], sb[4][k]) for k in sa[4]))
            if not same:
                print(f"tick {i}: the two passes differ", file=sys.stderr)
                return 1
            restore(sb)
            if i > 0:
                res["ref"].append(da)
                res["new"].append(db)
                res["pref"].append(pa)
                res["pnew"].append(pb)
        if i > 0:
            res["other"].append(other)
        world.tick += 1
    med = {k: 1000 * float(np.median(v)) for k, v in res.items()}
    kref = 1000 * float(np.median(np.array(res["ref"]) - np.array(res["pref"])))
    knew = 1000 * float(np.median(np.array(res["new"]) - np.array(res["pnew"])))
    cells = a.width * a.height
    print(f"{a.scene} {a.rules} {a.width}x{a.height}, medians of {a.ticks} ticks (fastest of "
          f"{a.reps} runs each), {a.ref} -> working tree, results identical every tick")
    print(f"  liquids pass   {med['ref']:7.3f} -> {med['new']:7.3f} ms  "
          f"(x{med['ref'] / med['new']:.2f})")
    print(f"    pressure     {med['pref']:7.3f} -> {med['pnew']:7.3f} ms")
    print(f"    kernel       {kref:7.3f} -> {knew:7.3f} ms")
    print(f"  other passes   {med['other']:7.3f} ms")
    tr, tn = med["ref"] + med["other"], med["new"] + med["other"]
    print(f"  passes a tick  {tr:7.3f} -> {tn:7.3f} ms  ({cells / tr * 1e3:.3g} -> "
          f"{cells / tn * 1e3:.3g} cell-updates/s)")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    raise SystemExit(main())
