"""Lasting sleep for the tick pipeline (``simulation/rowsleep.py``): exact, with every material.

The oracle is ``Simulator.always_awake``: every tick starts with every row awake and every
verdict forgotten (a full scan), and the snapshot of the changed count is taken afresh.  A
sleeping simulator must give, tick by tick, the same worlds, changed counts, ledgers and hits,
in one long call, in one-tick calls (as the app steps) and with random edits between calls
that are reported through ``Simulator.invalidate`` -- on worlds holding every material.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation.engine import Simulator
from inprofundis_tui.simulation.stress import WorldSpec
from inprofundis_tui.simulation.stress_materials import MATERIAL_LAYOUTS, make_material_world

FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
RULES = ("pressure", "level", "classic")


def material_world(seed: int, layout: str, w: int, h: int, rules: str = "level") -> World:
    return make_material_world(WorldSpec(0, seed, "msmall", layout, rules, w, h))


@functools.lru_cache(maxsize=None)
def _cave(seed: int, w: int, h: int) -> World:
    from inprofundis_tui.bench.scenes import with_every_material
    from inprofundis_tui.generation.caves import generate_cave

    return with_every_material(generate_cave(seed, w, h), seed=seed)


def cave_world(seed: int, w: int = 80, h: int = 40) -> World:
    """A generated cave with every material (the bench's "living cave", small)."""
    return _cave(seed, w, h).copy()


def paint(world: World, rng: np.random.Generator, x0: int, y0: int, x1: int, y1: int) -> None:
    """Overwrite a rectangle with one random material and random fluids (a valid world)."""
    m = int(rng.choice([M.AIR, M.ROCK, M.DIRT, M.SAND, M.BOULDER, M.WOOD, M.MOSS, M.FIRE]))
    box = (slice(y0, y1), slice(x0, x1))
    world.mat[box] = m
    world.flags[box] = 0
    world.timer[box] = int(rng.integers(0, 5)) if m == M.FIRE else 0
    for f in range(M.NFLUID):
        world.fluid(f)[box] = 0
    if M.SOLID[m]:
        return
    shape = (y1 - y0, x1 - x0)
    liq = rng.choice(list(M.LIQUIDS), 1)[0]
    world.fluid(int(liq))[box] = rng.integers(0, M.CAPACITY + 1, shape)
    gas = rng.choice(list(M.GASES), 1)[0]
    world.fluid(int(gas))[box] = rng.integers(0, M.CAPACITY + 1, shape) * (rng.random(shape) < 0.3)


def run_oracle(world: World, rules: str, engine: str, calls: list[int]):
    """The always-awake run, one tick per call: (world, counts, ledger, hits per call)."""
    sim = Simulator(world, rules, engine)
    sim.always_awake = True
    counts, hits = [], []
    for n in calls:
        for _ in range(n):
            counts.append(int(sim.step(1)[0]))
            hits.extend(sim.hits)
    return counts, sim.ledger.copy(), hits


def check_same(base: World, rules: str, engine: str, calls: list[int]) -> None:
    a, b, c = base.copy(), base.copy(), base.copy()
    want, ledger, hits = run_oracle(b, rules, engine, calls)
    sa = Simulator(a, rules, engine)  # long calls
    got = []
    got_hits = []
    for n in calls:
        got.extend(sa.step(n).tolist())
        got_hits.extend(sa.hits)
    sc = Simulator(c, rules, engine)  # one tick per call
    one = []
    for _ in range(sum(calls)):
        one.extend(sc.step(1).tolist())
    assert got == want and one == want
    assert a.same_cells(b) and c.same_cells(b)
    assert np.array_equal(sa.ledger, ledger) and np.array_equal(sc.ledger, ledger)
    assert sorted(got_hits) == sorted(hits)


# Uncompiled (the coverage run) the python-engine test below runs the same lines.
@pytest.mark.needs_jit
@pytest.mark.parametrize("layout", MATERIAL_LAYOUTS)
@pytest.mark.parametrize("rules", RULES)
def test_every_layout_sleeps_exactly(layout, rules):
    world = material_world(7, layout, 41, 23, rules)
    check_same(world, rules, "numba", [1, 7, 30, 2, 60])


@pytest.mark.needs_jit
@pytest.mark.parametrize("rules", RULES)
def test_living_cave_sleeps_exactly(rules):
    check_same(cave_world(3), rules, "numba", [5, 1, 40, 1, 1, 80])


@pytest.mark.parametrize("layout", ["mix", "burning", "lava", "sand_rain"])
def test_python_engine_sleeps_exactly_too(layout):
    world = material_world(11, layout, 14, 9)
    check_same(world, "level", "python", [1, 4, 10])


def oracle_pair(seed: int, layout: str, rules: str):
    """A small world and two copies: one stepped by a sleeping simulator, one by the always-awake
    oracle.  Returns (base, a, b, sa, sb)."""
    base = cave_world(seed % 8, 80, 24) if layout == "cave" else material_world(
        seed, layout, 37, 21, rules)
    a, b = base.copy(), base.copy()
    sa, sb = Simulator(a, rules), Simulator(b, rules)
    sb.always_awake = True
    return base, a, b, sa, sb


@settings(FAST, max_examples=40)
@given(seed=st.integers(0, 2**16), layout=st.sampled_from(MATERIAL_LAYOUTS + ("cave",)),
       rules=st.sampled_from(RULES),
       edits=st.lists(st.tuples(st.integers(1, 25), st.integers(0, 10**6), st.integers(0, 9)),
                      min_size=1, max_size=6))
def test_random_reported_edits_match_the_always_awake_oracle(seed, layout, rules, edits):
    """Calls of random lengths with random edits between them -- any material painted over a
    small rectangle, or a whole-world invalidate -- reported to the sleeping simulator only;
    tick by tick the same counts, worlds, ledgers and hits as the full scan."""
    base, a, b, sa, sb = oracle_pair(seed, layout, rules)
    rng = np.random.default_rng(seed)
    h, w = base.height, base.width
    for ticks, where, kind in edits:
        ca = sa.step(ticks)
        ha = list(sa.hits)
        cb, hb = [], []
        for _ in range(ticks):
            cb.extend(sb.step(1).tolist())
            hb.extend(sb.hits)
        assert ca.tolist() == cb and a.same_cells(b)
        assert sorted(ha) == sorted(hb)
        y, x = divmod(where % (h * w), w)
        x0, x1, y0, y1 = max(0, x - kind), min(w, x + 2), max(0, y - 1), min(h, y + 1 + kind % 3)
        state = rng.bit_generator.state
        paint(a, rng, x0, y0, x1, y1)
        rng.bit_generator.state = state
        paint(b, rng, x0, y0, x1, y1)
        if kind == 9:
            sa.invalidate()
        else:
            sa.invalidate(x0, y0, x1, y1)
    assert np.array_equal(sa.ledger, sb.ledger)


def test_a_world_at_rest_skips_whole_ticks_and_wakes_on_an_edit():
    """At rest the pipeline proves every row quiet and then skips whole ticks; a reported
    edit wakes exactly what it must (the full scan agrees)."""
    world = material_world(5, "quiet", 40, 20)
    sim = Simulator(world, "level")
    for _ in range(100):
        if sim.step(40)[-1] == 0:
            break
    assert sim.step(1)[0] == 0
    assert "granular" in sim._path  # the pipeline, not the water fast path
    sim.step(1)
    assert sim._rows.quiet
    before = world.copy()
    assert sim.step(50).max() == 0 and world.same_cells(before)
    # sand painted over open air (reported): it falls on the next tick
    ys, xs = np.nonzero((world.mat[:-1] == M.AIR) & (world.mat[1:] == M.AIR))
    y, x = int(ys[0]), int(xs[0])
    world.mat[y, x] = M.SAND
    for f in range(M.NFLUID):
        world.fluid(f)[y, x] = 0
    world.flags[y, x] = 0
    oracle = world.copy()
    sim.invalidate(x, y, x + 1, y + 1)
    want = Simulator(oracle, "level")
    want.always_awake = True
    assert sim.step(3).tolist() == [int(want.step(1)[0]) for _ in range(3)]
    assert world.same_cells(oracle)
    assert world.mat[y, x] != M.SAND  # it moved


def test_unreported_edit_is_not_seen_at_rest():
    """The contract is real: a sleeping pipeline does not look at rows nobody reported."""
    world = material_world(5, "quiet", 40, 20)
    sim = Simulator(world, "level")
    for _ in range(100):
        if sim.step(40)[-1] == 0:
            break
    sim.step(2)
    ys, xs = np.nonzero((world.mat[:-1] == M.AIR) & (world.mat[1:] == M.AIR)
                        & (world.liquid_total()[:-1] == 0) & (world.gas_total()[:-1] == 0))
    y, x = int(ys[0]), int(xs[0])
    world.mat[y, x] = M.SAND
    assert sim.step(1).tolist() == [0] and world.mat[y, x] == M.SAND  # unreported: unseen
    sim.invalidate(x, y, x + 1, y + 1)
    assert sim.step(1)[0] > 0 and world.mat[y, x] != M.SAND


def test_presence_is_kept_row_by_row_through_reported_edits():
    """What a world holds is rescanned only on reported (or written) rows, and still switches
    passes on and off exactly: sand removed -> the water fast path; oil poured -> liquids."""
    from inprofundis_tui.core.levelfile import parse_level

    world = parse_level("#" * 12 + "\n" + "#  s       #\n" + "#          #\n"
                        + "#~~~~~~~~~~#\n" + "#" * 12 + "\n")
    sim = Simulator(world, "level")
    sim.step(5)
    assert [p.name for p in sim.active_passes()] == ["water", "granular"]
    ys, xs = np.nonzero(world.mat == M.SAND)
    world.mat[ys, xs] = M.AIR
    sim.invalidate_cells(ys, xs)
    assert [p.name for p in sim.active_passes()] == ["water"]
    sim.step(3)
    assert sim._path == "fast"
    world.water[3, 4] = 0
    world.oil[3, 4] = 8
    sim.invalidate(4, 3, 5, 4)
    assert [p.name for p in sim.active_passes()] == ["liquids"]
    oracle = world.copy()
    truth = Simulator(oracle, "level")
    truth.always_awake = True
    assert sim.step(20).tolist() == [int(truth.step(1)[0]) for _ in range(20)]
    assert world.same_cells(oracle)


def _burning_beside_rest(w: int = 24, h: int = 10) -> World:
    """Sand at rest on a rock floor, dry moss on the rock (no water: nothing to roll for) and,
    apart from both, one fire in open air with a long timer and no fuel: for 20 ticks the only
    writes are that fire's timer counting down."""
    world = World.empty(w, h, seed=5)
    world.mat[h - 1] = M.ROCK
    world.mat[h - 2, : w // 2] = M.SAND
    world.mat[h - 2, w - 3] = M.MOSS
    world.mat[h - 4, w - 1] = M.ROCK
    world.mat[h - 4, w - 2] = M.MOSS
    world.mat[h - 3, 4] = M.FIRE
    world.timer[h - 3, 4] = 20
    world.validate()
    return world


@pytest.mark.parametrize("engine", ["numba", "python"])
def test_fire_timers_alone_wake_no_other_pass(engine):
    """A fire counting down writes its timer and nothing else: the falling-solids and growth
    rows around it stay asleep (their verdicts are not renewed), the fire's row wakes only the
    fire pass, and the changed count still counts the timer -- the same as the oracle."""
    world = _burning_beside_rest()
    sim = Simulator(world.copy(), "level", engine)
    sim.step(2)  # every pass visits once and finds nothing to do but the fire
    rs = sim._rows
    assert {"granular", "growth", "fire"} <= set(rs.seen)
    before = {p: rs.seen[p].copy() for p in ("granular", "growth")}
    wm, wl, wg, wt = rs.wm.copy(), rs.wl.copy(), rs.wg.copy(), rs.wt.copy()
    timer = int(sim.world.timer[world.height - 3, 4])
    counts = sim.step(6).tolist()
    assert counts == [1] * 6  # the fire's cell changed (its timer) each tick
    assert int(sim.world.timer[world.height - 3, 4]) == timer - 6
    for p, v in before.items():
        assert np.array_equal(rs.seen[p], v), f"{p} visited a row only a timer was written in"
    assert np.array_equal(rs.wm, wm) and np.array_equal(rs.wl, wl) and np.array_equal(rs.wg, wg)
    assert (rs.wt != wt).tolist() == [y == world.height - 3 for y in range(world.height)]
    check_same(world, "level", engine, [1, 7, 1, 14, 3])  # through the fire going out


@pytest.mark.parametrize("rules", RULES)
def test_a_reported_timer_edit_wakes_the_fire(rules):
    """A torch (a fire with timer 0) with nothing to burn sleeps; an edit of its timer alone,
    reported, must make it count down and go out as in the oracle -- in whole ticks and in
    ticks run in pieces (``step_rows``)."""
    world = _burning_beside_rest()
    y, x = world.height - 3, 4
    world.timer[y, x] = 0
    a, b, c = world.copy(), world.copy(), world.copy()
    sa, sb, sc = Simulator(a, rules), Simulator(b, rules), Simulator(c, rules)
    sb.always_awake = True
    for k in range(4):
        want = [int(sb.step(1)[0]) for _ in range(6)]
        assert sa.step(6).tolist() == want
        pieces = []
        for _ in range(6):
            done = None
            while done is None:
                done = sc.step_rows(3)
            pieces.append(done)
        assert pieces == want
        assert a.same_cells(b) and c.same_cells(b)
        if k == 0:
            assert sa._rows.quiet and want[-1] == 0  # the torch's world is at rest
        for wd in (a, b, c):
            wd.timer[y, x] = 2 + k  # the torch relit with a timer: it burns out
        sa.invalidate(x, y, x + 1, y + 1)
        sc.invalidate(x, y, x + 1, y + 1)
        if k % 2:  # and back to a torch on the next tick (the fire is out by then or not)
            assert int(sa.step(1)[0]) == int(sb.step(1)[0])
            assert sc.step_rows(1 << 20) is not None
            for wd in (a, b, c):
                wd.mat[y, x] = M.FIRE
                wd.timer[y, x] = 0
            sa.invalidate(x, y, x + 1, y + 1)
            sc.invalidate(x, y, x + 1, y + 1)
    assert a.same_cells(b) and c.same_cells(b)


@settings(FAST, max_examples=25)
@given(seed=st.integers(0, 2**16), layout=st.sampled_from(("burning", "lava", "mix", "cave")),
       rules=st.sampled_from(RULES),
       edits=st.lists(st.tuples(st.integers(1, 12), st.integers(0, 10**6), st.integers(0, 6)),
                      min_size=1, max_size=6))
def test_random_reported_timer_edits_match_the_always_awake_oracle(seed, layout, rules, edits):
    """Edits of timers alone (every fire of a small rectangle given a random timer: torches
    lit, burning cells made torches), reported, between calls of random lengths: tick by tick
    the same counts and worlds as the full scan."""
    base, a, b, sa, sb = oracle_pair(seed, layout, rules)
    rng = np.random.default_rng(seed)
    h, w = base.height, base.width
    for ticks, where, kind in edits:
        ca = sa.step(ticks)
        cb = [int(sb.step(1)[0]) for _ in range(ticks)]
        assert ca.tolist() == cb and a.same_cells(b)
        y, x = divmod(where % (h * w), w)
        box = (slice(max(0, y - kind), min(h, y + kind + 1)),
               slice(max(0, x - 2 * kind), min(w, x + 2 * kind + 1)))
        t = rng.integers(0, 6, (box[0].stop - box[0].start, box[1].stop - box[1].start))
        for wd in (a, b):
            fire = wd.mat[box] == M.FIRE
            wd.timer[box] = np.where(fire, t, wd.timer[box])
        sa.invalidate(box[1].start, box[0].start, box[1].stop, box[0].stop)
    assert np.array_equal(sa.ledger, sb.ledger)
