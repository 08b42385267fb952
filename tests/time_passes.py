"""Time each tick pass on a generated cave sprinkled with sand, boulders, gas and steam:
``python tests/time_passes.py [--width 1024 --height 512 --ticks 60 --python-ticks 2]``.

Prints one line per pass (and the changed count): median ms/tick under numba over ``--ticks``
ticks (after one warm tick), run with the engine's lasting row sleep, and the ratio of the python engine's median to numba's over the same first
``--python-ticks`` ticks of the scene.  Not a test (no timed assertions): speed targets belong to ``inprofundis bench``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def scene(width: int, height: int, seed: int = 1):
    """``generate_cave(seed, width, height)`` with 2% of its dry open cells turned to sand,
    0.5% to boulders, and 4% given 6 units of gas and 3% given 5 units of steam."""
    from inprofundis_tui.core import materials as M
    from inprofundis_tui.generation.caves import generate_cave

    w = generate_cave(seed, width, height)
    rng = np.random.default_rng(seed)
    roll = rng.random(w.mat.shape)
    dry = (w.mat == M.AIR) & (w.liquid_total() == 0)
    w.mat[dry & (roll < 0.02)] = M.SAND
    w.mat[dry & (roll >= 0.02) & (roll < 0.025)] = M.BOULDER
    open_ = ~w.solid
    roll2 = rng.random(w.mat.shape)
    w.gas[open_ & (roll2 < 0.04)] = 6
    w.steam[open_ & (roll2 >= 0.04) & (roll2 < 0.07)] = 5
    w.validate()
    return w


def time_engine(world, engine: str, ticks: int, rules: str = "pressure") -> dict[str, list[float]]:
    """ms of each pass for each of ``ticks`` ticks (after one warm tick), by pass name, run as
    the engine's pipeline runs them (the same lasting row sleep, ``simulation/rowsleep.py``),
    plus "changed count": the row diff against the snapshot the engine keeps."""
    from inprofundis_tui.simulation import passes as P
    from inprofundis_tui.simulation import rowsleep as RS
    from inprofundis_tui.simulation.engine import Simulator

    sim = Simulator(world, rules=rules, engine=engine)
    chosen = sim.active_passes()
    times: dict[str, list[float]] = {p.name: [] for p in chosen}
    times["changed count"] = []
    rs = sim._rows
    snap = world.cells.copy()
    diff = RS.diff_rows_jit if engine == "numba" else RS.diff_rows_numpy
    for i in range(ticks + 1):  # tick 0 warms up (numba: loads or compiles the kernels)
        since = rs.since()
        ctx = P.TickContext(sim, world.tick, i + 1, rs)
        for p in chosen:
            t0 = time.perf_counter()
            p.run(ctx)
            dt = time.perf_counter() - t0
            if i > 0:
                times[p.name].append(dt)
        t0 = time.perf_counter()
        diff(world.cells, snap, rs.wm, rs.wl, rs.wg, rs.wt, since, RS.GROUP_LAYERS)
        if i > 0:
            times["changed count"].append(time.perf_counter() - t0)
        world.tick += 1
    return {name: [1000 * t for t in v] for name, v in times.items()}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--width", type=int, default=1024)
    ap.add_argument("--height", type=int, default=512)
    ap.add_argument("--ticks", type=int, default=60)
    ap.add_argument("--python-ticks", type=int, default=2)
    ap.add_argument("--rules", default="pressure", help="ruleset (default: pressure)")
    ap.add_argument("--living", action="store_true",
                    help="the bench's cave with every material (bench.scenes.with_every_material)")
    a = ap.parse_args()
    if a.living:
        from inprofundis_tui.bench.scenes import with_every_material
        from inprofundis_tui.generation.caves import generate_cave

        base = with_every_material(generate_cave(1, a.width, a.height), seed=1)
    else:
        base = scene(a.width, a.height)
    nb = time_engine(base.copy(), "numba", a.ticks, a.rules)
    py = time_engine(base.copy(), "python", a.python_ticks, a.rules) if a.python_ticks else {}
    k = a.python_ticks
    print(f"{a.width}x{a.height} cave, numba median of {a.ticks} ticks; the ratio compares "
          f"the medians of the same first {k} ticks")
    for name, v in nb.items():
        extra = ""
        if name in py:
            p, n = float(np.median(py[name])), float(np.median(v[:k]))
            extra = f"  first {k}: numba {n:7.3f} python {p:9.1f} ms  ratio {p / n:5.0f}x"
        print(f"{name:14s} numba {float(np.median(v)):7.3f} ms/tick{extra}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    raise SystemExit(main())
