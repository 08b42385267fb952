"""The pre-settling warm-up: bring a world's liquids to rest before play, three ways.

1. ``settle_ticks``: N ordinary ticks (what the article does: preliminary cycles).
2. ``settle_until_rest``: ordinary ticks until one tick changes nothing, under an optional tick
   or time budget.
3. ``settle_fast``: move every body of water straight to where it rests
   (``generation.quickwater``: basins filled bottom-up, exact unit counts, level surfaces), then
   ordinary ticks until at rest -- normally the very first tick already changes nothing.

"At rest" is always judged the same way: ``Simulator.step`` reports 0 changed cells for a tick
under the given rules (default: the project's default rules).  Rest is absorbing: a tick that
changes nothing leaves the same state for the next one, and whether a cell moves never depends
on the tick number or the flow flags (only which way it moves does), so a world at rest stays at
rest when written to a level file (which stores neither) and loaded at tick 0.

``make_cave`` is what ``inprofundis generate`` and the app call: generate + fast settle.
``progress`` callables receive ``generation.progress.Progress`` at most ~10 times a second.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

from inprofundis_tui.core.world import World
from inprofundis_tui.generation.progress import Progress, Throttle  # noqa: F401 (re-export)
from inprofundis_tui.simulation.engine import DEFAULT_RULES, Simulator

#: Seconds of ticks between progress reports / budget checks.
CHUNK_SECONDS = 0.1


@dataclass
class SettleReport:
    method: str  # "ticks", "until_rest" or "fast"
    ticks: int  # ordinary ticks run
    seconds: float  # wall time of the whole warm-up
    changed_last: int  # cells changed in the last tick run (-1: no tick ran)
    at_rest: bool  # the last tick changed nothing
    water: int  # total water units (every method keeps it exactly)
    rest_tick: int | None = None  # 1-based tick whose step changed 0 cells, if one did
    stopped: str = ""  # "rest", "ticks" (tick budget), "seconds" (time budget)
    place_seconds: float = 0.0  # fast: seconds of the placement phase
    placed: bool = False  # fast: the placement ran (False: it declined, ticks did it all)
    rules: str = DEFAULT_RULES

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def _eta_from_decay(history: list[tuple[int, int]], sec_per_tick: float) -> float | None:
    """Extrapolate an exponential decay of the changed count to zero (None: not decaying)."""
    if len(history) < 2:
        return None
    (t0, c0), (t1, c1) = history[0], history[-1]
    if c1 <= 0 or c0 <= c1 or t1 <= t0:
        return None
    per_tick = math.log(c0 / c1) / (t1 - t0)
    return math.log(c1 + 1) / per_tick * sec_per_tick


def _run_ticks(world: World, rules: str, max_ticks: int | None, max_seconds: float | None,
               stop_at_rest: bool, throttle: Throttle, t_start: float, phase: str = "settling"):
    """Tick in chunks of about CHUNK_SECONDS.  Returns (ticks, changed_last, rest_tick, stopped)."""
    sim = Simulator(world, rules=rules)
    ticks = 0
    changed_last = -1
    rest_tick = None
    chunk = 1
    sec_per_tick = 0.0
    history: list[tuple[int, int]] = []
    while True:
        if max_ticks is not None and ticks >= max_ticks:
            return ticks, changed_last, rest_tick, "ticks"
        n = chunk if max_ticks is None else min(chunk, max_ticks - ticks)
        if max_seconds is not None:
            left = max_seconds - (time.perf_counter() - t_start)
            if left <= 0:
                return ticks, changed_last, rest_tick, "seconds"
            if sec_per_tick > 0:  # do not overrun the budget by more than about one tick
                n = max(1, min(n, int(left / sec_per_tick)))
        t0 = time.perf_counter()
        out = sim.step(n)
        dt = time.perf_counter() - t0
        if stop_at_rest:
            zeros = (out == 0).nonzero()[0]
            if len(zeros):
                # The ticks after the first quiet one changed nothing either (rest is absorbing).
                rest_tick = ticks + int(zeros[0]) + 1
        ticks += n
        changed_last = int(out[-1])
        sec_per_tick = dt / n
        history = (history + [(ticks, changed_last)])[-20:]
        eta = None
        fraction = None
        if max_ticks is not None:
            eta = (max_ticks - ticks) * sec_per_tick
            fraction = ticks / max_ticks if max_ticks else 1.0
        if max_seconds is not None:
            left = max(max_seconds - (time.perf_counter() - t_start), 0.0)
            eta = left if eta is None else min(eta, left)
        if stop_at_rest:
            decay = _eta_from_decay(history, sec_per_tick)
            if decay is not None:
                eta = decay if eta is None else min(eta, decay)
        throttle(phase, ticks=ticks, changed=changed_last, eta=eta, fraction=fraction)
        if rest_tick is not None:
            return ticks, 0, rest_tick, "rest"
        # Grow the chunk towards CHUNK_SECONDS so reports stay ~10 a second and cheap.
        if dt < CHUNK_SECONDS / 2:
            chunk = min(chunk * 2, 4096)
        elif dt > CHUNK_SECONDS * 2 and chunk > 1:
            chunk //= 2


def _check_budget(max_ticks, max_seconds):
    if max_ticks is not None and max_ticks < 0:
        raise ValueError(f"max_ticks must be 0 or more, got {max_ticks}")
    if max_seconds is not None and max_seconds < 0:
        raise ValueError(f"max_seconds must be 0 or more, got {max_seconds}")


def settle_ticks(world: World, ticks: int, rules: str = DEFAULT_RULES, progress=None) -> SettleReport:
    """Method 1: exactly ``ticks`` ordinary ticks."""
    _check_budget(ticks, None)
    t = time.perf_counter()
    throttle = Throttle(progress, t)
    n, changed, _rest, _stopped = _run_ticks(world, rules, ticks, None, False, throttle, t)
    throttle("settling", force=True, ticks=n, changed=changed, eta=0.0, fraction=1.0)
    return SettleReport("ticks", n, time.perf_counter() - t, changed, changed == 0,
                        world.total_water(), stopped="ticks", rules=rules)


def settle_until_rest(world: World, max_ticks: int | None = None, max_seconds: float | None = None,
                      rules: str = DEFAULT_RULES, progress=None) -> SettleReport:
    """Method 2: ordinary ticks until one changes nothing, or a budget runs out."""
    _check_budget(max_ticks, max_seconds)
    t = time.perf_counter()
    throttle = Throttle(progress, t)
    n, changed, rest, stopped = _run_ticks(world, rules, max_ticks, max_seconds, True, throttle, t)
    throttle("settling", force=True, ticks=n, changed=changed, eta=0.0)
    return SettleReport("until_rest", n, time.perf_counter() - t, changed, rest is not None,
                        world.total_water(), rest_tick=rest, stopped=stopped, rules=rules)


def settle_fast(world: World, max_ticks: int | None = None, max_seconds: float | None = None,
                rules: str = DEFAULT_RULES, progress=None) -> SettleReport:
    """Method 3: place the water where it rests, then ordinary ticks until at rest."""
    from inprofundis_tui.generation.quickwater import quick_settle

    _check_budget(max_ticks, max_seconds)
    t = time.perf_counter()
    throttle = Throttle(progress, t)
    throttle("place water", force=True)
    before = world.total_water()
    diag = quick_settle(world)
    if world.total_water() != before:  # quick_settle conserves units; never trust, check
        raise AssertionError("fast settle changed the amount of water")
    place = time.perf_counter() - t
    n, changed, rest, stopped = _run_ticks(world, rules, max_ticks, max_seconds, True, throttle, t)
    throttle("settling", force=True, ticks=n, changed=changed, eta=0.0)
    return SettleReport("fast", n, time.perf_counter() - t, changed, rest is not None,
                        world.total_water(), rest_tick=rest, stopped=stopped,
                        place_seconds=place, placed=diag["leftover"] == 0, rules=rules)


#: Ordinary ticks the warm-up of a generated cave may take to come to rest after the
#: placements (they are at rest by construction, so normally one tick); a tick budget, not a
#: time budget, so the result never depends on the machine's speed.
SETTLE_TICKS = 256


def make_cave(seed: int, width: int, height: int, depth: int = 1, settle: bool = True,
              progress=None) -> World:
    """A generated cave, pre-settled (unless ``settle=False``): what ``generate`` writes.

    Pre-settling: the fast water placement, then the contents that sit on the settled water
    (``generation.wetcontents``: gas domes, lava pools and pits, oil layers), ordinary ticks of the default rules
    until at rest (at most SETTLE_TICKS), moss grown to saturation, ticks until at rest again.
    An attempt that does not come to rest within the budget, burns, or loses its walk from
    the start to the exit (``generation.walkable``: on foot, dry, no fall longer than safe) is
    rejected and the generator's next attempt is used: a cave that is
    not at rest is never returned.

    The returned world is exactly what its level file loads as: tick 0, flags clear (at rest
    that changes nothing, see the module doc).  ``world.meta["settle"]`` holds the report.
    """
    from inprofundis_tui.generation.caves import generate_with_settled_water

    t = time.perf_counter()
    throttle = Throttle(progress, t)

    def relay(info: Progress) -> None:  # one clock for the whole run
        if progress is not None:
            progress(Progress(info.phase, info.ticks, info.changed,
                              time.perf_counter() - t, info.eta, info.fraction))

    first = 0
    rejected = []
    while True:
        world, water = generate_with_settled_water(
            seed, width, height, depth, first_attempt=first,
            on_stage=lambda stage: throttle(f"generate: {stage}", force=True))
        world.meta["generate_seconds"] = time.perf_counter() - t
        if not settle:
            return world
        report, why = _pre_settle(world, water, seed, depth,
                                  relay if progress is not None else None)
        if not why:
            break
        rejected.append(f"attempt {world.meta['attempt']}: {why}")
        first = world.meta["attempt"] + 1
    world.meta["settle"] = report.as_dict()
    if rejected:
        world.meta["rejected"] = rejected
    world.tick = 0
    world.flags[:] = 0
    world.timer[:] = 0
    return world


def _pre_settle(world: World, water, seed: int, depth: int,
                progress) -> tuple[SettleReport, str]:
    """Settle one attempt in place (``water``: its fast-settled water, from the generator).
    Returns (report, the reason it fails; "" if it passes)."""
    from inprofundis_tui.core import materials as M
    from inprofundis_tui.generation import wetcontents as wet
    from inprofundis_tui.generation.caves import attempt_key
    from inprofundis_tui.generation import walkable
    from inprofundis_tui.generation.solids import dilate, dilate4
    from inprofundis_tui.generation.strata import strata_for_depth

    t = time.perf_counter()
    if progress is not None:
        progress(Progress("place water", 0, -1, 0.0, None, None))
    # The fast water placement (the generator already computed it for the markers).
    world.water[...] = water
    world.flags[:] = 0
    place = time.perf_counter() - t
    placed = SettleReport("fast", 0, place, -1, False, world.total_water(), place_seconds=place,
                          placed=True)
    strata = strata_for_depth(depth)
    attempt = int(world.meta["attempt"])
    # Every cell the walk from the start to the exit passes (``walkable``): no lava or oil on
    # it or beside it, no gas body touching it or beside it (the walker breathes there).
    path = walkable.route_cells(world)
    if path is None:
        return placed, "no walk to the exit after the water settled"
    forbid = dilate(path, 1)
    cave = wet.cave_mask(world)
    gas = wet.gas_domes(world, strata, attempt_key(seed, attempt, purpose=4), dilate4(path),
                        cave)
    pools = wet.lava_pools(world, strata, attempt_key(seed, attempt, purpose=1), forbid, cave)
    pits = wet.lava_pits(world, strata, attempt_key(seed, attempt, purpose=5), forbid, cave)
    wet.cool_wood_near_lava(world)
    oiled = wet.oil_layers(world, strata, attempt_key(seed, attempt, purpose=2), forbid, cave)
    first = settle_until_rest(world, max_ticks=SETTLE_TICKS, progress=progress)
    ticks = first.ticks
    if not first.at_rest:
        return first, f"not at rest after {SETTLE_TICKS} ticks"
    moss = wet.saturate_moss(world, strata, attempt_key(seed, attempt, purpose=3), cave)
    last = settle_until_rest(world, max_ticks=SETTLE_TICKS, progress=progress)
    ticks += last.ticks
    report = SettleReport("fast", ticks, time.perf_counter() - t, last.changed_last, last.at_rest,
                          world.total_water(), rest_tick=ticks if last.at_rest else None,
                          stopped=last.stopped, place_seconds=place, placed=True,
                          rules=last.rules)
    if progress is not None:  # the total over both runs
        progress(Progress("settling", ticks, last.changed_last, 0.0, 0.0, None))
    world.meta.update(gas_dome_units=gas, lava_pools=pools, lava_pits=pits, oil_lakes=oiled, moss_cells=moss)
    if not last.at_rest:
        return report, f"not at rest after moss ({SETTLE_TICKS} ticks)"
    if (world.mat == M.FIRE).any():
        return report, "something caught fire"
    if not walkable.has_walk(world):
        return report, "the walk to the exit was lost"
    world.validate()
    return report, ""
