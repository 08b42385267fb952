"""The stress run behind ``inprofundis stress`` (SPEC section 4): random worlds, checked.

Worlds come from a seeded generator (``world_spec(seed, index)`` is a pure function), in a
fixed rotation of sizes -- tiny (1x1, one row, one column, up to 12x12), small (up to 120x60)
and big (500..1300 x 100..500; widths rarely a multiple of 8 or 32) -- and layouts (empty,
full, solid, checkerboards, random caves, rain, random rock and water), on every ruleset.

Each world is checked three ways:
1. *primary*: ``CheckedSimulator.run`` (numba, sleeping on, multi-tick calls) checks every
   invariant of ``simulation.invariants`` after every tick, inside the compiled loop;
2. *rerun*: the same world again through the shipped path, ``Simulator.step`` with the same
   call sizes: every tick's changed count and the final state must be identical;
3. *other engine*: tiny worlds on the ``python`` engine, small ones on numba with one
   ``step(1)`` call per tick (a full all-awake scan), compared with the primary run's state
   after every tick.  Big worlds skip this (the python engine is ~150x slower; an all-awake
   scan would halve the rate) -- their sleeping is compared with full scans on small worlds
   of every layout, and the rerun still checks them every tick's count and the end state.

Where the rules promise rest (level and pressure: every world is closed), tiny and small worlds
run until a tick changes nothing, within ``rest_budget`` ticks, and two ticks more; the primary
loop's ``rest_kept`` check then sees those change nothing too.

``cell_ticks`` counts the primary run's cells x ticks: each of those was checked after its tick.

Material worlds (kinds ``mtiny``, ``msmall``, ``mbig``: every cell material and fluid, eight
layouts) are built and run by ``simulation/stress_materials.py``: ``Simulator.step(1)`` per
tick with the compiled checks after each, one ``step(n)`` rerun, the python engine on tiny
ones, and rest where the layout holds no random process (``check_material_world``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation.engine import RULESETS, Simulator
from inprofundis_tui.simulation.invariants import CheckedSimulator
from inprofundis_tui.simulation.stress_materials import (
    MATERIAL_LAYOUTS, REST_LAYOUTS, MaterialRun, make_material_world, material_fault_for)

#: The rotation: water-only kinds first (as before the material worlds), then the material
#: kinds (prefix "m", ``stress_materials``).  A material world costs ~5-8x more per cell-tick
#: (the whole pass pipeline, one ``step(1)`` call per tick: measured 6e6-1e7 cell-ticks/s on
#: big material worlds against 4-6e7 on big water worlds), so the rotation holds two blocks
#: of small material worlds and one big one per four water blocks: about a fifth of the
#: run's time, and the total still passes 1e9 cell-ticks in 30 s.
_WATER_BLOCK = ("tiny", "tiny", "tiny", "tiny", "small", "small", "small", "big")
_MATERIAL_BLOCK = ("mtiny", "mtiny", "msmall", "mtiny", "mtiny", "msmall")
KINDS = (_WATER_BLOCK + _MATERIAL_BLOCK + _WATER_BLOCK + ("mbig",) + _WATER_BLOCK
         + _MATERIAL_BLOCK + _WATER_BLOCK)
WATER_KINDS = ("tiny", "small", "big")
MATERIAL_KINDS = ("mtiny", "msmall", "mbig")
LAYOUTS = ("random", "full", "solid", "checker", "cave", "rain", "water_checker", "empty")
TICKS = {"tiny": 40, "small": 160, "big": 120, "mtiny": 24, "msmall": 80, "mbig": 30}
#: Big water worlds under the pressure rules run fewer ticks: the per-body pressure pass costs
#: ~10x the level rules on random rock (measured on one 984x363 world: 7.4e6 cell-ticks/s,
#: checked run + rerun, against 8.3e7 for level on a 1278x254 one), so a third of the big
#: worlds would take most of the run's time.  Every tick of them is still checked.
BIG_PRESSURE_TICKS = 24


def ticks_for(spec) -> int:
    """Ticks of a world that is not run to rest."""
    if spec.kind == "big" and spec.rules == "pressure":
        return BIG_PRESSURE_TICKS
    return TICKS[spec.kind]
CHUNK = 64  # ticks per call while waiting for rest (each call starts all-awake)
FAULT_TICK = 10  # --inject-fault: the tick index (within its world) that gets the extra unit


@dataclass(frozen=True)
class WorldSpec:
    index: int
    seed: int  # generation seed of this world (also the world's hash seed)
    kind: str
    layout: str
    rules: str
    width: int
    height: int

    def describe(self) -> dict:
        return {
            "index": self.index, "seed": self.seed, "kind": self.kind, "layout": self.layout,
            "rules": self.rules, "width": self.width, "height": self.height,
        }


def world_spec(seed: int, index: int) -> WorldSpec:
    """The index-th world of the run with this seed (a pure function of both).

    The n-th world of a kind takes its variant from n: tiny worlds cycle their four shapes
    fastest, then the rulesets, then the layouts; small and big ones the rulesets, then the
    layouts -- so the first eight worlds hold every tiny shape and both rulesets, and a short
    run meets every combination of the common kinds."""
    rng = np.random.default_rng([seed, index])
    kind = KINDS[index % len(KINDS)]
    n = (index // len(KINDS)) * KINDS.count(kind) + KINDS[: index % len(KINDS)].count(kind)
    if kind in ("tiny", "mtiny"):
        shape, n = n % 4, n // 4
        w, h = [(1, 1), (1, int(rng.integers(2, 13))), (int(rng.integers(2, 13)), 1),
                (int(rng.integers(1, 13)), int(rng.integers(1, 13)))][shape]
    elif kind in ("small", "msmall"):
        w, h = int(rng.integers(9, 121)), int(rng.integers(2, 61))
    elif kind == "mbig":
        w, h = int(rng.integers(200, 701)), int(rng.integers(60, 251))
    else:
        w, h = int(rng.integers(500, 1301)), int(rng.integers(100, 501))
    rules = RULESETS[n % len(RULESETS)]
    layouts = MATERIAL_LAYOUTS if kind in MATERIAL_KINDS else LAYOUTS
    layout = layouts[(n // len(RULESETS)) % len(layouts)]
    return WorldSpec(index, int(rng.integers(0, 2**63)), kind, layout, rules, w, h)


def make_world(spec: WorldSpec) -> World:
    """The world a spec describes: rock, water levels, flags on wet cells, a random tick
    (material kinds: ``stress_materials.make_material_world``)."""
    if spec.kind in MATERIAL_KINDS:
        return make_material_world(spec)
    rng = np.random.default_rng([spec.seed, 1])
    h, w, lay = spec.height, spec.width, spec.layout
    world = World.empty(w, h, seed=spec.seed)
    world.tick = int(rng.integers(0, 2**33))
    yy, xx = np.indices((h, w))
    levels = rng.integers(1, M.CAPACITY + 1, (h, w))
    rock = np.zeros((h, w), bool)
    wet = np.zeros((h, w), bool)
    if lay == "random":
        rock = rng.random((h, w)) < rng.choice([0.1, 0.3, 0.5])
        wet = rng.random((h, w)) < rng.choice([0.2, 0.5, 0.9])
    elif lay == "full":
        wet[:] = True
        levels[:] = M.CAPACITY
    elif lay == "solid":
        rock[:] = True
    elif lay == "checker":
        rock = (yy + xx) % 2 == 1
        wet = ~rock
    elif lay == "cave":
        rock = _cave(rng, h, w)
        wet = (yy < h * 0.5) & (rng.random((h, w)) < 0.8)
    elif lay == "rain":
        wet = rng.random((h, w)) < 0.3
        levels = rng.integers(1, 3, (h, w))
    elif lay == "water_checker":
        wet = (yy + xx) % 2 == 0
        levels[:] = M.CAPACITY
    wet &= ~rock
    world.mat[:] = np.where(rock, np.where(rng.random((h, w)) < 0.5, M.ROCK, M.DIRT), M.AIR)
    world.water[:] = np.where(wet, levels, 0)
    world.flags[:] = np.where(wet, rng.choice(np.array([0, 1, 3], np.uint8), (h, w)), 0)
    return world


def _cave(rng, h: int, w: int) -> np.ndarray:
    """Rock of a random cave: noise smoothed by the 4-5 majority rule (outside is rock)."""
    rock = rng.random((h, w)) < 0.45
    for _ in range(4):
        pad = np.pad(rock, 1, constant_values=True).astype(np.int8)
        n = sum(pad[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
                for dy in (-1, 0, 1) for dx in (-1, 0, 1))
        rock = n >= 5
    return rock


def rest_budget(width: int, height: int) -> int:
    """Ticks within which a closed world under the level rules must come to rest.

    Proportional to size: water falls a row a tick and a level evens out along a row about a
    cell a tick.  Over 2040 tiny and small stress worlds (seeds 0-5, every layout) the slowest
    came to rest after 8.6 x (width + height) ticks (986 ticks, a 61x54 cave); the budget
    leaves a margin of ~4x on that."""
    return 64 + 32 * (width + height)


@dataclass
class Violation:
    world: WorldSpec
    check: str  # an invariant name, "rerun", "other_engine", "rest_reached" or "exception"
    tick: int | None = None
    x: int | None = None
    y: int | None = None
    detail: str = ""

    def describe(self) -> dict:
        return {"world": self.world.describe(), "check": self.check, "tick": self.tick,
                "cell": None if self.x is None else [self.x, self.y], "detail": self.detail}


@dataclass
class Totals:
    worlds: int = 0
    cell_ticks: int = 0  # primary run: checked after every tick
    rerun_cell_ticks: int = 0
    other_cell_ticks: int = 0
    by_rules: dict = field(default_factory=dict)
    cell_ticks_by_layout: dict = field(default_factory=dict)
    cell_ticks_by_kind: dict = field(default_factory=dict)
    seconds_by_kind: dict = field(default_factory=dict)
    rest_worlds: int = 0  # worlds that had to come to rest, and did
    rest_ticks_max: int = 0  # the slowest of them: ticks until a tick changed nothing
    rest_budget_share_max: float = 0.0  # ... as a share of its budget
    violations: list = field(default_factory=list)


def _first_diff(a: np.ndarray, b: np.ndarray):
    """(x, y) of the first differing cell of two (..., H, W) stacks, else None."""
    where = np.argwhere((a != b).reshape(-1, *a.shape[-2:]).any(axis=0))
    return None if where.size == 0 else (int(where[0][1]), int(where[0][0]))


def _state(world: World) -> np.ndarray:
    return world.cells


def check_world(spec: WorldSpec, totals: Totals, fault=None) -> None:
    """Run one world's three checks, adding to ``totals`` (violations included)."""
    if spec.kind in MATERIAL_KINDS:
        return check_material_world(spec, totals, fault)
    world0 = make_world(spec)
    cells = spec.width * spec.height
    expect_rest = spec.rules in ("level", "pressure") and spec.kind != "big"  # both promise rest
    record = spec.kind != "big"

    # 1. primary: invariants after every tick, in multi-tick calls.
    primary = world0.copy()
    cs = CheckedSimulator(primary, spec.rules)
    calls, counts, hists = [], [], []

    def run(n, fault=None):
        changed, bad, hist = cs.run(n, fault=fault, record=record)
        calls.append(len(changed))
        counts.append(changed)
        if record:
            hists.append(hist)
        totals.cell_ticks += cells * len(changed)
        lay = totals.cell_ticks_by_layout
        lay[spec.layout] = lay.get(spec.layout, 0) + cells * len(changed)
        if bad is not None:
            totals.violations.append(Violation(
                spec, bad["invariant"], bad["tick"], bad["x"], bad["y"],
                f"got {bad['got']}, want {bad['want']}"))
        return changed, bad

    if expect_rest:
        budget = rest_budget(spec.width, spec.height)
        done, bad = 0, None
        while bad is None and done < budget:
            changed, bad = run(min(CHUNK, budget - done), fault if done == 0 else None)
            done += len(changed)
            if (changed == 0).any():
                break
        if bad is None:
            quiet = np.nonzero(np.concatenate(counts) == 0)[0]
            if len(quiet) == 0:
                totals.violations.append(Violation(
                    spec, "rest_reached", world0.tick + done,
                    detail=f"{spec.rules} rules: no tick without change within {budget} ticks"))
                return
            totals.rest_worlds += 1
            totals.rest_ticks_max = max(totals.rest_ticks_max, int(quiet[0]) + 1)
            totals.rest_budget_share_max = max(totals.rest_budget_share_max,
                                               (int(quiet[0]) + 1) / budget)
            _, bad = run(2)  # rest_kept: these must change nothing either
    else:
        _, bad = run(ticks_for(spec), fault)
    if bad is not None:
        return
    counts = np.concatenate(counts)
    ticks = len(counts)

    # 2. rerun through the shipped path, same call sizes.
    again = world0.copy()
    sim = Simulator(again, spec.rules, "numba")
    counts2 = np.concatenate([sim.step(n) for n in calls])
    totals.rerun_cell_ticks += cells * ticks
    if not np.array_equal(counts, counts2) or not again.same_cells(primary):
        t = int(np.argmax(counts != counts2)) if not np.array_equal(counts, counts2) else ticks - 1
        cell = _first_diff(_state(again), _state(primary))
        totals.violations.append(Violation(
            spec, "rerun", world0.tick + t, *(cell or (None, None)),
            detail="Simulator.step differs from the checked run"))
        return

    # 3. the other engine (tiny: python) or a full scan every tick (small), tick by tick.
    if not record:
        return
    hist = np.concatenate(hists)
    other = world0.copy()
    engine = "python" if spec.kind == "tiny" else "numba"
    osim = Simulator(other, spec.rules, engine)
    for t in range(ticks):
        c = int(osim.step(1)[0])
        cell = _first_diff(_state(other), hist[t])
        if cell is not None or c != counts[t]:
            totals.violations.append(Violation(
                spec, "other_engine", world0.tick + t, *(cell or (None, None)),
                detail=f"{engine} step(1) x n: changed {c} vs {counts[t]}"))
            return
    totals.other_cell_ticks += cells * ticks


def check_material_world(spec: WorldSpec, totals: Totals, fault=None) -> None:
    """A material world's checks (``stress_materials``): the primary run, ``step(1)`` per tick
    with every invariant after each; the same world in one ``step(n)`` call (rerun and
    step(n) == n x step(1)); tiny worlds on the python engine, tick by tick."""
    world0 = make_world(spec)
    cells = spec.width * spec.height
    expect_rest = spec.layout in REST_LAYOUTS and spec.rules != "classic" and spec.kind != "mbig"
    primary = world0.copy()
    run = MaterialRun(primary, spec.rules, record=spec.kind == "mtiny", rest_promised=expect_rest)
    lay = totals.cell_ticks_by_layout
    budget = rest_budget(spec.width, spec.height) if expect_rest else TICKS[spec.kind]
    extra = None  # ticks still to run after the first quiet tick (rest_kept)
    for i in range(budget):
        c, bad = run.tick(fault if fault is not None and i == fault[0] else None)
        totals.cell_ticks += cells
        lay[spec.layout] = lay.get(spec.layout, 0) + cells
        if bad is not None:
            detail = f"got {bad['got']}, want {bad['want']}"
            if "fluid" in bad:
                detail = f"{bad['fluid']}: {detail}"
            totals.violations.append(Violation(spec, bad["invariant"], bad["tick"], bad["x"],
                                               bad["y"], detail))
            return
        if expect_rest:
            if extra is None and c == 0:
                totals.rest_worlds += 1
                totals.rest_ticks_max = max(totals.rest_ticks_max, i + 1)
                totals.rest_budget_share_max = max(totals.rest_budget_share_max,
                                                   (i + 1) / budget)
                extra = 2
            elif extra is not None:
                extra -= 1
                if extra == 0 and (fault is None or i >= fault[0]):
                    break
    else:
        if expect_rest and extra is None:
            totals.violations.append(Violation(
                spec, "rest_reached", world0.tick + budget,
                detail=f"{spec.rules} rules: no tick without change within {budget} ticks"))
            return
    counts = np.array(run.counts, np.int64)
    ticks = len(counts)

    # 2. the same world in one step(n) call: a rerun, and step(n) == n x step(1).
    again = world0.copy()
    sim = Simulator(again, spec.rules, "numba")
    counts2 = sim.step(ticks)
    totals.rerun_cell_ticks += cells * ticks
    if not np.array_equal(counts, counts2) or not again.same_cells(primary):
        t = int(np.argmax(counts != counts2)) if not np.array_equal(counts, counts2) else ticks - 1
        cell = _first_diff(_state(again), _state(primary))
        totals.violations.append(Violation(
            spec, "rerun", world0.tick + t, *(cell or (None, None)),
            detail=f"one step({ticks}) call differs from {ticks} x step(1)"))
        return

    # 3. tiny worlds on the python engine, tick by tick.
    if run.hist is None:
        return
    other = world0.copy()
    osim = Simulator(other, spec.rules, "python")
    for t in range(ticks):
        c = int(osim.step(1)[0])
        cell = _first_diff(_state(other), run.hist[t])
        if cell is not None or c != counts[t]:
            totals.violations.append(Violation(
                spec, "other_engine", world0.tick + t, *(cell or (None, None)),
                detail=f"python step(1) x n: changed {c} vs {counts[t]}"))
            return
    totals.other_cell_ticks += cells * ticks


def fault_for(spec: WorldSpec):
    """(tick index, x, y) of an open cell that can take one more unit, or None.  Small water
    worlds get a unit of water, material worlds (not tiny) a unit of oil."""
    if spec.kind in ("msmall", "mbig"):
        return material_fault_for(spec)
    world = make_world(spec)
    room = ~world.solid & (world.water < M.CAPACITY)
    if spec.kind != "small" or not room.any():
        return None
    y, x = np.argwhere(room)[0]
    return (FAULT_TICK, int(x), int(y))


def stress(seconds: float, seed: int = 0, inject_fault: bool = False, clock=time.perf_counter,
           kinds=KINDS):
    """Check worlds until ``seconds`` have passed (and, with a fault, until it was injected).
    Returns the JSON summary as a dict.  ``kinds``: the sizes to run (others are skipped, not
    counted) -- with the kernels as plain Python (``NUMBA_DISABLE_JIT=1``) one big world takes
    hours, so the coverage run keeps to tiny and small ones."""
    from inprofundis_tui.simulation.engine import compile_kernels

    compile_kernels()
    CheckedSimulator(World.empty(3, 2)).run(1)  # JIT/cache load is not stress time
    warm = World.empty(3, 3)
    warm.mat[0, 0], warm.mat[0, 1], warm.mat[2, 2] = M.SAND, M.FIRE, M.PLAYER
    warm.fluid(M.OIL)[1, 1] = 2
    MaterialRun(warm, "level", record=False).tick()
    totals = Totals()
    fault_info = None
    t0 = clock()
    index = 0
    while clock() - t0 < seconds or (inject_fault and fault_info is None):
        spec = world_spec(seed, index)
        index += 1
        if spec.kind not in kinds:
            continue
        fault = fault_for(spec) if inject_fault and fault_info is None else None
        if fault is not None:
            fault_info = {"world": spec.index, "tick": make_world(spec).tick + fault[0],
                          "cell": [fault[1], fault[2]]}
        c0, s0 = totals.cell_ticks, time.perf_counter()
        try:
            check_world(spec, totals, fault)
        except Exception as e:  # a crash in a kernel is a finding, not the end of the run
            totals.violations.append(Violation(spec, "exception", detail=repr(e)))
        k = totals.cell_ticks_by_kind
        k[spec.kind] = k.get(spec.kind, 0) + totals.cell_ticks - c0
        k = totals.seconds_by_kind
        k[spec.kind] = k.get(spec.kind, 0) + time.perf_counter() - s0
        totals.worlds += 1
        totals.by_rules[spec.rules] = totals.by_rules.get(spec.rules, 0) + 1
    elapsed = clock() - t0
    first = totals.violations[0].describe() if totals.violations else None
    return {
        "worlds": totals.worlds,
        "cell_ticks": totals.cell_ticks,
        "rerun_cell_ticks": totals.rerun_cell_ticks,
        "other_engine_cell_ticks": totals.other_cell_ticks,
        "violations": len(totals.violations),
        "first_violation": first,
        "seconds": round(elapsed, 3),
        "cell_ticks_per_second": int(totals.cell_ticks / elapsed) if elapsed > 0 else None,
        "seed": seed,
        "worlds_by_rules": totals.by_rules,
        "cell_ticks_by_layout": totals.cell_ticks_by_layout,
        "cell_ticks_by_kind": totals.cell_ticks_by_kind,
        "seconds_by_kind": {k: round(v, 3) for k, v in totals.seconds_by_kind.items()},
        "rest": {"worlds": totals.rest_worlds, "ticks_max": totals.rest_ticks_max,
                 "budget_share_max": round(totals.rest_budget_share_max, 4)},
        "fault": fault_info,
    }
