"""Property-based tests of the water automaton over random small worlds and both rulesets.

Worlds stay small (up to 12x10) and runs short (up to 20 ticks) so the pure-Python engine
keeps the whole file fast.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation.engine import RULESETS, Simulator

FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def worlds(draw, max_w: int = 12, max_h: int = 10):
    """A random world: rock/dirt/air cells, water 0..8 in open cells, flow flags on wet cells,
    any seed and a random starting tick (so both scan parities start)."""
    w = draw(st.integers(1, max_w))
    h = draw(st.integers(1, max_h))
    n = w * h
    rock_share = draw(st.sampled_from([0.0, 0.1, 0.3, 0.6]))
    wet_share = draw(st.sampled_from([0.1, 0.4, 0.8, 1.0]))
    rolls = np.array(draw(st.lists(st.integers(0, 999), min_size=n, max_size=n))).reshape(h, w)
    levels = np.array(draw(st.lists(st.integers(1, 8), min_size=n, max_size=n))).reshape(h, w)
    flags = np.array(draw(st.lists(st.sampled_from([0, 1, 3]), min_size=n, max_size=n)))
    # Seeds above 32 bits are folded by the engine; ticks past 2**32 wrap in the hash.
    world = World.empty(w, h, seed=draw(st.one_of(st.integers(0, 2**32 - 1), st.integers(0, 2**70))))
    world.tick = draw(st.one_of(st.integers(0, 1000), st.integers(2**31, 2**40)))
    rock = rolls < rock_share * 1000
    world.mat[:] = np.where(rock, np.where(rolls % 2 == 0, M.ROCK, M.DIRT), M.AIR)
    wet = ~rock & ((rolls % 997) < wet_share * 997)
    world.water[:] = np.where(wet, levels, 0)
    world.flags[:] = np.where(wet, flags.reshape(h, w), 0)
    return world


rules_st = st.sampled_from(RULESETS)


@settings(FAST, max_examples=300)
@given(worlds(), rules_st, st.integers(1, 20))
def test_mass_levels_and_rock_hold_after_every_tick(world, rules, ticks):
    total = world.total_water()
    mat = world.mat.copy()
    solid = world.solid
    sim = Simulator(world, rules=rules, engine="numba")
    for _ in range(ticks):
        sim.step(1)
        assert world.total_water() == total
        assert world.water.max() <= M.CAPACITY  # uint8: never below 0 either
        assert np.array_equal(world.mat, mat)
        assert not world.water[solid].any()
        assert set(np.unique(world.flags)) <= {0, 1, 3}


@settings(FAST, max_examples=400)
@given(worlds(), rules_st, st.integers(1, 20))
def test_numba_and_python_are_bit_identical(world, rules, ticks):
    a, b = world.copy(), world.copy()
    ca = Simulator(a, rules=rules, engine="numba").step(ticks)
    cb = Simulator(b, rules=rules, engine="python").step(ticks)
    assert ca.tolist() == cb.tolist()
    assert np.array_equal(a.water, b.water)
    assert np.array_equal(a.flags, b.flags)
    assert a.tick == b.tick == world.tick + ticks
    assert a.state_hash() == b.state_hash()


@settings(FAST, max_examples=60)
@given(worlds(), rules_st, st.integers(1, 20))
def test_same_seed_same_world(world, rules, ticks):
    runs = []
    for engine in ("numba", "numba", "python"):
        w = world.copy()
        changed = Simulator(w, rules=rules, engine=engine).step(ticks)
        runs.append((w.state_hash(), changed.tolist()))
    assert runs[0] == runs[1] == runs[2]


@settings(FAST, max_examples=60)
@given(worlds(), rules_st, st.integers(1, 5))
def test_one_run_of_n_ticks_equals_n_runs_of_one(world, rules, ticks):
    a, b = world.copy(), world.copy()
    ca = Simulator(a, rules=rules, engine="numba").step(ticks)
    sb = Simulator(b, rules=rules, engine="numba")
    cb = [int(sb.step(1)[0]) for _ in range(ticks)]
    assert ca.tolist() == cb and a.same_cells(b)


@settings(FAST, max_examples=100)
@given(worlds(), rules_st, st.integers(1, 20), st.sampled_from(["numba", "python"]))
def test_changed_count_is_the_number_of_cells_that_changed(world, rules, ticks, engine):
    sim = Simulator(world, rules=rules, engine=engine)
    for _ in range(ticks):
        before_w, before_f = world.water.copy(), world.flags.copy()
        changed = int(sim.step(1)[0])
        differ = (world.water != before_w) | (world.flags != before_f)
        assert changed == int(differ.sum())


# Generous: the worst case over 3000 random 12x10 worlds was 41 ticks (see the report).
REST_BUDGET = 2000


@settings(FAST, max_examples=300)
@given(worlds())
def test_level_rules_reach_rest_with_level_supported_surfaces(level_check, world):
    total = world.total_water()
    sim = Simulator(world, rules="level", engine="numba")
    changed = sim.step(REST_BUDGET)
    quiet = np.nonzero(changed == 0)[0]
    assert len(quiet), "not at rest within the budget"
    # Once a tick changes nothing, every later tick changes nothing either.
    assert (changed[quiet[0]:] == 0).all()
    before = world.copy()
    assert sim.step(1)[0] == 0 and world.same_cells(before)
    assert world.total_water() == total
    assert level_check(world) == []


def test_worlds_strategy_covers_the_cases():
    """Guard against a strategy that silently stopped producing interesting worlds."""
    seen = {"rock": False, "dirt": False, "full": False, "partial": False, "flags": False}

    @settings(max_examples=80, deadline=None, database=None)
    @given(worlds())
    def probe(world):
        seen["rock"] |= bool((world.mat == M.ROCK).any())
        seen["dirt"] |= bool((world.mat == M.DIRT).any())
        seen["full"] |= bool((world.water == M.CAPACITY).any())
        seen["partial"] |= bool(((world.water > 0) & (world.water < M.CAPACITY)).any())
        seen["flags"] |= bool(world.flags.any())

    probe()
    assert all(seen.values()), seen


def test_level_check_sees_unlevel_states(grid, level_check):
    """The at-rest checker used above does reject what it must (and accepts a level pool)."""
    assert level_check(grid("#~~~#\n#####")) == []
    assert level_check(grid("#1.1..1#\n########")) == []  # lone units: adjacent pairs differ by 1
    assert level_check(grid("#2.#\n####"))  # adjacent supported pair differs by 2
    assert level_check(grid("#2111.#\n#######"))  # a run spanning 2 units
    assert level_check(grid("#3.#\n##.#\n####"))  # water beside a drop it would move into
    assert level_check(grid("#1#\n#.#\n###"))  # unsupported water
    assert level_check(grid("#1.#\n#~~#\n####")) == []  # a full cell supports the one above
