"""The falling-solids pass (simulation/granular.py): sand and boulders fall, sink through
fluids by swapping with them, sand piles with slopes of at most one cell, a boulder rolls off a
boulder, landings are reported as hits and the player is never overwritten.  Hand-built
worlds, one per rule, then properties over random small worlds mixing sand, boulders, water,
steam and gas."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation import granular
from inprofundis_tui.simulation.engine import Simulator

FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


def boxed(w: int, h: int, seed: int = 0) -> World:
    world = World.empty(w, h, seed=seed)
    world.mat[0, :] = world.mat[-1, :] = M.ROCK
    world.mat[:, 0] = world.mat[:, -1] = M.ROCK
    return world


def run_to_rest(sim: Simulator, max_ticks: int) -> int:
    for t in range(1, max_ticks + 1):
        if sim.step(1)[0] == 0:
            return t
    raise AssertionError(f"not at rest after {max_ticks} ticks")


def column_heights(world: World, y_floor: int, x0: int, x1: int) -> list[int]:
    """Sand cells stacked on row ``y_floor`` (and up, without gaps) in columns x0..x1-1."""
    out = []
    for x in range(x0, x1):
        n = 0
        while y_floor - n >= 0 and world.mat[y_floor - n, x] == M.SAND:
            n += 1
        out.append(n)
    return out


# ------------------------------------------------------------------ falling and sinking
def test_sand_falls_one_row_a_tick_and_reports_its_landing():
    w = boxed(3, 8)
    w.mat[1, 1] = M.SAND
    sim = Simulator(w)
    for t in range(1, 6):
        sim.step(1)
        assert w.mat[1 + t, 1] == M.SAND and (w.mat == M.SAND).sum() == 1, t
        assert w.flags[1 + t, 1] & granular.FALLING
        assert sim.hits == []
    sim.step(1)  # on the floor row 6 now, blocked by the rock at row 7
    assert w.mat[6, 1] == M.SAND
    assert sim.hits == [(1, 7, M.ROCK)]
    assert not w.flags[6, 1] & granular.FALLING
    assert sim.step(3).tolist() == [0, 0, 0] and sim.hits == []  # at rest: no more reports


def test_sand_sinks_through_water_pushing_it_up_with_mass_exact():
    w = boxed(3, 9)
    w.mat[1, 1] = M.SAND
    w.water[2:8, 1] = 8  # a shaft full of water under the grain
    w.water[4, 1] = 5
    w.flags[2:8, 1] = 3
    sim = Simulator(w)
    for _ in range(12):
        sim.step(1)
        assert w.total_water() == 45
        w.validate()
    assert w.mat[7, 1] == M.SAND  # at the bottom of the shaft
    assert w.mat[1:7, 1].tolist() == [M.AIR] * 6
    assert w.water[1:7, 1].sum() == 45 and w.water[7, 1] == 0  # all of it above the grain


def test_a_falling_solid_carries_every_fluid_of_the_cell_up():
    w = boxed(3, 4)
    w.mat[1, 1] = M.BOULDER
    w.water[2, 1], w.oil[2, 1], w.steam[2, 1], w.gas[2, 1] = 3, 2, 1, 4
    w.flags[2, 1] = 3
    Simulator(w).step(1)
    assert w.mat[2, 1] == M.BOULDER and w.mat[1, 1] == M.AIR
    assert (w.water[1, 1], w.oil[1, 1], w.steam[1, 1], w.gas[1, 1]) == (3, 2, 1, 4)
    assert w.flags[1, 1] == 3  # the liquids' flow direction went up with them
    assert w.flags[2, 1] == granular.FALLING


def test_moss_is_crushed_and_fire_smothered_by_a_falling_solid():
    w = boxed(4, 5)
    w.mat[1, 1] = M.SAND
    w.mat[2, 1] = M.MOSS
    w.mat[1, 2] = M.BOULDER
    w.mat[2, 2] = M.FIRE
    w.timer[2, 2] = 9
    from inprofundis_tui.simulation import passes

    granular.run(passes.TickContext(Simulator(w), 0, 1))  # this pass alone (no fire pass)
    assert w.mat[2, 1] == M.SAND and w.mat[1, 1] == M.AIR
    assert w.mat[2, 2] == M.BOULDER and w.mat[1, 2] == M.AIR
    assert w.timer[1, 2] == 0 and w.timer[2, 2] == 0


# ------------------------------------------------------------------ piles and rolling
def test_sand_pile_slopes_at_most_one_at_rest():
    w = boxed(23, 16, seed=2)
    w.mat[1:8, 9:14] = M.SAND  # a block of 35 grains dropped on a flat floor
    sim = Simulator(w)
    run_to_rest(sim, 200)
    h = column_heights(w, 14, 1, 22)
    assert sum(h) == 35 and (w.mat == M.SAND).sum() == 35  # no gaps, nothing lost
    assert max(abs(a - b) for a, b in zip(h, h[1:])) <= 1, h
    assert max(h) >= 3  # a pile, not a layer


def test_sand_slides_only_down_a_step_of_two():
    w = boxed(5, 5)
    w.mat[3, 1:4] = M.SAND
    w.mat[2, 2] = M.SAND  # a 1-cell step each side: stable
    before = w.mat.copy()
    sim = Simulator(w)
    assert sim.step(5).tolist() == [0] * 5 and np.array_equal(w.mat, before)
    w.mat[1, 2] = M.SAND  # now the middle column is 2 higher than its neighbours
    sim.invalidate(2, 1, 3, 2)  # (sleep lasts across calls: edits are reported)
    sim.step(1)
    assert (w.mat[1:4, 2] == M.SAND).sum() == 2 and (w.mat == M.SAND).sum() == 5


def test_boulder_rolls_off_a_boulder_to_a_free_side():
    w = boxed(5, 4)
    w.mat[2, 2] = M.BOULDER
    w.mat[1, 2] = M.BOULDER
    sim = Simulator(w)
    sim.step(1)
    assert w.mat[2, 2] == M.BOULDER and w.mat[1, 2] == M.AIR
    assert (w.mat[2, 1] == M.BOULDER) != (w.mat[2, 3] == M.BOULDER)  # one side, diagonally
    w2 = boxed(5, 4)
    w2.mat[2, 2] = w2.mat[1, 2] = M.BOULDER
    w2.mat[2, 1] = M.ROCK  # left side blocked below: it must roll right
    Simulator(w2).step(1)
    assert w2.mat[2, 3] == M.BOULDER and w2.mat[1, 2] == M.AIR


def test_boulder_on_sand_or_rock_stays_put():
    w = boxed(5, 4)
    w.mat[2, 2] = M.SAND
    w.mat[1, 2] = M.BOULDER
    w.mat[1, 1] = M.ROCK
    w.mat[2, 1] = M.BOULDER  # boulder on rock (the floor wall)
    before = w.mat.copy()
    assert Simulator(w).step(4).tolist() == [0] * 4
    assert np.array_equal(w.mat, before)


def test_boulder_landing_on_the_player_reports_a_hit_and_leaves_the_player():
    w = boxed(3, 7)
    w.mat[5, 1] = M.PLAYER
    w.mat[1, 1] = M.BOULDER
    sim = Simulator(w)
    reports = []
    for _ in range(6):
        sim.step(1)
        reports.append(list(sim.hits))
        assert w.mat[5, 1] == M.PLAYER
    assert reports[:3] == [[], [], []]  # falling rows 2, 3, 4
    assert reports[3] == [(1, 5, M.PLAYER)]  # landed on the player: exactly once
    assert reports[4:] == [[], []]
    assert w.mat[4, 1] == M.BOULDER


def test_a_solid_that_never_fell_reports_nothing():
    w = boxed(3, 4)
    w.mat[1, 1] = M.BOULDER
    w.mat[2, 1] = M.PLAYER
    sim = Simulator(w)
    sim.step(3)
    assert sim.hits == [] and w.mat[2, 1] == M.PLAYER


def test_hits_agree_between_engines():
    w = boxed(12, 10, seed=4)
    w.mat[1:4, 2:10] = M.SAND
    w.mat[1, 5] = M.BOULDER
    w.mat[8, 6] = M.PLAYER
    a, b = w.copy(), w.copy()
    sa, sb = Simulator(a, engine="numba"), Simulator(b, engine="python")
    total = 0
    for _ in range(20):
        sa.step(1)
        sb.step(1)
        assert sa.hits == sb.hits
        total += len(sa.hits)
        assert a.same_cells(b)
    assert total > 0


def test_granular_pass_switches_on_by_presence():
    w = boxed(4, 4)
    w.mat[1, 1] = M.SAND
    assert [p.name for p in Simulator(w).active_passes()] == ["granular"]


# ------------------------------------------------------------------ properties
@st.composite
def mixed_worlds(draw, max_w: int = 10, max_h: int = 9, steam: bool = True):
    """Rock, sand, boulders, a player, air; water, steam and gas in the open cells."""
    w = draw(st.integers(1, max_w))
    h = draw(st.integers(1, max_h))
    n = w * h

    def ints(lo, hi):
        return np.array(draw(st.lists(st.integers(lo, hi), min_size=n, max_size=n))).reshape(h, w)

    world = World.empty(w, h, seed=draw(st.integers(0, 2**40)))
    world.tick = draw(st.integers(0, 2**33))
    mats = draw(st.lists(st.sampled_from([M.AIR] * 4 + [M.ROCK, M.SAND, M.SAND, M.BOULDER]),
                         min_size=n, max_size=n))
    world.mat[:] = np.array(mats).reshape(h, w)
    if draw(st.booleans()):
        world.mat[draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1))] = M.PLAYER
    open_ = ~world.solid
    rolls = ints(0, 5)
    world.water[:] = np.where(open_ & (rolls < 3), ints(0, 8), 0)
    gas = np.where(open_ & (rolls % 2 == 0), ints(0, 8), 0)
    world.gas[:] = gas
    if steam:
        world.steam[:] = np.where(open_, np.minimum(ints(0, 8), 8 - gas), 0)
    world.flags[:] = np.where(open_ & (world.water > 0), ints(0, 3) & 3, 0)
    return world


def check_tick(world: World, sim: Simulator, start: dict[str, int], player) -> None:
    world.validate()  # 0..8 each, both capacities, no fluid inside solids
    units = world.units()
    for i, name in enumerate(M.FLUID_NAMES):
        assert units[name] == start[name] + sim.ledger[i, 0] - sim.ledger[i, 1], name
    assert np.array_equal(np.argwhere(world.mat == M.PLAYER), player)  # never overwritten


@settings(FAST, max_examples=150)
@given(mixed_worlds(), st.integers(1, 25))
def test_mixed_worlds_invariants_engines_and_step_n(world, ticks):
    start = world.units()
    grains = ((world.mat == M.SAND).sum(), (world.mat == M.BOULDER).sum())
    player = np.argwhere(world.mat == M.PLAYER)
    a, b, c = world.copy(), world.copy(), world.copy()
    sa, sc = Simulator(a, engine="numba"), Simulator(c, engine="python")
    for _ in range(ticks):
        ca, cc = sa.step(1), sc.step(1)
        check_tick(a, sa, start, player)
        assert ((a.mat == M.SAND).sum(), (a.mat == M.BOULDER).sum()) == grains
        assert ca.tolist() == cc.tolist() and sa.hits == sc.hits
        assert a.same_cells(c)
        for x, y, m in sa.hits:  # a report names a solid cell that is really there
            assert M.SOLID[m] and a.mat[y, x] == m
    sb = Simulator(b, engine="numba")
    sb.step(ticks)
    assert b.same_cells(a) and np.array_equal(sb.ledger, sa.ledger)
    # determinism: the same run again
    d = world.copy()
    Simulator(d, engine="numba").step(ticks)
    assert d.same_cells(a)


@settings(FAST, max_examples=80)
@given(mixed_worlds(steam=False))
def test_mixed_worlds_without_steam_come_to_rest(world):
    sim = Simulator(world)
    run_to_rest(sim, 600)
    world.validate()
    # at rest: no falling solid over an open cell
    falls = M.FALLS[world.mat] != 0
    below_open = np.zeros_like(falls)
    below_open[:-1] = ~world.solid[1:]
    assert not (falls & below_open).any()


@settings(FAST, max_examples=60)
@given(st.integers(3, 14), st.integers(3, 10), st.lists(st.integers(0, 999), min_size=140,
                                                        max_size=140), st.integers(0, 2**32))
def test_random_sand_in_a_box_rests_in_piles_of_slope_at_most_one(w, h, rolls, seed):
    world = boxed(w + 2, h + 2, seed=seed)
    share = rolls[0] % 70
    cells = np.array(rolls[: w * h] + [0] * max(0, w * h - len(rolls)))[: w * h].reshape(h, w)
    world.mat[1:-1, 1:-1] = np.where(cells % 100 < share, M.SAND, M.AIR)
    grains = int((world.mat == M.SAND).sum())
    run_to_rest(Simulator(world), 300)
    heights = column_heights(world, h, 1, w + 1)
    assert sum(heights) == grains  # every grain stands in a gapless column on the floor
    assert all(abs(a - b) <= 1 for a, b in zip(heights, heights[1:])), heights
