"""A/B timing of the water kernel (``simulation/water.py``'s ``water_tick``, compiled per
ruleset) against another git revision's, in one process on the same states:
``python tests/ab_water.py [--ref main] [--scenes wet,flood,dry] [--rules level,pressure]
[--ticks 47] [--reps 3] [--width 1024 --height 512] [--new-file FILE] [--ref-file FILE]``.

The revision's ``water.py`` is written to a temporary directory and imported under another
name (numba compiles it there; it shares this tree's pressure module).  Each scene
(``bench.scenes``: the wet 4-5 cave, the flood, the water-only generated cave) runs tick by
tick as ``water_ticks`` runs it (one call: the sleep state and the first-write log carry over,
``tc`` counts up); under ``pressure`` the pressure pass (``pressure_pre_kept``, untimed) runs
before each tick's scan and its changed-count correction after it.  Before each scan the
state (water, flags, marks, log, sleep state) is saved; the reference and this tree's kernel
each run on it ``--reps`` times, alternating which goes first, the fastest of each kept; their
results (every array and the returned count) must be identical -- the run stops at the first
difference.  The tick goes on from this tree's result.  ``--no-check``: timing only, for a
deliberately inexact variant (a knock-out: what a part of the kernel costs); the run then
follows the reference.  ``--ref-file``/``--new-file``: time those sources instead of REF's
module / this tree's.  Prints per scene and ruleset the median ms per tick of each kernel and
the median of the per-tick ratios.  Not a test: timings belong to reports.

Under ``pressure`` the pass runs through ``pressure_pre_kept`` (a fresh pass each tick, as the
tick pipeline runs it), not ``water_ticks``' own loop: the scan sees the same kind of states,
and only the scan is timed.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np


def load(src: str, tag: str):
    """The water module of source ``src``, imported beside this tree's as ``ab_<tag>_water``
    (``tests/abref.py``: a folder per source, so numba's cache beside it stays valid)."""
    from abref import load_modules

    return load_modules(["water"], sources={"water": src}, tag=tag, folder="ab_water")["water"]


def scenes(names, width, height):
    from inprofundis_tui.bench.scenes import flowing_cave, water_only, wet_cave
    from inprofundis_tui.generation.caves import generate_cave

    for n in names:
        if n == "wet":
            yield "wet 4-5 cave", wet_cave(width, height, seed=1)
        elif n == "flood":
            yield "flood", flowing_cave(width, height, seed=1)
        elif n == "dry":
            yield "water-only cave", water_only(generate_cave(1, width, height))
        else:
            raise SystemExit(f"unknown scene {n}")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ref", default="main")
    ap.add_argument("--ref-file", default=None)
    ap.add_argument("--new-file", default=None)
    ap.add_argument("--scenes", default="wet,flood,dry")
    ap.add_argument("--rules", default="level,pressure")
    ap.add_argument("--width", type=int, default=1024)
    ap.add_argument("--height", type=int, default=512)
    ap.add_argument("--ticks", type=int, default=47)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--no-check", action="store_true",
                    help="time only (a deliberately inexact variant): the run follows the "
                         "reference")
    a = ap.parse_args()

    from inprofundis_tui.core import materials as M
    from inprofundis_tui.simulation import water as CUR
    from inprofundis_tui.simulation.engine import seed32
    from inprofundis_tui.simulation.pressure import changed_correction_jit

    from abref import revision_source

    ref_src = Path(a.ref_file).read_text() if a.ref_file else revision_source("water", a.ref)
    ref = load(ref_src, "ref")
    new = load(Path(a.new_file).read_text(), "new") if a.new_file else CUR
    rules_id = {"classic": CUR.RULES_CLASSIC, "level": CUR.RULES_LEVEL,
                "pressure": CUR.RULES_PRESSURE}
    print(f"{a.width}x{a.height}, {a.ticks} ticks, best of {a.reps} per tick; "
          f"median ms per tick of the kernel ({a.ref_file or a.ref} vs "
          f"{a.new_file or 'this tree'}, same states, results compared bit for bit)")
    for sname, world in scenes(a.scenes.split(","), a.width, a.height):
        for rname in a.rules.split(","):
            rid = rules_id[rname]
            H, W = world.water.shape
            mat = world.mat.copy()
            water = world.water.copy()
            flags = world.flags.copy()
            solid = M.SOLID.copy()
            seed = seed32(world.seed)
            mark = np.zeros(W, np.int64)
            touch = np.zeros((8, W), np.int64)
            tcnt = np.zeros(2, np.int64)
            segstate = np.zeros((7, H + 1, (W + CUR.SEG - 1) // CUR.SEG), np.int64)
            psave, pvalid = CUR.pressure_state(segstate, water)
            kern = [ref.water_tick_classic if rid == 0 else ref.water_tick_level,
                    new.water_tick_classic if rid == 0 else new.water_tick_level]
            for k in kern:  # compile / warm up on a copy
                k(mat, water.copy(), flags.copy(), solid, seed, 0, mark.copy(), touch.copy(),
                  tcnt.copy(), segstate.copy(), 1, 0, -1)
            times = ([], [])
            changed = []
            for i in range(a.ticks):
                tick = world.tick + i
                nlog = 0
                if rid == CUR.RULES_PRESSURE:
                    nlog, plog = CUR.pressure_pre_kept_jit(mat, water, flags, solid, segstate,
                                                           psave, pvalid)
                start = [x.copy() for x in (water, flags, mark, touch, segstate)]
                res = [None, None]
                best = [1e9, 1e9]
                for r in range(a.reps):
                    order = (0, 1) if (i + r) % 2 == 0 else (1, 0)
                    for v in order:
                        for dst, src in zip((water, flags, mark, touch, segstate), start):
                            dst[...] = src
                        t0 = time.perf_counter()
                        c = kern[v](mat, water, flags, solid, seed, tick, mark, touch, tcnt,
                                    segstate, i + 1, 0, -1)
                        dt = time.perf_counter() - t0
                        best[v] = min(best[v], dt)
                        out = [x.copy() for x in (water, flags, mark, touch, segstate)] + [c]
                        if res[v] is None:
                            res[v] = out
                        else:
                            assert all(np.array_equal(p, q) for p, q in zip(res[v], out))
                for j, (p, q) in enumerate(zip(res[0], res[1])):
                    if not np.array_equal(p, q) and not a.no_check:
                        raise SystemExit(f"{sname} {rname}: results differ at tick {i} "
                                         f"(array {j})")
                keep = res[0] if a.no_check else res[1]
                for dst, src in zip((water, flags, mark, touch, segstate), keep[:5]):
                    dst[...] = src
                c = keep[5]
                if nlog > 0:
                    c += changed_correction_jit(water, flags, plog, psave[3], nlog)
                changed.append(c)
                times[0].append(best[0] * 1e3)
                times[1].append(best[1] * 1e3)
            r0, r1 = np.array(times[0]), np.array(times[1])
            print(f"{sname:16s} {rname:8s} ref {np.median(r0):7.3f}  new {np.median(r1):7.3f}"
                  f"  ratio {np.median(r0) / np.median(r1):5.3f}x  (per-tick ratio median "
                  f"{np.median(r0 / r1):5.3f}x; changed last {changed[-1]}, "
                  f"sum {sum(changed)})", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
