"""The material kernels against their naive references (tests/naive.py), tick by tick.

The references are plain per-cell full scans written from the module docstrings' rules: the
liquids pass (water, oil and lava: falling and pouring heaviest first, the density exchange,
each surface sideways, viscosity wait counters; the pressure ruleset's pressure for every
liquid), fire and lava (burning, spreading, steam in water, lava ignition, lava + water ->
rock + steam, the gas chain) and growth (moss).  Each pass alone, then the whole tick
(``Simulator.step``: which passes run, in what order, the changed count, the ledger), with
sleeping off (``always_awake``, one ``step(1)`` call per tick) and on (one ``step(n)`` call).
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import naive
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation import fire, growth, liquids, pressure_liquids
from inprofundis_tui.simulation.engine import RULESETS, Simulator
from inprofundis_tui.simulation.passes import TickContext

FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
# Widths around the kernels' 8-cell words and 32-cell segments, and the degenerate ones.
WIDTHS = st.one_of(st.sampled_from([1, 2, 7, 8, 9, 31, 32, 33, 41]), st.integers(1, 40))
#: The liquids pass visits 64-cell segments: widths around one and two of them too.
LIQUID_WIDTHS = st.one_of(WIDTHS, st.sampled_from([63, 64, 65, 127, 128, 129, 135]))
HEIGHTS = st.one_of(st.sampled_from([1, 2]), st.integers(1, 8))
ENGINES = st.sampled_from(["numba", "python"])
#: Shares of each cell material (rows of MATERIALS: air rock dirt sand boulder wood moss fire
#: player).
MIXES = [
    [5, 1, 1, 3, 2, 1, 1, 1, 1],  # a bit of everything
    [8, 1, 1, 0, 0, 2, 3, 2, 0],  # fuel and fire
    [4, 2, 1, 0, 0, 1, 2, 2, 0],  # a crowded cave with fire and moss
    [8, 1, 0, 1, 1, 0, 1, 1, 0],  # mostly open
    [1, 0, 0, 0, 0, 0, 0, 0, 0],  # all air
]


@st.composite
def worlds(draw, liquid_only=False, widths=WIDTHS):
    """A small world of an awkward shape holding every material: random cells, mixed liquids
    and gases within their capacities, or pools (full cells of one liquid in the lower rows,
    the bodies pressure acts on); random flags (flow bits, viscosity wait, the falling bit on
    solids), timers, seed and tick."""
    w, h = draw(widths), draw(HEIGHTS)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    share = np.array(draw(st.sampled_from(MIXES[3:] if liquid_only else MIXES)), float)
    mat = rng.choice(np.arange(M.NCELL), (h, w), p=share / share.sum()).astype(np.uint8)
    if liquid_only:
        mat[mat != M.ROCK] = M.AIR
    world = World.empty(w, h, seed=draw(st.integers(0, 2**40)))
    world.tick = draw(st.one_of(st.integers(0, 1000), st.integers(2**31, 2**40)))
    world.mat[:] = mat
    open_ = ~world.solid
    if draw(st.sampled_from(["mixed", "mixed", "pools"])) == "pools":
        which = rng.choice([M.WATER, M.WATER, M.OIL, M.LAVA], (h, w))
        deep = np.arange(h)[:, None] >= rng.integers(0, h + 1)
        for f in M.LIQUIDS:
            world.fluid(f)[:] = np.where(open_ & deep & (which == f), 8, 0)
        top = open_ & ~deep & (rng.random((h, w)) < 0.3)
        world.fluid(int(rng.choice(M.LIQUIDS)))[top] = rng.integers(1, 8, (h, w))[top]
    else:
        total = np.where(open_ & (rng.random((h, w)) < draw(st.sampled_from([0.2, 0.6, 1.0]))),
                         rng.integers(0, 9, (h, w)), 0)
        left = total
        for f in M.LIQUIDS[:-1]:
            a = (rng.random((h, w)) * (left + 1)).astype(np.int64)
            world.fluid(f)[:] = a
            left = left - a
        world.fluid(M.LIQUIDS[-1])[:] = left
    if not liquid_only:
        total = np.where(open_ & (rng.random((h, w)) < 0.4), rng.integers(0, 9, (h, w)), 0)
        s = (rng.random((h, w)) * (total + 1)).astype(np.int64)
        world.fluid(M.STEAM)[:] = s
        world.fluid(M.GAS)[:] = total - s
    wet = world.liquid_total() > 0
    flags = np.where(wet, rng.choice([0, 1, 3], (h, w)) | rng.choice([0, 64, 128], (h, w)), 0)
    falls = (mat == M.SAND) | (mat == M.BOULDER)
    flags |= np.where(falls & (rng.random((h, w)) < 0.5), naive.FALLING, 0)
    world.flags[:] = flags
    world.timer[:] = np.where(rng.random((h, w)) < 0.3, rng.integers(0, 40, (h, w)), 0)
    world.validate()
    return world


def first_difference(world, ref) -> str:
    where = np.argwhere(world.cells != ref.array())
    if where.size == 0:
        return ""
    k, y, x = where[0].tolist()
    return (f"first difference (layer, y, x) {[k, y, x]}: kernel {world.cells[:, y, x].tolist()}"
            f" reference {ref.array()[:, y, x].tolist()}")


# ------------------------------------------------------------------ each pass alone
@settings(FAST, max_examples=300)
@given(worlds(liquid_only=True, widths=LIQUID_WIDTHS), st.sampled_from(RULESETS),
       st.integers(1, 15), ENGINES)
def test_liquids_pass_matches_reference_every_tick(world, rules, ticks, engine):
    ref = naive.Layers.from_world(world)
    sim = Simulator(world, rules, engine)
    for t in range(ticks):
        liquids.run(TickContext(sim, world.tick, t + 1))
        world.tick += 1
        naive.liquids_tick(ref, rules)
        assert not first_difference(world, ref), f"tick {t}: {first_difference(world, ref)}"


@settings(FAST, max_examples=300)
@given(worlds(liquid_only=True), ENGINES)
def test_pressure_for_every_liquid_matches_reference_pass_by_pass(world, engine):
    """One pressure pass at a time (the pass alone, no ordinary rules in between), many times:
    the same moves, the same column settling."""
    ref = naive.Layers.from_world(world)
    liq = liquids.liquid_layers(world)
    for t in range(12):
        pressure_liquids.pressure_liquids(world.mat, liq, world.flags, M.SOLID, engine)
        naive.pressure_liquids_pass(ref)
        assert not first_difference(world, ref), f"pass {t}: {first_difference(world, ref)}"


@settings(FAST, max_examples=300)
@given(worlds(), st.integers(1, 10), ENGINES)
def test_fire_pass_matches_reference_every_tick(world, ticks, engine):
    ref = naive.Layers.from_world(world)
    ledger = [[0, 0] for _ in range(M.NFLUID)]
    sim = Simulator(world, "level", engine)
    for t in range(ticks):
        fire.run(TickContext(sim, world.tick, t + 1))
        world.tick += 1
        naive.fire_tick(ref, ledger)
        ref.tick += 1
        assert not first_difference(world, ref), f"tick {t}: {first_difference(world, ref)}"
        assert sim.ledger.tolist() == ledger, f"tick {t}"


@settings(FAST, max_examples=300)
@given(worlds(), st.integers(1, 10), ENGINES)
def test_growth_pass_matches_reference_every_tick(world, ticks, engine):
    ref = naive.Layers.from_world(world)
    sim = Simulator(world, "level", engine)
    for t in range(ticks):
        growth.run(TickContext(sim, world.tick, t + 1))
        world.tick += 1
        naive.growth_tick(ref)
        ref.tick += 1
        assert not first_difference(world, ref), f"tick {t}: {first_difference(world, ref)}"


def test_growth_reference_sees_moss_grow():
    """The growth comparison is not vacuous: on a damp wall beside moss, over enough ticks, the
    reference grows moss (and the kernel, compared above, the same)."""
    w = World.empty(12, 3, seed=5)
    w.mat[2, :] = M.ROCK
    w.mat[1, 0] = M.MOSS
    w.water[1, 11] = 1
    w.water[0, :] = 1
    ref = naive.Layers.from_world(w)
    for _ in range(400):
        naive.growth_tick(ref)
        ref.tick += 1
    assert sum(v == M.MOSS for v in ref.cells[naive.L_MAT][1]) > 1


# ------------------------------------------------------------------ the whole tick
def reference_ticks(world, rules, ticks):
    """[(cells, changed, ledger)] after each tick of the reference pipeline."""
    ref = naive.Layers.from_world(world)
    ledger = [[0, 0] for _ in range(M.NFLUID)]
    out = []
    for _ in range(ticks):
        before = ref.array()
        naive.pipeline_tick(ref, rules, ledger)
        after = ref.array()
        out.append((after, int((before != after).any(axis=0).sum()), [r[:] for r in ledger]))
    return out


def assert_tick(world, sim_ledger, changed, expected, how):
    cells, want_changed, want_ledger = expected
    where = np.argwhere(world.cells != cells)
    assert where.size == 0, (
        f"{how}: first difference (layer, y, x) {where[0].tolist()}: kernel "
        f"{world.cells[:, where[0][1], where[0][2]].tolist()} reference "
        f"{cells[:, where[0][1], where[0][2]].tolist()}")
    assert changed == want_changed, f"{how}: changed {changed} != {want_changed}"
    assert sim_ledger == want_ledger, f"{how}: ledger"


@settings(FAST, max_examples=200)
@given(worlds(), st.sampled_from(RULESETS), st.integers(1, 10), ENGINES)
def test_whole_tick_matches_reference_sleeping_off(world, rules, ticks, engine):
    expected = reference_ticks(world, rules, ticks)
    sim = Simulator(world, rules, engine)
    sim.always_awake = True
    for t in range(ticks):
        changed = int(sim.step(1)[0])
        assert_tick(world, sim.ledger.tolist(), changed, expected[t], f"tick {t + 1}")


@settings(FAST, max_examples=120)
@given(worlds(), st.sampled_from(RULESETS), st.integers(1, 10))
def test_whole_tick_matches_reference_sleeping_on(world, rules, ticks):
    """One step(n) call (the water kernel's sleep kept across its ticks on water-only worlds):
    every tick's count; the state after tick k from a fresh step(k) call."""
    expected = reference_ticks(world, rules, ticks)
    w = world.copy()
    counts = Simulator(w, rules).step(ticks)
    assert counts.tolist() == [e[1] for e in expected]
    for k in range(1, ticks + 1):
        w = world.copy()
        sim = Simulator(w, rules)
        counts = sim.step(k)
        assert_tick(w, sim.ledger.tolist(), int(counts[-1]), expected[k - 1], f"step({k})")


@settings(FAST, max_examples=150)
@given(worlds(), st.sampled_from(RULESETS), st.integers(5, 40), st.booleans())
def test_whole_tick_matches_reference_on_water_only_worlds(world, rules, ticks, bare):
    """Without oil and lava the engine takes the water kernel -- its own fast path (sleeping
    and, under pressure, the quiet certificate) when nothing else is there (``bare``), else the
    pipeline's water pass: both must move the water exactly as the reference's liquids rules."""
    world.oil[...] = 0
    world.lava[...] = 0
    if bare:
        world.fluid(M.STEAM)[...] = 0
        world.fluid(M.GAS)[...] = 0
        world.mat[np.isin(world.mat, M.ACTIVE_MATERIALS)] = M.AIR
        world.flags[...] &= 3 | 64 | 128
        assert [p.name for p in Simulator(world).active_passes()] in (["water"], [])
    expected = reference_ticks(world, rules, ticks)
    counts = Simulator(world, rules).step(ticks)
    assert counts.tolist() == [e[1] for e in expected]
    assert not np.argwhere(world.cells != expected[-1][0]).size
