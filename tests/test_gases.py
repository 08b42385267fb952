"""The gas pass (simulation/gases.py): steam and cave gas rise, gather under ceilings, spread
level-style, and steam condenses into water with the ledger exact.  Hand-built worlds, one per
rule, then properties over random small worlds of rock, water, steam and gas."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation import gases
from inprofundis_tui.simulation.engine import Simulator

FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


def boxed(w: int, h: int, seed: int = 0) -> World:
    """A w x h world of air inside a one-cell rock wall on every side."""
    world = World.empty(w, h, seed=seed)
    world.mat[0, :] = world.mat[-1, :] = M.ROCK
    world.mat[:, 0] = world.mat[:, -1] = M.ROCK
    return world


def run_to_rest(sim: Simulator, max_ticks: int) -> int:
    """Ticks until one tick changes nothing (the tick count of that quiet tick); fails past
    ``max_ticks``."""
    for t in range(1, max_ticks + 1):
        if sim.step(1)[0] == 0:
            return t
    raise AssertionError(f"not at rest after {max_ticks} ticks")


def capped_violations(world: World) -> list[str]:
    """At rest every gas unit sits under a solid, the top border, or a cell full of gas; and
    along each run of such capped open cells in a row the gas totals differ by <= 1."""
    solid = world.solid
    tot = world.gas_total()
    h, w = tot.shape
    capped = np.ones((h, w), bool)
    capped[1:] = solid[:-1] | (tot[:-1] == M.CAPACITY)
    capped &= ~solid
    out = [f"uncapped gas at x={x} y={y}" for y, x in zip(*np.nonzero((tot > 0) & ~capped))]
    for y in range(h):
        x = 0
        while x < w:
            if not capped[y, x]:
                x += 1
                continue
            x0 = x
            while x < w and capped[y, x]:
                x += 1
            run = tot[y, x0:x]
            if run.max() - run.min() >= 2:
                out.append(f"row {y} x={x0}..{x - 1} not level: {run.tolist()}")
    return out


# ------------------------------------------------------------------ rising
def test_gas_rises_one_row_a_tick_through_air():
    w = boxed(3, 8)
    w.gas[6, 1] = 5
    sim = Simulator(w)
    for t in range(1, 6):
        sim.step(1)
        assert w.gas[6 - t, 1] == 5 and w.gas.sum() == 5, t  # exactly one row per tick
    sim.step(3)
    assert w.gas[1, 1] == 5  # under the ceiling, and it stays there
    assert sim.step(5).tolist() == [0] * 5


def test_gas_rises_through_water_which_stays_put():
    w = boxed(3, 7)
    w.water[1:6, 1] = 8  # a shaft full of water
    w.gas[5, 1] = 8
    w.steam[5, 1] = 0
    water = w.water.copy()
    sim = Simulator(w)
    sim.step(4)
    assert w.gas[1, 1] == 8 and w.gas.sum() == 8  # bubbled up to the top of the shaft
    assert np.array_equal(w.water, water)  # the water never moved
    assert capped_violations(w) == []


def test_gas_pours_what_fits_and_spreads_the_rest():
    w = boxed(5, 4)
    w.gas[1, 2] = 6  # the top row's middle cell has room for 2 more
    w.gas[2, 2] = 5
    sim = Simulator(w)
    sim.step(1)
    assert w.gas[1, 2] <= 8 and int(w.gas_total().sum()) == 11
    run_to_rest(sim, 50)
    assert capped_violations(w) == []
    assert w.gas[1].sum() == 11  # all under the ceiling, in one row: 11 units over 3 cells
    assert w.gas[1, 1:4].min() >= 3


def test_steam_rises_before_gas_when_room_is_short():
    w = boxed(3, 4)
    w.gas[1, 1] = 5  # room for 3 above
    w.steam[2, 1] = 2
    w.gas[2, 1] = 2
    sim = Simulator(w)
    sim.step(1)
    # steam (lighter) takes its 2 first, then one gas unit fills the last place
    assert (w.steam[1, 1], w.gas[1, 1], w.steam[2, 1], w.gas[2, 1]) == (2, 6, 0, 1)


# ------------------------------------------------------------------ under the ceiling
def test_gas_gathers_under_the_ceiling_of_a_closed_box_at_rest():
    w = boxed(12, 9, seed=5)
    w.mat[2, 3:7] = M.ROCK  # an upturned cup: gas rising into it is caught under its roof
    w.mat[3, 3] = w.mat[3, 6] = M.ROCK
    rng = np.random.default_rng(1)
    w.gas[3:8, 1:11] = rng.integers(0, 4, (5, 10))
    w.gas[3, 3:7] = 0
    w.gas[6, 4] = 6
    total = int(w.gas.sum())
    sim = Simulator(w)
    run_to_rest(sim, 400)
    assert int(w.gas.sum()) == total
    assert capped_violations(w) == []
    assert w.gas[3, 4:6].sum() > 0  # some was caught in the cup
    assert w.gas[4:].sum() == 0  # the rest rose past it: nothing left low down


def test_a_lone_unit_walks_under_a_flat_ceiling_into_a_chimney():
    w = World.empty(10, 5)
    w.mat[0, :] = M.ROCK
    w.mat[1, :] = M.ROCK
    w.mat[1, 8] = M.AIR  # the chimney, 6 cells away from the unit
    w.mat[4, :] = M.ROCK
    w.gas[2, 2] = 1
    sim = Simulator(w)
    run_to_rest(sim, 40)
    assert w.gas[1, 8] == 1 and w.gas.sum() == 1


def test_single_units_rest_instead_of_hopping():
    w = boxed(8, 3)
    w.gas[1, 1:7] = [2, 1, 2, 1, 2, 1]  # 1-unit steps: level within one unit already
    before = w.gas.copy()
    sim = Simulator(w)
    assert sim.step(10).tolist() == [0] * 10
    assert np.array_equal(w.gas, before)


# ------------------------------------------------------------------ condensation
def test_steam_condenses_over_time_with_the_ledger_exact():
    w = boxed(10, 8, seed=3)
    w.steam[2:6, 1:9] = 8
    steam0 = int(w.steam.sum())
    sim = Simulator(w)
    seen_water = []
    for _ in range(300):
        sim.step(1)
        created, destroyed = sim.ledger[M.WATER, 0], sim.ledger[M.STEAM, 1]
        assert created == destroyed  # one water unit per steam unit
        assert int(w.steam.sum()) == steam0 - destroyed
        assert int(w.water.sum()) == created
        assert sim.ledger[M.WATER, 1] == sim.ledger[M.STEAM, 0] == 0
        w.validate()
        seen_water.append(created)
    # 1/128 per unit and tick: about 90% of 256 units after 300 ticks; far from 0 and all
    assert 0.5 * steam0 < seen_water[-1] < steam0
    assert seen_water[10] < seen_water[100] < seen_water[-1]  # gradually, not at once


def test_steam_waits_without_liquid_room():
    w = boxed(3, 3)
    w.water[1, 1] = 8
    w.steam[1, 1] = 8
    sim = Simulator(w)
    assert sim.step(300).tolist() == [0] * 300
    assert w.steam[1, 1] == 8 and sim.ledger.sum() == 0


def test_condensation_draws_one_hash_byte_per_steam_unit():
    # the pass's own rule, recomputed: which cells of a full-steam sheet condense how much
    from inprofundis_tui.core.hashing import hash5

    w = boxed(40, 3, seed=11)
    w.steam[1, 1:39] = 8
    w.tick = 77
    sim = Simulator(w)
    seed = sim.seed32
    sim.step(1)
    for x in range(1, 39):
        c = sum(((hash5(seed, 77, x, 1, gases.PURPOSE_CONDENSE) >> (8 * i)) & 255)
                < gases.CONDENSE_CHANCE for i in range(4))
        c += sum(((hash5(seed, 77, x, 1, gases.PURPOSE_CONDENSE_MORE) >> (8 * i)) & 255)
                 < gases.CONDENSE_CHANCE for i in range(4))
        assert w.water[1, x] == c, x
        assert w.steam[1, x] == 8 - c, x


def test_gas_passes_switch_on_by_presence():
    w = boxed(4, 4)
    assert [p.name for p in Simulator(w).active_passes()] == []
    w.water[2, 1] = 3
    assert [p.name for p in Simulator(w).active_passes()] == ["water"]  # the fast path
    w.gas[1, 1] = 1
    # the gas pass can make water (condensation), so the water pass comes with it
    assert [p.name for p in Simulator(w).active_passes()] == ["water", "gases"]


# ------------------------------------------------------------------ properties
@st.composite
def gas_worlds(draw, max_w: int = 10, max_h: int = 9):
    """Rock, air, water 0..8, steam and gas with the two capacities respected."""
    w = draw(st.integers(1, max_w))
    h = draw(st.integers(1, max_h))
    n = w * h
    ints = lambda lo, hi: np.array(draw(st.lists(st.integers(lo, hi), min_size=n,  # noqa: E731
                                                 max_size=n))).reshape(h, w)
    rock_share = draw(st.sampled_from([0.0, 0.15, 0.4]))
    world = World.empty(w, h, seed=draw(st.integers(0, 2**40)))
    world.tick = draw(st.integers(0, 2**33))
    rolls = ints(0, 999)
    rock = rolls < rock_share * 1000
    world.mat[:] = np.where(rock, M.ROCK, M.AIR)
    open_ = ~rock
    water = np.where(rolls % 3 == 0, ints(0, 8), 0)
    gas = np.where(rolls % 2 == 0, ints(0, 8), 0)
    steam = np.minimum(ints(0, 8), 8 - gas) * (draw(st.booleans()))
    world.water[:] = water * open_
    world.gas[:] = gas * open_
    world.steam[:] = steam * open_
    return world


def check_tick(world: World, sim: Simulator, start: dict[str, int]) -> None:
    world.validate()  # 0..8 each, capacities, nothing inside solids
    for i, name in enumerate(M.FLUID_NAMES):
        assert world.units()[name] == start[name] + sim.ledger[i, 0] - sim.ledger[i, 1], name


@settings(FAST, max_examples=150)
@given(gas_worlds(), st.integers(1, 25))
def test_gas_worlds_mass_exact_engines_equal_and_step_n_is_n_steps(world, ticks):
    start = world.units()
    a, b, c = world.copy(), world.copy(), world.copy()
    sa = Simulator(a, engine="numba")
    sc = Simulator(c, engine="python")
    for _ in range(ticks):
        ca, cc = sa.step(1), sc.step(1)
        check_tick(a, sa, start)
        assert ca.tolist() == cc.tolist()
        assert a.same_cells(c)
    assert np.array_equal(sa.ledger, sc.ledger)
    sb = Simulator(b, engine="numba")
    sb.step(ticks)
    assert b.same_cells(a) and np.array_equal(sb.ledger, sa.ledger)


@settings(FAST, max_examples=80)
@given(gas_worlds())
def test_gas_without_steam_comes_to_rest_under_ceilings(world):
    world.steam[...] = 0
    world.water[...] = 0  # water alone is the water kernel's business
    sim = Simulator(world)
    run_to_rest(sim, 300)
    assert capped_violations(world) == []
