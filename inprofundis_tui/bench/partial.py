"""Partial ticks (issue 9): the longest lock hold a frame can wait for, whole ticks against a
tick in pieces, and what splitting costs.

On a flowing water-only cave (``bench.scenes.flowing_cave``, pressure and level rules, numba):
- whole ticks, ``step(1)`` (the fast path) and the pipeline (``force_pipeline``: what a tick
  in pieces runs), each call one lock hold;
- the tick split into 8 equal bands (``step_rows(H // 8)``);
- the runner's partial mode (``SimRunner.step_piece``: ``LOCK_BUDGET`` seconds of rows a hold).
Every variant runs the same ticks from the same world; the worlds must end identical.
"""

from __future__ import annotations

import time

import numpy as np

from inprofundis_tui.bench.scenes import flowing_cave
from inprofundis_tui.simulation.engine import Simulator

FULL_SIZE = (4096, 2048)
QUICK_SIZE = (1024, 512)
WARM_TICKS = 2


def _whole(world, ticks, pipeline, rules):
    sim = Simulator(world, rules=rules, engine="numba")
    sim.force_pipeline = pipeline
    sim.step(WARM_TICKS)
    holds = []
    for _ in range(ticks):
        t0 = time.perf_counter()
        sim.step(1)
        holds.append(time.perf_counter() - t0)
    return holds, holds


def _bands(world, ticks, pieces, rules):
    sim = Simulator(world, rules=rules, engine="numba")
    rows = max(1, world.height // pieces)
    for _ in range(WARM_TICKS):  # (also loads the row-range kernels)
        while sim.step_rows(rows) is None:
            pass
    holds, per_tick = [], []
    for _ in range(ticks):
        t_tick = 0.0
        while True:
            t0 = time.perf_counter()
            c = sim.step_rows(rows)
            dt = time.perf_counter() - t0
            holds.append(dt)
            t_tick += dt
            if c is not None:
                break
        per_tick.append(t_tick)
    return holds, per_tick


def _runner(world, ticks, rules):
    from inprofundis_tui.game.clock import SimRunner

    r = SimRunner(world, rules=rules, threaded=False, partial="on", region="off")
    r.sim.step(WARM_TICKS)
    for _ in range(3):  # a first tick to learn the cost of a row (as the thread does)
        while r.step_piece() is None:
            pass
    end = world.tick + ticks - 3
    holds, per_tick = [], []
    t_tick = 0.0
    while world.tick < end:
        t0 = time.perf_counter()
        c = r.step_piece()
        dt = time.perf_counter() - t0
        holds.append(dt)
        t_tick += dt
        if c is not None:
            per_tick.append(t_tick)
            t_tick = 0.0
    return holds, per_tick


def partial_table(quick: bool) -> list[dict]:
    width, height = QUICK_SIZE if quick else FULL_SIZE
    ticks = 12
    base = flowing_cave(width, height)
    records = []
    for rules in ("pressure", "level"):
        variants = [
            ("whole ticks, fast path", lambda w: _whole(w, ticks, False, rules)),
            ("whole ticks, pipeline", lambda w: _whole(w, ticks, True, rules)),
            ("8 bands a tick", lambda w: _bands(w, ticks, 8, rules)),
            ("runner pieces (LOCK_BUDGET)", lambda w: _runner(w, ticks, rules)),
        ]
        recs, worlds = [], []
        for name, fn in variants:
            w = base.copy()
            holds, per_tick = fn(w)
            worlds.append(w)
            recs.append(dict(
                table="partial", scene=f"flowing cave, {name}", width=width, height=height,
                rules=rules, engine="numba", ticks=len(per_tick), holds=len(holds),
                hold_max_ms=1e3 * max(holds), hold_median_ms=1e3 * float(np.median(holds)),
                tick_median_ms=1e3 * float(np.median(per_tick)),
            ))
        same = all(w.same_cells(worlds[0]) and w.tick == worlds[0].tick for w in worlds)
        ref = recs[1]["tick_median_ms"]
        for r in recs:
            r["identical"] = same
            r["vs_whole_pipeline"] = r["tick_median_ms"] / ref
        records += recs
    return records


def format_table(records: list[dict]) -> str:
    lines = [f"{'scene':<44} {'rules':<8} {'size':>10} {'holds':>6} {'longest hold ms':>16} "
             f"{'median hold ms':>15} {'ms/tick':>8} {'x pipeline':>10} {'same':>5}"]
    for r in records:
        lines.append(
            f"{r['scene']:<44} {r['rules']:<8} {r['width']}x{r['height']:<5} {r['holds']:>6} "
            f"{r['hold_max_ms']:>16.2f} {r['hold_median_ms']:>15.2f} "
            f"{r['tick_median_ms']:>8.2f} {r['vs_whole_pipeline']:>10.2f} "
            f"{'yes' if r['identical'] else 'NO':>5}")
    return "\n".join(lines)
