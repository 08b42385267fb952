"""The liquids pass (simulation/liquids.py): water, oil and lava sharing cells, layering by
density, viscosity; hand-built cases, then properties over random small worlds.

Two levels: ``LiquidsOnly`` runs the pass alone (its own rules: each fluid's mass exact, rest,
layering -- in the whole pipeline lava touching water turns to rock and steam, so lava and water
never lie layered at rest there), and ``Simulator`` runs every pass (the ledger exact, engines
identical, ``step(n)`` == n x ``step(1)`` with fire and the rest switched on).
Worlds stay small (up to 10x8) so the pure-Python engine keeps the file fast.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation import liquids as LQ
from inprofundis_tui.simulation import passes as P
from inprofundis_tui.simulation.engine import Simulator

FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
RULES = ("classic", "level")
#: Every ruleset: the default ``pressure`` adds pressure for every liquid (pressure_liquids.py).
ALL_RULES = ("classic", "level", "pressure")
LIQ = (M.WATER, M.OIL, M.LAVA)


# ---------------------------------------------------------------- helpers
def units(world) -> tuple[int, int, int]:
    return tuple(int(world.fluid(f).sum(dtype=np.int64)) for f in LIQ)


def unit_heights(world, fluid: int) -> np.ndarray:
    """Height of every unit of ``fluid``: 8 x (rows above the floor) + its place in its cell's
    stack (lava at the bottom, then water, then oil)."""
    h = world.height
    out = []
    below = {M.LAVA: [], M.WATER: [M.LAVA], M.OIL: [M.LAVA, M.WATER]}[fluid]
    for y, x in zip(*np.nonzero(world.fluid(fluid))):
        base = 8 * (h - 1 - y) + sum(int(world.fluid(g)[y, x]) for g in below)
        out.extend(range(base, base + int(world.fluid(fluid)[y, x])))
    return np.array(out, np.int64)


def layered(world) -> list[str]:
    """SPEC 7 in a closed vessel: every oil unit stands above every water unit, every water unit
    above every lava unit.  "Above" = no unit of the lighter liquid lies lower than any unit of
    the heavier one (with whole units, two cells of one row may hold a surface at levels v and
    v+1, so a lighter unit can stand beside -- never under -- a heavier one)."""
    out = []
    for light, heavy in ((M.OIL, M.WATER), (M.WATER, M.LAVA), (M.OIL, M.LAVA)):
        a, b = unit_heights(world, light), unit_heights(world, heavy)
        if len(a) and len(b) and a.min() < b.max():
            out.append(f"{M.FLUID_NAMES[light]} unit at height {a.min()} under a "
                       f"{M.FLUID_NAMES[heavy]} unit at {b.max()}")
    return out


def potential(world) -> int:
    """sum over units of density x height (the quantity the level rules always lower)."""
    return sum(int(M.DENSITY[f]) * int(unit_heights(world, f).sum()) for f in LIQ)


class LiquidsOnly:
    """Ticks a world with the liquids pass alone (no reactions, no gases): ``step`` returns the
    changed-cell count of each tick, like ``Simulator.step``."""

    def __init__(self, world, rules="level", engine="numba"):
        self.world = world
        self.sim = Simulator(world, rules=rules, engine=engine)

    def step(self, ticks=1) -> np.ndarray:
        out = np.zeros(ticks, np.int64)
        for i in range(ticks):
            before = self.world.cells.copy()
            LQ.run(P.TickContext(self.sim, self.world.tick, i + 1))
            out[i] = int((before != self.world.cells).any(axis=0).sum())
            self.world.tick += 1
        return out


def run_to_rest(world, rules="level", budget=3000, engine="numba") -> int:
    """Ticks of the liquids pass alone until one changes nothing (-1: not within budget)."""
    sim = LiquidsOnly(world, rules=rules, engine=engine)
    for t in range(1, budget + 1):
        if sim.step(1)[0] == 0:
            return t
    return -1


def vessel(inside: list[str]) -> World:
    """A closed rock box around the given rows (each char: '.' air, '~' water 8, 'O' oil 8,
    'L' lava 8, '#' rock, or a digit d: d units of water)."""
    from inprofundis_tui.core.levelfile import parse_level

    width = max(len(r) for r in inside) + 2
    rows = ["#" * width] + ["#" + r.ljust(width - 2, ".") + "#" for r in inside] + ["#" * width]
    return parse_level("\n".join(rows) + "\n", "<test>")


# ---------------------------------------------------------------- hand-built cases
def test_oil_poured_under_water_rises_and_floats():
    w = vessel(["......", "~~~~~~", "~~~~~~", "OOOOOO"])
    assert units(w) == (96, 48, 0)
    at = run_to_rest(w)
    assert at > 0
    assert units(w) == (96, 48, 0)
    assert (w.oil[2, 1:7] == 8).all() and (w.water[3:5, 1:7] == 8).all()  # oil on top
    assert layered(w) == []


def test_oil_rises_one_row_a_tick():
    w = vessel(["~", "~", "~", "O"])  # a one-cell-wide column: oil at the bottom
    sim = Simulator(w)
    rows = []
    for _ in range(3):
        sim.step(1)
        rows.append(int(np.nonzero(w.oil[:, 1])[0][0]))
    assert rows == [3, 2, 1]  # row 4 -> 3 -> 2 -> 1: one row per tick, nothing teleports


def test_lava_sinks_under_water():
    w = vessel(["LLL", "~~~", "~~~"])
    at = run_to_rest(w)
    assert at > 0 and units(w) == (48, 0, 24)
    assert (w.lava[3, 1:4] == 8).all() and (w.water[1:3, 1:4] == 8).all()


def test_closed_vessel_with_all_three_comes_to_rest_layered_every_unit_ordered():
    w = vessel(["..O~L.~~O.", "L~O.~3LO..", "~OL~O~..L~", "O~~LO.L~O~", ".........."])
    before = units(w)
    at = run_to_rest(w, budget=5000)
    assert at > 0, "no rest"
    assert units(w) == before
    assert layered(w) == []
    # each liquid's surface is level within one unit: the interfaces are flat
    tot = w.liquid_total()
    for y in range(1, w.height - 1):
        row = tot[y, 1:-1]
        if 0 < row.max() < 8:
            assert row.max() - row.min() <= 1, (y, row)


def test_mixed_cell_stack_pours_heaviest_first():
    w = World.empty(1, 2)
    w.water[0, 0], w.oil[0, 0], w.lava[0, 0] = 2, 3, 2
    w.water[1, 0] = 5  # room for 3 below
    LiquidsOnly(w).step(1)
    # lava 2 then water 1 pour into the room; oil stays on top
    assert (w.lava[1, 0], w.water[1, 0], w.oil[1, 0]) == (2, 6, 0)
    assert (w.lava[0, 0], w.water[0, 0], w.oil[0, 0]) == (0, 1, 3)


def spread_width(fluid: int, ticks: int) -> int:
    w = World.empty(41, 4)
    w.mat[3, :] = M.ROCK
    w.fluid(fluid)[0:3, 20] = 8
    Simulator(w).step(ticks)  # one liquid alone: the whole pipeline (no reactions happen)
    return int((w.fluid(fluid)[2] > 0).sum())


def test_lava_spreads_slower_than_oil_slower_than_water():
    wa, oi, la = (spread_width(f, 20) for f in (M.WATER, M.OIL, M.LAVA))
    assert wa > oi > la, (wa, oi, la)


def test_viscosity_is_a_visible_wait():
    """A lava cell that could spread waits three ticks (its counter counts: those ticks change
    the cell), then moves: a slow liquid is never mistaken for one at rest.  (The ``level``
    rules: under ``pressure`` a full cell also pushes by pressure, ``pressure_liquids.py``.)"""
    w = World.empty(3, 1)
    w.lava[0, 1] = 8
    sim = Simulator(w, rules="level")  # (lava alone: the fire pass runs too, finds nothing)
    counts = sim.step(4)
    assert counts.tolist() == [1, 1, 1, 3]  # three ticks of waiting, then it spreads
    assert sorted(w.lava[0].tolist()) == [2, 3, 3]  # floor(d/2) a side, as water
    assert sim.step(2).tolist() == [0, 0]
    w2 = World.empty(3, 1)
    w2.water[0, 1] = 6
    w2.oil[0, 1] = 2  # oil on top moves first, after one tick of waiting
    c2 = Simulator(w2, rules="level").step(2)
    assert c2.tolist() == [1, 3] and w2.oil[0].tolist() == [1, 0, 1]


def test_water_slides_under_a_neighbouring_cell_of_oil():
    w = vessel(["~O"])
    run_to_rest(w)
    assert layered(w) == []
    assert w.oil[1, 1:3].sum() == 8 and w.water[1, 1:3].sum() == 8
    assert w.water[1, 1] == w.water[1, 2] == 4  # the interface is level


def test_the_pass_replaces_water_only_when_oil_or_lava_is_present():
    names = lambda **kw: [p.name for p in P.active(dict(dict(water=True), **kw))]  # noqa: E731
    assert names() == ["water"]
    assert names(oil=True) == ["liquids"]
    assert "liquids" in names(lava=True) and "water" not in names(lava=True)
    assert names(water=False, oil=True) == ["liquids"]
    w = vessel(["~~..", "3..."])
    assert [p.name for p in Simulator(w).active_passes()] == ["water"]
    w.oil[1, 3] = 1
    assert [p.name for p in Simulator(w).active_passes()] == ["liquids"]


def test_classic_keeps_its_restless_flaw_with_oil():
    w = vessel(["OO.......", "~~~~~~~~~"])
    w.oil[1, 1] = 5
    w.oil[1, 2] = 0
    changed = Simulator(w, rules="classic").step(300)
    assert changed[-20:].min() > 0  # still moving (single units hop)
    assert units(w) == (72, 5, 0)


# ---------------------------------------------------------------- random worlds
@st.composite
def worlds(draw, max_w: int = 10, max_h: int = 8, rock=True):
    """A random world: rock/air cells, each open cell holding random water, oil and lava with a
    total of at most 8, random flow flags (and wait counters), any seed and start tick."""
    w = draw(st.integers(1, max_w))
    h = draw(st.integers(1, max_h))
    n = w * h
    rock_share = draw(st.sampled_from([0.0, 0.1, 0.3])) if rock else 0.0
    wet_share = draw(st.sampled_from([0.2, 0.5, 0.9]))
    rolls = np.array(draw(st.lists(st.integers(0, 999), min_size=n, max_size=n))).reshape(h, w)
    amounts = np.array(draw(st.lists(st.tuples(st.integers(0, 8), st.integers(0, 8),
                                               st.integers(0, 8)), min_size=n, max_size=n)))
    flags = np.array(draw(st.lists(st.sampled_from([0, 1, 3, 64, 129, 195]), min_size=n,
                                   max_size=n))).reshape(h, w)
    world = World.empty(w, h, seed=draw(st.integers(0, 2**32 - 1)))
    world.tick = draw(st.integers(0, 1000))
    solid = rolls < rock_share * 1000
    world.mat[solid] = M.ROCK
    wet = ~solid & ((rolls % 997) < wet_share * 997)
    a = amounts.reshape(h, w, 3)
    for y in range(h):
        for x in range(w):
            if not wet[y, x]:
                continue
            left = M.CAPACITY
            for f in LIQ:
                v = min(int(a[y, x, f]), left)
                world.fluid(f)[y, x] = v
                left -= v
    world.flags[:] = np.where(wet, flags, 0)
    return world


rules_st = st.sampled_from(ALL_RULES)


@settings(FAST, max_examples=250)
@given(worlds(), rules_st, st.integers(1, 20))
def test_each_fluid_exact_capacity_and_solids_hold_after_every_tick(world, rules, ticks):
    """The pass alone moves liquid and never makes or destroys any."""
    before = units(world)
    others = world.cells[[0, 4, 5, 7]].copy()  # mat, steam, gas, timer: never touched
    sim = LiquidsOnly(world, rules=rules)
    for _ in range(ticks):
        sim.step(1)
        assert units(world) == before
        assert np.array_equal(world.cells[[0, 4, 5, 7]], others)
        world.validate()  # levels <= 8, liquids of a cell <= 8, nothing inside a solid


@settings(FAST, max_examples=100)
@given(worlds(), rules_st, st.integers(1, 15))
def test_in_the_whole_pipeline_every_fluid_matches_its_ledger(world, rules, ticks):
    """With every pass on (lava and water react), each fluid's total is its start plus what
    reactions created minus what they destroyed, after every tick."""
    start = world.units()
    sim = Simulator(world, rules=rules)
    for _ in range(ticks):
        sim.step(1)
        now = world.units()
        for f, name in enumerate(M.FLUID_NAMES):
            assert now[name] == start[name] + sim.ledger[f, 0] - sim.ledger[f, 1], name
        world.validate()


@settings(FAST, max_examples=250)
@given(worlds(), rules_st, st.integers(1, 15))
def test_numba_and_python_are_bit_identical(world, rules, ticks):
    a, b = world.copy(), world.copy()
    sa, sb = LiquidsOnly(a, rules, "numba"), LiquidsOnly(b, rules, "python")
    for _ in range(ticks):
        ca, cb = sa.step(1), sb.step(1)
        assert a.same_cells(b)
        assert ca.tolist() == cb.tolist()


@settings(FAST, max_examples=60)
@given(worlds(), rules_st, st.integers(1, 10))
def test_numba_and_python_are_bit_identical_in_the_whole_pipeline(world, rules, ticks):
    a, b = world.copy(), world.copy()
    ca = Simulator(a, rules=rules, engine="numba").step(ticks)
    cb = Simulator(b, rules=rules, engine="python").step(ticks)
    assert a.same_cells(b) and ca.tolist() == cb.tolist()


@settings(FAST, max_examples=80)
@given(worlds(), rules_st, st.integers(1, 12))
def test_step_n_equals_n_steps_of_one_and_is_deterministic(world, rules, ticks):
    a, b, c = world.copy(), world.copy(), world.copy()
    ca = Simulator(a, rules=rules).step(ticks)
    sb = Simulator(b, rules=rules)
    cb = [int(sb.step(1)[0]) for _ in range(ticks)]
    Simulator(c, rules=rules).step(ticks)
    assert a.same_cells(b) and a.tick == b.tick
    assert ca.tolist() == cb
    assert a.same_cells(c)


@settings(FAST, max_examples=200)
@given(worlds(), st.sampled_from(["numba", "python"]), st.integers(1, 25))
def test_on_water_only_worlds_the_pass_equals_the_water_kernel(world, engine, ticks):
    """With no oil or lava the liquids kernel advances a world exactly as the water kernel does,
    so the engine may swap one for the other at any tick (oil poured in, oil burnt away)."""
    world.oil[...] = 0
    world.lava[...] = 0
    for rules in ALL_RULES:  # pressure: pressure_liquids moves what the water pass moves
        a, b = world.copy(), world.copy()
        Simulator(a, rules=rules, engine=engine).step(ticks)  # the water-only fast path
        sim = Simulator(b, rules=rules, engine=engine)
        ctx_tick = b.tick
        for i in range(ticks):
            LQ.run(P.TickContext(sim, ctx_tick + i, i + 1))
        assert a.same_cells(b), rules


@settings(FAST, max_examples=200)
@given(worlds(max_w=8, max_h=6), st.sampled_from(["level", "pressure"]))
def test_level_rules_never_raise_the_potential_and_come_to_rest(world, rules):
    """Pressure moves lower the potential too (pressure_liquids.py's argument)."""
    sim = LiquidsOnly(world, rules=rules)
    pe = potential(world)
    for _ in range(4000):
        changed = sim.step(1)[0]
        now = potential(world)
        assert now <= pe
        pe = now
        if changed == 0:
            break
    else:
        raise AssertionError("no rest within 4000 ticks")
    assert sim.step(3).tolist() == [0, 0, 0]  # at rest stays at rest (viscosity included)


@settings(FAST, max_examples=150)
@given(worlds(max_w=8, max_h=6, rock=False), st.sampled_from(["level", "pressure"]))
def test_a_closed_vessel_at_rest_is_layered_every_unit(world, rules):
    """No rock inside (the world's border is the vessel): at rest every oil unit is above every
    water unit, every water unit above every lava unit."""
    assert run_to_rest(world, rules=rules, budget=4000) > 0
    assert layered(world) == []


def test_layered_check_sees_disorder():
    w = vessel(["O", "~"])
    assert layered(w) == []
    w = vessel(["~", "O"])
    assert layered(w) and "oil unit" in layered(w)[0]
    w = vessel(["~.", "7O"])
    w.water[2, 1] = 7
    w.oil[2, 1] = 1
    assert layered(w)  # oil at the top of row 2 under the water of row 1


def test_levels_without_oil_or_lava_never_run_the_pass(level_paths):
    """Every shipped level without oil or lava keeps the water kernel (and the water-only ones
    its fast path: tests/test_schema.py compares that path with the pipeline)."""
    from inprofundis_tui.core.levelfile import read_level

    seen = 0
    for p in level_paths:
        w = read_level(p)
        names = [q.name for q in Simulator(w).active_passes()]
        if w.oil.any() or w.lava.any():
            assert "liquids" in names and "water" not in names, p.name
        else:
            assert "liquids" not in names and "water" in names, p.name
            seen += 1
    assert seen >= 8


def test_pressure_never_pushes_water_into_a_cell_holding_oil():
    """Regression (found by ``inprofundis stress``): under the pressure rules the liquids pass
    runs a pressure pass first; water pushed into a cell holding oil must lift the oil (its
    column) rather than overfill the cell (pressure_liquids.py checks the column's room)."""
    from inprofundis_tui.simulation import stress as S
    from inprofundis_tui.simulation.stress_materials import make_material_world

    spec = S.world_spec(3, 33)  # the world it was found on: oil resting on a full water body
    world = make_material_world(spec)
    sim = Simulator(world, "pressure")
    for _ in range(60):
        sim.step(1)
        world.validate()
