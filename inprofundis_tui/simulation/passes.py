"""The tick pipeline: one entry per phenomenon, in the order a tick runs them.

Each pass is an in-place scan of its own (SPEC 5 style: bottom-up for what falls, top-down
for what rises, nocalc marks, alternating scan direction) in its own module, compiled once
for numba and run uncompiled for the python engine.  A pass is switched on for a ``step``
call when any layer or cell material it acts on is present (``wakes``), or when a pass that
is on can create one (``makes``) -- so a scene pays only for what it holds.

``run(ctx)`` advances its phenomenon by one tick and returns how many writes it made to the
``mat`` layer or a liquid layer.  It stamps the rows it writes and keeps its own per-row quiet
verdicts in ``ctx.rows`` (``simulation/rowsleep.py``: sleep that lasts across ticks and calls,
exact), adds reaction amounts to ``ctx.sim.ledger`` (created, destroyed per fluid) and appends
impacts to ``ctx.sim.hits``.  Called by itself (``ctx.rows`` None) a pass runs every row.

To add a phenomenon: a module with its kernel and a ``run(ctx)``, and one ``Pass`` line below.
A pass that ``replaces`` another does that pass's work as well and runs in its place whenever
both would be on (the liquids pass moves water too, so the water kernel runs only in worlds
without oil and lava -- and there, alone, it keeps its own fast path).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from inprofundis_tui.simulation import gases, granular


@dataclass
class TickContext:
    sim: object  # the Simulator (world, rules, engine, ledger, hits, scratch)
    tick: int  # the world tick being computed
    tc: int  # this tick's number within the current step call (1, 2, ...)
    #: The pipeline's lasting sleep (``rowsleep.RowSleep``); None: the pass runs by itself,
    #: every row awake (``rowsleep.rows_of``).
    rows: object = None


@dataclass(frozen=True)
class Pass:
    name: str
    run: Callable[[TickContext], int]
    wakes: tuple[str, ...]  # layer or material names whose presence switches the pass on
    makes: tuple[str, ...] = ()  # what it can create (switches on the passes that act on it)
    #: Passes this one stands in for when both are on (it does their work too): the liquids
    #: pass moves water as well, so with oil or lava present the water kernel is left out.
    replaces: tuple[str, ...] = ()


def _water_pass(ctx: TickContext) -> int:
    """The water kernel, one tick.  Its segment sleep lasts across ticks and calls: rows the
    other passes (or outside writers) wrote since its last run are fed to it as writes first,
    and the rows it writes (its row counters moved) are stamped for the others after."""
    from inprofundis_tui.simulation import rowsleep as RS
    from inprofundis_tui.simulation import water as W

    sim = ctx.sim
    wd = sim.world
    rs = RS.rows_of(ctx)
    base = rs.begin_pass()
    numba = sim.engine == "numba"
    (RS.wake_water_jit if numba else RS.wake_water)(sim._segstate, rs.wm, rs.wl,
                                                    rs.water_clock, rs.rc_seen)
    fn = W.tick_function(sim._rules_id, sim.engine)
    fn(wd.mat, wd.water, wd.flags, sim._solid, sim.seed32, ctx.tick, sim._mark, sim._touch,
       sim._tcnt, sim._segstate, ctx.tc)
    n = (RS.absorb_rows_jit if numba else RS.absorb_rows)(sim._segstate, rs.rc_seen, rs.wl,
                                                          base + 1)
    rs.water_clock = base + rs.height + 1
    rs.stats[0] += n
    return n


def _liquids_pass(ctx: TickContext) -> int:
    """Water, oil and lava together, one tick (``simulation/liquids.py``)."""
    from inprofundis_tui.simulation import liquids

    return liquids.run(ctx)


def _fire_pass(ctx: TickContext) -> int:
    from inprofundis_tui.simulation import fire

    return fire.run(ctx)


def _growth_pass(ctx: TickContext) -> int:
    from inprofundis_tui.simulation import growth

    return growth.run(ctx)


PASSES: list[Pass] = [
    Pass("water", _water_pass, wakes=("water",)),
    Pass("liquids", _liquids_pass, wakes=("oil", "lava"), replaces=("water",)),
    Pass("gases", gases.run, wakes=("steam", "gas"), makes=("water",)),
    Pass("granular", granular.run, wakes=("sand", "boulder")),
    # fire and lava: nothing burns or boils without a fire cell or lava; they make fire (lava
    # lights fuel) and steam (boiling)
    Pass("fire", _fire_pass, wakes=("fire", "lava"), makes=("fire", "steam")),
    Pass("growth", _growth_pass, wakes=("moss",)),  # moss only grows from moss
]


def active(present: dict[str, bool]) -> list[Pass]:
    """The passes to run for a world whose present layers/materials are ``present``."""
    on = {name for name, here in present.items() if here}
    chosen: list[Pass] = []
    changed = True
    while changed:  # close over ``makes``: a pass that can create steam switches steam on
        changed = False
        for p in PASSES:
            if p not in chosen and any(w in on for w in p.wakes):
                chosen.append(p)
                on.update(p.makes)
                changed = True
    gone = {r for p in chosen for r in p.replaces}
    return [p for p in PASSES if p in chosen and p.name not in gone]


def compile_all() -> None:
    """Compile (or load from cache) every pass's kernels on a tiny world."""
    from inprofundis_tui.core.world import World
    from inprofundis_tui.simulation.engine import Simulator

    for p in PASSES:
        if p.name == "water":
            continue
        tiny = World.empty(6, 5)
        sim = Simulator(tiny, engine="numba")
        sim.force_pipeline = True
        p.run(TickContext(sim, 0, 1))
    # the pipeline's own bookkeeping (row sleep, snapshot rows, the water pass's wake-ups)
    for rules in ("classic", "level", "pressure"):
        tiny = World.empty(16, 5)
        tiny.water[1, 3] = 4
        sim = Simulator(tiny, rules=rules, engine="numba")
        sim.force_pipeline = True
        sim.step(2)
