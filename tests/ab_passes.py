"""A/B timing of pass modules against another git revision, in one process, on the same worlds:
``python tests/ab_passes.py [--ref main] [--passes gases,granular,fire,growth] [--rules level]
[--width 1024 --height 512 --ticks 47 --repeats 3]``.

The reference versions of the chosen pass modules are read from ``git show REF:...`` into a
temporary directory and imported under other names (numba compiles them there).  The scene is
the bench's "cave with every material, flowing" (``bench.scenes.with_every_material``), run as
``Simulator.step`` runs it; at each chosen pass of each tick the world and the row-sleep state
are saved, then both versions run from that same state, in alternating order tick by tick, and
their results (every layer, the row stamps and verdicts, ledger, impacts, returned value) must
be identical -- the run stops at the first difference.  Printed: median ms per tick of each
pass (reference, this tree, ratio) and of the whole tick with either set of modules (the step's
time less the harness, plus each version's pass times).  Not a test: timings belong to reports.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import sys
import time
from pathlib import Path

import numpy as np

from abref import load_modules

REPO = Path(__file__).resolve().parents[1]


def _stamps(rs):
    """The row write stamps (``wt`` only where the row sleep has the timer group)."""
    return tuple(getattr(rs, n) for n in ("wm", "wl", "wg", "wt") if hasattr(rs, n))


class State:
    """Everything a pass may write, saved and compared."""

    def __init__(self, sim, ret=None):
        rs = sim._rows
        self.cells = sim.world.cells.copy()
        self.w = tuple(a.copy() for a in _stamps(rs))
        self.seen = {k: v.copy() for k, v in rs.seen.items()}
        self.stats = rs.stats.copy()
        self.clock = rs.clock
        self.ledger = sim.ledger.copy()
        self.hits = list(sim.hits)
        self.ret = ret

    def restore(self, sim):
        rs = sim._rows
        sim.world.cells[...] = self.cells
        for a, b in zip(_stamps(rs), self.w):
            a[...] = b
        for k in list(rs.seen):
            if k not in self.seen:
                del rs.seen[k]  # made by the run being undone (seen_for makes it anew)
        for k, v in self.seen.items():
            rs.seen[k][...] = v
        rs.stats[...] = self.stats
        rs.clock = self.clock
        sim.ledger[...] = self.ledger
        sim.hits[:] = self.hits

    def diff(self, other) -> str | None:
        if not np.array_equal(self.cells, other.cells):
            k, y, x = np.argwhere(self.cells != other.cells)[0]
            return f"cells differ (layer {k}, row {y}, col {x})"
        for n, a, b in zip("wm wl wg wt".split(), self.w, other.w):
            if not np.array_equal(a, b):
                return f"{n} differs (row {int(np.argmax(a != b))})"
        if self.seen.keys() != other.seen.keys():
            return "seen keys differ"
        for k in self.seen:
            if not np.array_equal(self.seen[k], other.seen[k]):
                return f"seen[{k}] differs"
        if not np.array_equal(self.stats, other.stats):
            return f"stats differ {self.stats} {other.stats}"
        if self.clock != other.clock or not np.array_equal(self.ledger, other.ledger):
            return "clock or ledger differs"
        if self.hits != other.hits or self.ret != other.ret:
            return f"hits or returned value differ ({self.ret} {other.ret})"
        return None


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ref", default="main")
    ap.add_argument("--passes", default="gases,granular,fire,growth")
    ap.add_argument("--rules", default="level")
    ap.add_argument("--width", type=int, default=1024)
    ap.add_argument("--height", type=int, default=512)
    ap.add_argument("--ticks", type=int, default=47, help="ticks per repeat (the bench's 47)")
    ap.add_argument("--repeats", type=int, default=3, help="runs of --ticks from the scene")
    ap.add_argument("--ref-file", action="append", default=[], metavar="PASS=FILE",
                    help="time FILE as the reference version of PASS instead of REF's module")
    ap.add_argument("--no-check", action="store_true",
                    help="time only (a deliberately inexact variant): the run follows the "
                         "reference")
    ap.add_argument("--new-file", action="append", default=[], metavar="PASS=FILE",
                    help="time FILE as the new version of PASS instead of this tree's module")
    a = ap.parse_args()

    from inprofundis_tui.bench.scenes import with_every_material
    from inprofundis_tui.generation.caves import generate_cave
    from inprofundis_tui.simulation import passes as P
    from inprofundis_tui.simulation.engine import Simulator

    names = a.passes.split(",")
    ref = {}
    new = {n: importlib.import_module(f"inprofundis_tui.simulation.{n}") for n in names}
    ref_src = dict(spec.split("=", 1) for spec in a.ref_file)
    for n in names:  # (each pass module on its own: they do not import one another)
        given = {n: Path(ref_src[n]).read_text()} if n in ref_src else None
        ref.update(load_modules([n], a.ref, given, folder="ab_passes"))
    for spec in a.new_file:
        n, f = spec.split("=", 1)
        new.update(load_modules([n], sources={n: Path(f).read_text()}, tag="new",
                                folder="ab_passes"))
    times = {n: ([], []) for n in names}  # per pass: (ref, new) ms per tick
    cur = {"t": 0.0, "tick": 0}
    sims = {}

    def wrap(name):
        def run(ctx):
            t_in = time.perf_counter()
            sim = ctx.sim
            start = State(sim)
            order = (0, 1) if cur["tick"] % 2 == 0 else (1, 0)
            results = {}
            for v in order:
                start.restore(sim)
                mod = (ref, new)[v][name]
                t0 = time.perf_counter()
                r = mod.run(ctx)
                dt = time.perf_counter() - t0
                times[name][v].append(1000 * dt)
                results[v] = State(sim, r)
            d = results[0].diff(results[1])
            if d is not None and a.no_check:
                results[0].restore(sim)  # follow the reference's states
                cur["t"] += time.perf_counter() - t_in
                return results[0].ret
            if d is not None:
                raise SystemExit(f"{name}: {a.ref} and this tree differ at tick {ctx.tick}: {d}")
            cur["t"] += time.perf_counter() - t_in
            return results[1].ret
        return run

    P.PASSES[:] = [dataclasses.replace(p, run=wrap(p.name)) if p.name in names else p
                   for p in P.PASSES]
    base = with_every_material(generate_cave(1, a.width, a.height), seed=1)
    # warm-up: compile both versions
    warm = Simulator(base.copy(), rules=a.rules, engine="numba")
    warm.step(2)
    for n in names:
        times[n][0].clear()
        times[n][1].clear()
    whole: list[float] = []
    for _ in range(a.repeats):
        sim = Simulator(base.copy(), rules=a.rules, engine="numba")
        sims[0] = sim
        for _ in range(a.ticks):
            cur["t"] = 0.0
            t0 = time.perf_counter()
            sim.step(1)
            whole.append(1000 * (time.perf_counter() - t0 - cur["t"]))
            cur["tick"] += 1
    whole_arr = np.array(whole)
    print(f"{a.width}x{a.height} cave with every material, rules {a.rules}: {a.repeats} x "
          f"{a.ticks} ticks, median ms per tick ({a.ref} vs this tree, same states)")
    tot = [whole_arr.copy(), whole_arr.copy()]
    for n in names:
        r, w = np.array(times[n][0]), np.array(times[n][1])
        tot[0] += r
        tot[1] += w
        print(f"{n:10s} {a.ref} {np.median(r):7.3f}  new {np.median(w):7.3f}  "
              f"ratio {np.median(r) / np.median(w):5.2f}x  (per-tick ratio median "
              f"{np.median(r / w):5.2f}x)")
    print(f"{'tick':10s} {a.ref} {np.median(tot[0]):7.3f}  new {np.median(tot[1]):7.3f}  "
          f"ratio {np.median(tot[0]) / np.median(tot[1]):5.2f}x  "
          f"({a.width * a.height / np.median(tot[1]) * 1e3:.3g} cell-updates/s new, "
          f"{a.width * a.height / np.median(tot[0]) * 1e3:.3g} {a.ref})")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    raise SystemExit(main())
