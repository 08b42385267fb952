"""The numba engine against the naive reference (tests/naive.py), tick by tick.

The reference is a plain per-cell full scan written from the rules text; the engine is the
optimised kernel.  Every tick's state (water and flags) and changed count must agree, with
sleeping on (one ``Simulator.step(n)`` call; its state after tick k is taken from a fresh
``step(k)`` call) and off (``step(1)`` calls, each starting all-awake).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import naive
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.generation import regions
from inprofundis_tui.simulation.engine import RULESETS, Simulator

FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])

# Widths around the kernel's 8-cell words and 32-cell segments, and the degenerate ones.
WIDTHS = st.one_of(st.sampled_from([1, 2, 7, 8, 9, 31, 32, 33, 41]), st.integers(1, 44))
HEIGHTS = st.one_of(st.sampled_from([1, 2]), st.integers(1, 9))
LAYOUTS = ["random", "full", "checker", "pool", "drops"]


@st.composite
def worlds(draw):
    """A small world of an awkward shape: random rock/dirt, water, flags, seed and tick."""
    w, h = draw(WIDTHS), draw(HEIGHTS)
    layout = draw(st.sampled_from(LAYOUTS))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    rock_share = draw(st.sampled_from([0.0, 0.1, 0.3, 0.6]))
    rock = rng.random((h, w)) < rock_share
    levels = rng.integers(1, 9, (h, w))
    if layout == "random":
        wet = rng.random((h, w)) < draw(st.sampled_from([0.2, 0.5, 0.9]))
    elif layout == "full":  # full words over full rows: the kernel's word skip
        wet, levels = np.ones((h, w), bool), np.full((h, w), 8)
        rock &= rng.random((h, w)) < 0.3
    elif layout == "checker":
        yy, xx = np.indices((h, w))
        rock = (yy + xx) % 2 == 1
        wet = ~rock
    elif layout == "pool":  # a settled-looking pool with a disturbed surface
        wet = np.zeros((h, w), bool)
        wet[h // 2:] = True
        levels[h // 2 + 1:] = 8
    else:  # drops: lone units and small amounts, the plateau transfer's cases
        wet = rng.random((h, w)) < 0.4
        levels = rng.integers(1, 3, (h, w))
    world = World.empty(w, h, seed=draw(st.one_of(st.integers(0, 2**32 - 1), st.integers(0, 2**70))))
    world.tick = draw(st.one_of(st.integers(0, 1000), st.integers(2**31, 2**40)))
    world.mat[:] = np.where(rock, np.where(rng.random((h, w)) < 0.5, M.ROCK, M.DIRT), M.AIR)
    wet &= ~rock
    world.water[:] = np.where(wet, levels, 0)
    world.flags[:] = np.where(wet, rng.choice([0, 1, 3], (h, w)), 0)
    return world


def reference_run(world: World, rules: str, ticks: int):
    """[(water, flags, changed)] after each tick of the naive reference."""
    g = naive.Grid.from_world(world)
    out = []
    for _ in range(ticks):
        changed = naive.tick(g, rules)
        out.append((*g.arrays(), changed))
    return out


def assert_same(world: World, expected, changed: int, t: int, how: str) -> None:
    water, flags, want_changed = expected
    where = np.argwhere((world.water != water) | (world.flags != flags))
    assert where.size == 0, (
        f"{how}: tick {t}: first differing cell (y, x) {where[0].tolist()}: "
        f"engine water {world.water[tuple(where[0])]} flags {world.flags[tuple(where[0])]}, "
        f"reference water {water[tuple(where[0])]} flags {flags[tuple(where[0])]}"
    )
    assert changed == want_changed, f"{how}: tick {t}: changed {changed} != {want_changed}"


@settings(FAST, max_examples=500)
@given(worlds(), st.sampled_from(RULESETS), st.integers(1, 25))
def test_engine_matches_reference_every_tick_sleeping_off(world, rules, ticks):
    expected = reference_run(world, rules, ticks)
    sim = Simulator(world, rules=rules, engine="numba")
    for t in range(ticks):
        changed = int(sim.step(1)[0])
        assert_same(world, expected[t], changed, t + 1, "step(1) x n")


@settings(FAST, max_examples=250)
@given(worlds(), st.sampled_from(RULESETS), st.integers(1, 20))
def test_engine_matches_reference_every_tick_sleeping_on(world, rules, ticks):
    expected = reference_run(world, rules, ticks)
    whole = Simulator(world.copy(), rules=rules, engine="numba").step(ticks)
    assert whole.tolist() == [e[2] for e in expected]
    for k in range(1, ticks + 1):  # the state after tick k of a sleeping k-tick call
        w = world.copy()
        counts = Simulator(w, rules=rules, engine="numba").step(k)
        assert_same(w, expected[k - 1], int(counts[-1]), k, f"one step({k}) call")


@st.composite
def wide_worlds(draw):
    """Several 32-cell sleep segments side by side, run long enough for some to fall asleep
    while water still moves next to them."""
    from inprofundis_tui.bench.scenes import flowing_cave

    w = draw(st.integers(65, 110))
    h = draw(st.integers(3, 10))
    world = flowing_cave(w, h, seed=draw(st.integers(0, 2**32 - 1)),
                         water_fraction=draw(st.sampled_from([0.2, 0.35, 0.6])))
    world.tick = draw(st.integers(0, 1000))
    return world


@settings(FAST, max_examples=20)
@given(wide_worlds(), st.sampled_from(RULESETS), st.integers(40, 100))
def test_engine_matches_reference_on_wide_worlds_sleeping_on(world, rules, ticks):
    """One step(n) call (sleeping kept across its ticks): every tick's count, the end state."""
    expected = reference_run(world, rules, ticks)
    counts = Simulator(world, rules=rules, engine="numba").step(ticks)
    assert counts.tolist() == [e[2] for e in expected]
    assert_same(world, expected[-1], int(counts[-1]), ticks, f"one step({ticks}) call")


def test_long_run_matches_reference_on_a_cave():
    """A few hundred ticks on a mid-size cave: flows, pools forming, sleep and wake."""
    from inprofundis_tui.bench.scenes import flowing_cave

    for rules in RULESETS:
        world = flowing_cave(45, 20, seed=11)
        expected = reference_run(world, rules, 150)
        counts = Simulator(world, rules=rules, engine="numba").step(150)
        assert counts.tolist() == [e[2] for e in expected]
        assert_same(world, expected[-1], int(counts[-1]), 150, f"{rules}: one step(150) call")
        assert counts[:20].min() > 0  # the cave was really flowing


# --------------------------------------------------------- the reference's own behaviour
@pytest.mark.parametrize(
    "rules,before,after",
    [
        ("classic", [5, 0, 0], [2, 3, 0]),  # half the difference, rounded up
        ("level", [5, 0, 0], [3, 2, 0]),  # level: rounded down
        ("classic", [1, 0, 0], [0, 1, 0]),  # a restless single unit hops
        ("level", [1, 0, 0], [1, 0, 0]),  # level: a 1-unit step does not move
        ("level", [3, 2, 2, 2], [3, 2, 2, 2]),  # a plateau to the wall: no hole
        ("level", [3, 2, 2, 1], [2, 2, 2, 2]),  # a 1-unit step down beyond the plateau
        ("level", [3, 2, 2, 0], [2, 2, 2, 1]),  # plateau transfer across to a hole
    ],
)
def test_reference_rules_on_one_row(rules, before, after):
    w = World.empty(len(before), 1)
    w.water[0] = before
    g = naive.Grid.from_world(w)  # tick 0, row 0: left to right
    naive.tick(g, rules)
    assert g.water[0] == after


# ------------------------------------------------------------------ generation: regions
@st.composite
def open_grids(draw):
    w, h = draw(WIDTHS), draw(HEIGHTS)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    return (rng.random((h, w)) < draw(st.sampled_from([0.0, 0.3, 0.5, 0.6, 0.8, 1.0]))).astype(
        np.uint8
    )


@settings(FAST, max_examples=300)
@given(open_grids())
def test_label_regions_matches_bfs(open_):
    labels, sizes = regions.label_regions(open_)
    want_labels, want_sizes = naive.label_regions(open_)
    assert np.array_equal(labels, want_labels)
    assert sizes.tolist() == want_sizes


@settings(FAST, max_examples=300)
@given(open_grids(), st.integers(0, 10**6))
def test_bfs_distance_matches_bfs(open_, pick):
    h, w = open_.shape
    y0, x0 = divmod(pick % (h * w), w)
    assert np.array_equal(regions.bfs_distance(open_, x0, y0), naive.bfs_distance(open_, x0, y0))


@settings(FAST, max_examples=150)
@given(open_grids(), st.integers(0, 10**6))
def test_tunnel_tree_joins_every_kept_region(open_, pick):
    """Opening the dug cells connects every kept region to the main one (checked by BFS), and
    only rock is dug."""
    labels, sizes = regions.label_regions(open_)
    if len(sizes) == 0:
        return
    rng = np.random.default_rng(pick)
    main = int(rng.integers(len(sizes)))
    keep = (rng.random(len(sizes)) < 0.7).astype(np.uint8)
    cost = rng.integers(0, 5, open_.shape).astype(np.int32)
    dug = regions.tunnel_tree(labels, keep, main, cost)
    assert not (dug.astype(bool) & (open_ != 0)).any()
    y0, x0 = np.argwhere(labels == main)[0]
    dist = naive.bfs_distance((open_ | dug).astype(np.uint8), int(x0), int(y0))
    for r in np.nonzero(keep)[0]:
        assert (dist[labels == r] >= 0).all(), f"region {r} not joined"


# ------------------------------------------------------------ material passes, tick by tick
@st.composite
def material_worlds(draw):
    """A small world of an awkward shape holding sand, boulders and every other material, with
    mixed liquids and gases within the capacities, random flags (flow bits and the liquids'
    viscosity wait on wet cells, the falling bit on solids), timers, seed and tick."""
    w, h = draw(WIDTHS), draw(HEIGHTS)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    share = np.array(draw(st.sampled_from([
        [5, 1, 1, 3, 2, 1, 1, 1, 1],  # a bit of everything
        [3, 0, 0, 4, 0, 0, 0, 0, 0],  # sand in air
        [3, 0, 0, 0, 4, 0, 0, 0, 0],  # boulders in air
        [1, 0, 0, 2, 2, 0, 0, 0, 0],  # crowded
        [8, 1, 0, 1, 1, 0, 1, 1, 0],  # mostly open
    ])), float)
    mat = rng.choice(np.arange(M.NCELL), (h, w), p=share / share.sum()).astype(np.uint8)
    world = World.empty(w, h, seed=draw(st.integers(0, 2**40)))
    world.tick = draw(st.one_of(st.integers(0, 1000), st.integers(2**31, 2**40)))
    world.mat[:] = mat
    open_ = ~world.solid
    steam = draw(st.booleans())
    for group in (M.LIQUIDS, M.GASES if steam else (M.GAS,)):
        total = np.where(open_ & (rng.random((h, w)) < draw(st.sampled_from([0.2, 0.6, 1.0]))),
                         rng.integers(0, 9, (h, w)), 0)
        left = total
        for f in group[:-1]:
            a = (rng.random((h, w)) * (left + 1)).astype(np.int64)
            world.fluid(f)[:] = a
            left = left - a
        world.fluid(group[-1])[:] = left
    wet = world.liquid_total() > 0
    flags = np.where(wet, rng.choice([0, 1, 3], (h, w)) | rng.choice([0, 64, 128], (h, w)), 0)
    falls = (mat == M.SAND) | (mat == M.BOULDER)
    flags |= np.where(falls & (rng.random((h, w)) < 0.5), naive.FALLING, 0)
    world.flags[:] = flags
    world.timer[:] = np.where(rng.random((h, w)) < 0.3, rng.integers(0, 40, (h, w)), 0)
    world.validate()
    return world


@settings(FAST, max_examples=300)
@given(material_worlds(), st.integers(1, 12), st.sampled_from(["numba", "python"]))
def test_granular_kernel_matches_reference_every_tick(world, ticks, engine):
    from inprofundis_tui.simulation import granular
    from inprofundis_tui.simulation.passes import TickContext

    ref = naive.Layers.from_world(world)
    sim = Simulator(world, "level", engine)
    for t in range(ticks):
        sim.hits = []
        granular.run(TickContext(sim, world.tick, 1))
        world.tick += 1
        hits = naive.granular_tick(ref)
        where = np.argwhere(world.cells != ref.array())
        assert where.size == 0, f"tick {t}: first difference (layer, y, x) {where[0].tolist()}"
        assert sorted(sim.hits) == sorted(hits), f"tick {t}"


@settings(FAST, max_examples=300)
@given(material_worlds(), st.integers(1, 12), st.sampled_from(["numba", "python"]))
def test_gas_kernel_matches_reference_every_tick(world, ticks, engine):
    """Steam condensing included: the reference draws the same hash bytes (hashing.hash5)."""
    from inprofundis_tui.simulation import gases
    from inprofundis_tui.simulation.passes import TickContext

    ref = naive.Layers.from_world(world)
    ledger = [[0, 0] for _ in range(M.NFLUID)]
    sim = Simulator(world, "level", engine)
    for t in range(ticks):
        gases.run(TickContext(sim, world.tick, 1))
        world.tick += 1
        naive.gas_tick(ref, ledger)
        where = np.argwhere(world.cells != ref.array())
        assert where.size == 0, f"tick {t}: first difference (layer, y, x) {where[0].tolist()}"
        assert sim.ledger.tolist() == ledger, f"tick {t}"


@settings(FAST, max_examples=150)
@given(material_worlds(), st.integers(1, 10), st.sampled_from(["numba", "python"]))
def test_pipeline_matches_reference_on_dry_gas_and_solids(world, ticks, engine):
    """The whole tick (``Simulator.step``) on worlds holding cave gas, sand and boulders but no
    liquid, steam, fire or moss: exactly the reference's gas pass then falling-solids pass (the
    pipeline's order), every tick's state and changed count."""
    for k in (*(l for l in naive.L_LIQUIDS), naive.L_STEAM):
        world.cells[k] = 0
    world.flags[:] &= naive.FALLING  # dry: no flow bits
    world.mat[(world.mat == M.MOSS) | (world.mat == M.FIRE)] = M.AIR
    ref = naive.Layers.from_world(world)
    sim = Simulator(world, "level", engine)
    ledger = [[0, 0] for _ in range(M.NFLUID)]
    for t in range(ticks):
        before = ref.array()
        naive.gas_tick(ref, ledger)
        ref.tick -= 1  # one world tick for both passes
        naive.granular_tick(ref)
        after = ref.array()
        changed = int(sim.step(1)[0])
        where = np.argwhere(world.cells != after)
        assert where.size == 0, f"tick {t}: first difference (layer, y, x) {where[0].tolist()}"
        assert changed == int((before != after).any(axis=0).sum()), f"tick {t}"
