"""A tick in pieces (``Simulator.step_rows``, ``simulation/partial.py``): partial frames equal
to whole ticks.

However a tick is split -- 1-row pieces, the whole world at once, random bands, splits that
cross from one pass into the next -- the worlds, changed counts, ledgers and hits equal
``step(1)``'s and the always-awake oracle's, with every material, every ruleset, both engines.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.generation.caves import generate_cave
from inprofundis_tui.game.clock import SimRunner
from inprofundis_tui.simulation.engine import Simulator
from inprofundis_tui.simulation.stress_materials import MATERIAL_LAYOUTS

from test_pipeline_sleep import cave_world, material_world, paint

FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
RULES = ("pressure", "level", "classic")
WHOLE = 1 << 40


def wet_cave(seed: int, w: int = 64, h: int = 32):
    """A water-only world: random rock (a generated cave when big enough), a third of its
    open cells holding 1..8 units."""
    rng = np.random.default_rng(seed)
    if w >= 80 and h >= 40:
        world = generate_cave(seed, w, h)
    else:
        world = World.empty(w, h)
        world.mat[rng.random((h, w)) < 0.3] = M.ROCK
    wet = (world.mat == M.AIR) & (rng.random(world.mat.shape) < 0.33)
    world.water[wet] = rng.integers(1, M.CAPACITY + 1, int(wet.sum()))
    return world


def split_tick(sim: Simulator, sizes) -> int:
    """One tick in pieces of the given sizes (cycled); returns its changed count."""
    i = 0
    while True:
        c = sim.step_rows(sizes[i % len(sizes)])
        i += 1
        if c is not None:
            return c
        assert sim.tick_in_progress


def check_split(base, rules: str, engine: str, ticks: int, sizes, oracle: bool = True) -> None:
    a, b, c = base.copy(), base.copy(), base.copy()
    sa, sb = Simulator(a, rules, engine), Simulator(b, rules, engine)
    sc = Simulator(c, rules, engine)
    sc.always_awake = True
    for t in range(ticks):
        want = int(sa.step(1)[0])
        got = split_tick(sb, sizes)
        assert got == want, (t, got, want)
        assert b.same_cells(a), t
        assert b.tick == a.tick
        assert np.array_equal(sb.ledger, sa.ledger)
        assert sorted(sb.hits) == sorted(sa.hits)
        if oracle:
            assert int(sc.step(1)[0]) == want and c.same_cells(a)
            assert np.array_equal(sc.ledger, sa.ledger)


@pytest.mark.needs_jit  # uncompiled, test_python_engine_splits_exactly_and_equals_numba covers it
@pytest.mark.parametrize("layout", MATERIAL_LAYOUTS)
@pytest.mark.parametrize("rules", RULES)
def test_every_layout_split_equals_whole_ticks(layout, rules):
    world = material_world(7, layout, 41, 23, rules)
    check_split(world, rules, "numba", 25, [1, 5, 23, 2, 40, 7])


@pytest.mark.parametrize("rules", RULES)
@pytest.mark.parametrize("sizes", [[1], [3, 1, 9], [32], [WHOLE], [31, 1]])
def test_water_only_split_equals_the_fast_path(rules, sizes):
    """Water-only worlds: ``step(1)`` takes the fast path, the pieces the pipeline's water
    pass -- same kernel, same worlds and counts, from 1-row pieces to the whole world."""
    check_split(wet_cave(5), rules, "numba", 30, sizes)


@pytest.mark.parametrize("rules", RULES)
def test_living_cave_split_across_passes(rules):
    # 23 rows against a 40-row world with several passes: pieces end inside the water or
    # liquids pass and inside the run of whole passes after it
    check_split(cave_world(3), rules, "numba", 30, [23, 57, 1, 40, 80])


@pytest.mark.parametrize("layout", ["mix", "burning", "lava", "sand_rain"])
@pytest.mark.parametrize("rules", ["pressure", "classic"])
def test_python_engine_splits_exactly_and_equals_numba(layout, rules):
    base = material_world(11, layout, 14, 9, rules)
    check_split(base, rules, "python", 8, [1, 4, 2])
    a, b = base.copy(), base.copy()
    sa, sb = Simulator(a, rules, "python"), Simulator(b, rules, "numba")
    for _ in range(8):
        assert split_tick(sa, [2, 1, 5]) == split_tick(sb, [3])
        assert a.same_cells(b)
    assert np.array_equal(sa.ledger, sb.ledger)


def test_python_engine_water_only_split():
    base = wet_cave(2, 24, 12)
    check_split(base, "pressure", "python", 6, [1, 5])


@settings(FAST, max_examples=30)
@given(seed=st.integers(0, 2**16), layout=st.sampled_from(MATERIAL_LAYOUTS + ("cave", "wet")),
       rules=st.sampled_from(RULES),
       plan=st.lists(st.tuples(st.lists(st.integers(1, 60), min_size=1, max_size=5),
                               st.integers(0, 10**6), st.integers(0, 9)),
                     min_size=1, max_size=6))
def test_random_splits_and_edits_match_whole_ticks_and_the_oracle(seed, layout, rules, plan):
    """Random pieces, with random reported edits between ticks: the split run equals the
    whole-tick run and the always-awake oracle tick by tick."""
    if layout == "cave":
        base = cave_world(seed % 8, 80, 24)
    elif layout == "wet":
        base = wet_cave(seed % 8, 48, 20)
    else:
        base = material_world(seed, layout, 37, 21, rules)
    a, b, c = base.copy(), base.copy(), base.copy()
    sa, sb, sc = Simulator(a, rules), Simulator(b, rules), Simulator(c, rules)
    sc.always_awake = True
    rng = np.random.default_rng(seed)
    h, w = base.height, base.width
    for sizes, where, kind in plan:
        for _ in range(3):
            want = int(sc.step(1)[0])
            assert int(sa.step(1)[0]) == want
            assert split_tick(sb, sizes) == want
            assert a.same_cells(c) and b.same_cells(c)
            assert sorted(sa.hits) == sorted(sb.hits) == sorted(sc.hits)
        y, x = divmod(where % (h * w), w)
        x0, x1, y0, y1 = max(0, x - kind), min(w, x + 2), max(0, y - 1), min(h, y + 1 + kind % 3)
        for world, sim in ((a, sa), (b, sb), (c, sc)):
            state = rng.bit_generator.state
            paint(world, rng, x0, y0, x1, y1)
            rng.bit_generator.state = state
            sim.invalidate() if kind == 9 else sim.invalidate(x0, y0, x1, y1)
        rng.random()
    assert np.array_equal(sa.ledger, sb.ledger) and np.array_equal(sb.ledger, sc.ledger)


def test_a_piece_leaves_the_tick_half_done_and_step_finishes_it_first():
    """Between pieces the tick is in progress (rows above the split still old); a ``step``
    call finishes it first, so ticks stay in order."""
    base = wet_cave(9)
    a, b = base.copy(), base.copy()
    sa, sb = Simulator(a), Simulator(b)
    assert sb.step_rows(10) is None
    assert sb.tick_in_progress and b.tick == base.tick
    assert sb.tick_progress() == (10, 32)
    assert not b.same_cells(base)  # the bottom band moved already
    sa.step(1)
    assert not b.same_cells(a)  # ... but not the whole tick
    counts = sb.step(3)
    assert not sb.tick_in_progress and b.tick == base.tick + 4
    assert counts.tolist() == sa.step(3).tolist()
    assert b.same_cells(a)
    assert sb.finish_tick() is None


def test_mid_tick_edit_keeps_the_world_consistent():
    """An edit between two pieces lands in the half-done tick: not the whole-tick result, but
    water is conserved and the sleeping simulator agrees with a full scan afterwards."""
    base = wet_cave(4)
    b = base.copy()
    sb = Simulator(b)
    for _ in range(5):
        split_tick(sb, [7])
    assert sb.step_rows(12) is None
    b.water[2:4, 10:14] = 0
    b.flags[2:4, 10:14] = 0
    total = int(b.water.sum())
    sb.invalidate(10, 2, 14, 4)
    split_tick(sb, [7])
    assert int(b.water.sum()) == total
    c = b.copy()
    sc = Simulator(c)
    sc.always_awake = True
    for _ in range(10):
        assert split_tick(sb, [5]) == int(sc.step(1)[0])
        assert b.same_cells(c)


# ------------------------------------------------------------------ the runner
def test_runner_partial_mode_equals_whole_ticks():
    base = cave_world(5)
    ra = SimRunner(base.copy(), threaded=False, partial="off", region="off")
    rb = SimRunner(base.copy(), threaded=False, partial="on", region="off")
    rb.partial_rows = 7
    ra.step_now(40)
    pieces = 0
    while rb.world.tick < ra.world.tick:
        rb.step_piece()
        pieces += 1
    assert pieces > 40  # really split
    assert rb.world.same_cells(ra.world)
    assert np.array_equal(rb.reactions(), ra.reactions())
    assert rb.partial_label == "partial ticks" and ra.partial_label == ""
    assert rb.region_parts((0, 0, 10, 10)) == ["partial ticks"]


def test_runner_whole_ticks_after_pieces_finish_the_tick_first():
    base = wet_cave(6)
    ra = SimRunner(base.copy(), threaded=False, partial="off", region="off")
    rb = SimRunner(base.copy(), threaded=False, partial="on", region="off")
    rb.partial_rows = 5
    for _ in range(13):
        rb.step_piece()
    t = rb.world.tick
    assert rb.sim.tick_in_progress
    rb.step_now(4)  # finishes the tick in progress, then whole ticks
    assert rb.world.tick == t + 4 and not rb.sim.tick_in_progress
    ra.step_now(rb.world.tick - base.tick)
    assert rb.world.same_cells(ra.world)


def test_runner_thread_in_partial_mode_equals_whole_ticks():
    """The clock thread running pieces: paused at any moment and finished, the world equals
    the same number of whole ticks."""
    import time

    base = cave_world(2)
    rb = SimRunner(base.copy(), rate=960, partial="on", region="off")
    rb.partial_rows = 9
    rb.start()
    rb.set_paused(False)
    deadline = time.monotonic() + 20
    while rb.world.tick < base.tick + 12 and time.monotonic() < deadline:
        time.sleep(0.01)
    rb.set_paused(True)
    rb.stop()
    assert rb.error is None
    with rb.lock:
        rb.sim.finish_tick()
    n = rb.world.tick - base.tick
    assert n >= 12
    ra = SimRunner(base.copy(), threaded=False, partial="off", region="off")
    ra.step_now(n)
    assert rb.world.same_cells(ra.world)


def test_runner_auto_turns_partial_ticks_on_only_when_a_tick_exceeds_the_budget():
    from inprofundis_tui.game import clock

    r = SimRunner(wet_cave(1), threaded=False, region="off")
    r.view = (0, 0, 10, 10)
    for _ in range(clock.REGION_SAMPLES):
        r._judge(clock.LOCK_BUDGET / 10)
    assert not r.partial_active
    for _ in range(3 * clock.REGION_SAMPLES):
        r._judge(clock.LOCK_BUDGET * 3)
    assert r.partial_active
    with pytest.raises(ValueError):
        SimRunner(wet_cave(1), threaded=False, partial="maybe")
