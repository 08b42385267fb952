"""Fire and lava (simulation/fire.py): one hand-built world per rule and reaction, the buffered
pass's order independence, and properties over random small worlds of every material.

The reactions are tested on fluids that stand still (sealed or settled cells) so they hold
whether or not the passes that move oil, lava and gases have landed; the per-fluid ledger
(start + created - destroyed == end) is checked after every tick throughout.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inprofundis_tui.core import hashing
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import FLUID_LAYERS, World
from inprofundis_tui.simulation import fire as F
from inprofundis_tui.simulation.engine import Simulator
from inprofundis_tui.simulation.passes import TickContext
from inprofundis_tui.simulation.rowsleep import RowSleep

FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


def units(world) -> np.ndarray:
    return np.array([int(world.fluid(f).sum(dtype=np.int64)) for f in range(M.NFLUID)])


class Ledgered:
    """Steps a world and checks, after every tick, the ledger of every fluid (start + created -
    destroyed == end) and the world's invariants (amounts 0..8, capacities, no fluid inside a
    solid).  ``alone=True`` runs the fire pass by itself (the rule exactly, whatever the
    other passes do); otherwise the whole tick pipeline runs."""

    def __init__(self, world, engine="numba", alone=True):
        self.world = world
        self.sim = Simulator(world, engine=engine)
        self.alone = alone
        self.start = units(world)

    def step(self, ticks=1):
        for _ in range(ticks):
            if self.alone:
                F.run(TickContext(self.sim, self.world.tick, 1))
                self.world.tick += 1
            else:
                self.sim.step(1)
            led = self.sim.ledger
            assert np.array_equal(self.start + led[:, 0] - led[:, 1], units(self.world)), (
                self.start, led.tolist(), units(self.world))
            self.check()
        return self

    def check(self):
        if self.alone:
            self.world.validate()
        else:  # the water kernel of main ignores other liquids: check what it cannot break
            fluids = self.world.cells[list(FLUID_LAYERS)]
            assert fluids.max() <= M.CAPACITY
            assert not fluids[:, self.world.solid].any()
            assert self.world.gas_total().max() <= M.CAPACITY

    def until(self, cond, limit=2000):
        for _ in range(limit):
            if cond(self.world):
                return self
            self.step()
        raise AssertionError("condition never met")

    @property
    def ledger(self):
        return self.sim.ledger


def sealed(width, height):
    """A world of rock with open cells to be carved by the test."""
    w = World.empty(width, height, seed=1)
    w.mat[...] = M.ROCK
    return w


# ------------------------------------------------------------------ fire and fuel
def test_wood_burns_to_air(grid):
    w = grid("""
        #####
        #*w #
        #####
    """, seed=3)
    s = Ledgered(w).until(lambda w: w.mat[1, 2] == M.FIRE)
    assert w.timer[1, 2] == M.BURN[M.WOOD]
    for left in range(int(M.BURN[M.WOOD]) - 1, 0, -1):
        s.step()
        assert w.mat[1, 2] == M.FIRE and w.timer[1, 2] == left
    s.step()
    assert w.mat[1, 2] == M.AIR and w.timer[1, 2] == 0
    assert w.mat[1, 1] == M.FIRE  # the torch (a level file's '*', timer 0) burns on
    assert s.ledger.sum() == 0  # wood is a cell material: no fluid made or used


def test_fire_spreads_along_a_wood_bridge(grid):
    w = grid("""
        ############
        #*wwwwwwwww#
        #          #
        ############
    """, seed=11)
    lit = {}
    s = Ledgered(w, alone=False)
    for t in range(3000):
        for x in range(2, 11):
            if w.mat[1, x] == M.FIRE and x not in lit:
                lit[x] = t
        if len(lit) == 9 and not (w.mat[1, 2:11] == M.FIRE).any():
            break
        s.step()
    assert sorted(lit) == list(range(2, 11))
    # fire only spreads to touching fuel: each plank catches after the one before it
    assert all(lit[x] > lit[x - 1] for x in range(3, 11)), lit
    assert (w.mat[1, 2:11] == M.AIR).all()  # burned fuel becomes air


def test_a_fire_on_oil_eats_one_unit_a_tick_then_goes_out():
    w = sealed(3, 3)
    w.mat[1, 1] = M.FIRE
    w.timer[1, 1] = 1  # lit on oil: burns while fuel is left
    w.oil[1, 1] = 5
    s = Ledgered(w)
    for left in (4, 3, 2, 1, 0):
        s.step()
        assert w.mat[1, 1] == M.FIRE and w.oil[1, 1] == left
    s.step()
    assert w.mat[1, 1] == M.AIR and w.timer[1, 1] == 0
    assert s.ledger[M.OIL].tolist() == [0, 5]


@pytest.mark.parametrize("alone", [True, False])
def test_fire_on_an_oil_slick_spreads_and_eats_it_with_the_ledger_exact(alone):
    w = sealed(8, 4)
    w.mat[1:3, 1:7] = M.AIR
    w.mat[1, 3] = M.FIRE  # a torch over a slick of full cells
    w.oil[2, 1:7] = 8
    s = Ledgered(w, alone=alone)
    burned = np.zeros(8, bool)
    for _ in range(400):
        s.step()
        burned |= w.mat[2] == M.FIRE
        if (w.mat == M.FIRE).sum() == 1 and burned.any():
            break  # only the torch is left
    assert w.mat[1, 3] == M.FIRE and (w.mat == M.FIRE).sum() == 1
    assert burned.sum() >= 3  # the fire spread along the slick beyond the torch's cell
    assert s.ledger[M.OIL].tolist() == [0, 48 - int(w.oil.sum())]
    assert w.oil[2][burned].sum() == 0 or not alone  # a cell that burned is burned out


def test_fire_next_to_water_goes_out_making_steam():
    w = sealed(5, 3)
    w.mat[1, 1:4] = M.AIR
    w.mat[1, 2] = M.FIRE
    w.timer[1, 2] = 30  # a burning plank
    w.water[1, 1] = 8
    w.water[1, 3] = 2
    s = Ledgered(w).step()
    assert w.mat[1, 2] == M.AIR and w.timer[1, 2] == 0
    assert w.steam[1, 1] == 1 and w.steam[1, 3] == 1  # each touching water cell boils a unit
    assert w.water[1, 1] == 7 and w.water[1, 3] == 1
    assert s.ledger[M.WATER].tolist() == [0, 2] and s.ledger[M.STEAM].tolist() == [2, 0]


def test_a_torch_over_a_pool_goes_out_in_the_full_pipeline():
    w = sealed(3, 4)
    w.mat[1:3, 1] = M.AIR
    w.mat[1, 1] = M.FIRE
    w.water[2, 1] = 8  # a sealed full cell: the water kernel cannot move it
    s = Ledgered(w, alone=False).step()
    assert w.mat[1, 1] == M.AIR and w.water[2, 1] == 7 and w.steam[2, 1] == 1


def test_fire_in_water_goes_out_and_burning_oil_floats_on_water():
    w = sealed(3, 3)
    w.mat[1, 1] = M.FIRE  # a torch standing in 3 units of water
    w.water[1, 1] = 3
    Ledgered(w).step()
    assert w.mat[1, 1] == M.AIR and w.water[1, 1] == 2 and w.steam[1, 1] == 1

    w = sealed(3, 4)
    w.mat[1:3, 1] = M.AIR
    w.mat[1, 1] = M.FIRE
    w.timer[1, 1] = 1
    w.oil[1, 1] = 4  # burning oil over a full cell of water: not put out, does not boil it
    w.water[2, 1] = 8
    s = Ledgered(w).step()
    assert w.mat[1, 1] == M.FIRE and w.oil[1, 1] == 3 and w.water[2, 1] == 8
    s.step(3)
    assert w.mat[1, 1] == M.FIRE and w.oil[1, 1] == 0 and w.water[2, 1] == 8
    s.step()  # the last flame, with no fuel left, is put out by the water: one unit boils
    assert w.mat[1, 1] == M.AIR and w.water[2, 1] == 7 and w.steam[2, 1] == 1
    assert s.ledger[M.OIL].tolist() == [0, 4] and s.ledger[M.WATER].tolist() == [0, 1]


@pytest.mark.parametrize("alone", [True, False])
def test_lava_ignites_wood_and_moss(grid, alone):
    w = grid("""
        #####
        # m #
        #wL##
        #####
    """, seed=5)
    s = Ledgered(w, alone=alone)
    lit = set()
    for _ in range(500):
        s.step()
        lit |= {name for name, (y, x) in (("wood", (2, 1)), ("moss", (1, 2)))
                if w.mat[y, x] == M.FIRE}
        if w.mat[2, 1] == M.AIR and w.mat[1, 2] == M.AIR:
            break
    assert lit == {"wood", "moss"}  # both caught fire, then burned away to air
    assert w.mat[2, 1] == M.AIR and w.mat[1, 2] == M.AIR
    assert w.lava.sum() == 8 and s.ledger.sum() == 0  # lava lights fuel without being used up


def test_lava_meeting_water_makes_rock_and_steam(grid):
    w = grid("""
        #####
        #L~L#
        #####
    """)
    s = Ledgered(w).step()
    # each lava cell holding nothing but lava that touches water freezes to rock
    assert w.mat[1, 1] == M.ROCK and w.mat[1, 3] == M.ROCK and w.lava.sum() == 0
    assert w.water[1, 2] == 7 and w.steam[1, 2] == 1  # the water cell boils one unit a tick
    assert s.ledger[M.LAVA].tolist() == [0, 16]
    assert s.ledger[M.WATER].tolist() == [0, 1] and s.ledger[M.STEAM].tolist() == [1, 0]
    s.step(3)
    assert w.water[1, 2] == 7  # no lava left: the reaction is over


def test_lava_over_a_pool_crusts_in_the_full_pipeline():
    w = sealed(3, 4)
    w.mat[1:3, 1] = M.AIR
    w.lava[1, 1] = 8
    w.water[2, 1] = 8
    s = Ledgered(w, alone=False).step()
    # the liquids pass runs first: the lava sinks into the pool's cell (density exchange), the
    # water rises into the lava's, and there they meet: the lava crusts, the water boils
    assert w.mat[2, 1] == M.ROCK and w.water[1, 1] == 7 and w.steam[1, 1] == 1
    assert s.ledger[M.LAVA].tolist() == [0, 8]


def test_lava_sharing_a_cell_with_water_reacts_unit_by_unit_until_rock_can_form():
    w = sealed(3, 3)
    w.mat[1, 1] = M.AIR
    w.lava[1, 1] = 3
    w.water[1, 1] = 5
    s = Ledgered(w)
    s.step()
    assert (w.lava[1, 1], w.water[1, 1], w.steam[1, 1]) == (2, 4, 1)
    s.step()
    assert (w.lava[1, 1], w.water[1, 1], w.steam[1, 1]) == (1, 3, 2)
    s.step()  # the last lava unit reacts; water and steam are left, so no rock forms there
    assert (w.lava[1, 1], w.water[1, 1], w.steam[1, 1]) == (0, 2, 3)
    assert w.mat[1, 1] == M.AIR
    assert s.ledger[M.LAVA].tolist() == [0, 3] and s.ledger[M.STEAM].tolist() == [3, 0]


def test_lava_with_gas_in_its_cell_waits_to_make_rock():
    w = sealed(4, 3)
    w.mat[1, 1:3] = M.AIR
    w.lava[1, 1] = 8
    w.steam[1, 1] = 8  # the steam could go nowhere: no rock; one lava unit reacts instead
    w.water[1, 2] = 8
    w.steam[1, 2] = 8  # no gas room: the water cannot boil
    s = Ledgered(w).step()
    assert w.mat[1, 1] == M.AIR and w.lava[1, 1] == 7 and w.water[1, 2] == 8
    assert s.ledger[M.LAVA].tolist() == [0, 1] and s.ledger[M.STEAM].tolist() == [0, 0]


@pytest.mark.parametrize("alone", [True, False])
def test_a_torch_lights_a_gas_pocket_all_at_once(grid, alone):
    w = grid("""
        ##########
        #ggg#gg  #
        #gg*# g  #
        ##########
    """, seed=2)
    pocket = w.gas.astype(bool) & (np.arange(10) < 4)
    other = w.gas.astype(bool) & ~pocket
    s = Ledgered(w, alone=alone)
    s.until(lambda w: (w.mat == M.FIRE).sum() > 1)
    # the whole connected pocket caught in one tick; the pocket behind the wall did not
    assert (w.mat[pocket] == M.FIRE).all() and not (w.mat[other] == M.FIRE).any()
    s.until(lambda w: w.gas[:, :4].sum() == 0, limit=20)
    assert s.ledger[M.GAS].tolist() == [0, 40] and w.gas.sum() == 24
    s.step(2)  # no fuel left: the pocket's fires are out (the torch burns on)
    assert (w.mat == M.FIRE).sum() == 1 and w.mat[2, 3] == M.FIRE


def test_the_gas_chain_stops_at_water():
    w = sealed(5, 3)
    w.mat[1, 1:4] = M.AIR
    w.mat[1, 1] = M.FIRE
    w.timer[1, 1] = 5
    w.gas[1, 1:4] = 4
    w.water[1, 2] = 4  # gas bubbling through water does not burn
    Ledgered(w).step()
    assert w.mat[1, 3] == M.AIR and w.mat[1, 2] == M.AIR and w.gas[1, 3] == 4


def test_no_fire_and_no_lava_switches_the_pass_off(grid):
    w = grid("""
        #####
        #wm~#
        #####
    """)
    names = [p.name for p in Simulator(w).active_passes()]
    assert "fire" not in names and "growth" in names
    w.mat[1, 1] = M.FIRE
    assert "fire" in [p.name for p in Simulator(w).active_passes()]
    w.mat[1, 1] = M.AIR
    w.lava[1, 1] = 2
    assert "fire" in [p.name for p in Simulator(w).active_passes()]


def test_a_burned_floor_wakes_the_sleeping_water_above_it(grid):
    """The water kernel sleeps resting segments within a step call; fire opening a hole under
    a pool must wake it (the pass reports its writes), exactly as if nothing ever slept."""
    picture = """
        ######################################################################
        #                                                                    #
        #                  ~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~          #
        #                  ~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~          #
        #                 #wwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwww#         #
        #                  *                                                 #
        #                                                                    #
        ######################################################################
    """
    a, b = grid(picture, seed=6), grid(picture, seed=6)
    a.mat[2:4, 18] = a.mat[2:4, 59] = M.ROCK  # the pool's walls
    b.mat[...] = a.mat
    Simulator(a).step(400)  # one call: segments sleep across ticks
    sb = Simulator(b)
    for _ in range(400):
        sb.step(1)  # every call starts all awake
    assert a.same_cells(b)
    assert a.water[5:7].sum() > 0  # water fell through the burned planks
    assert (a.mat[4, 19:59] == M.AIR).any()


# ------------------------------------------------------------------ order independence
ALWAYS = np.full(M.NCELL, 0, np.int64)
ALWAYS[[M.WOOD, M.MOSS]] = 256  # every roll ignites: the pass has no randomness left


def _tick_alone(world, tick=0):
    """One fire pass on ``world``, every roll succeeding (python twin, fresh scratch)."""
    cells = world.cells
    H, W = cells.shape[1:]
    flam = np.where(M.FLAMMABLE > 0, 256, 0).astype(np.int64)
    ledger = np.zeros((M.NFLUID, 2), np.int64)
    n = H * W
    fn = F._python_tick()
    rows = RowSleep(H)  # every row awake
    fn(cells, M.SOLID, ALWAYS, M.BURN, flam, 0, tick, np.zeros((H, W), np.int32),
       np.zeros(n, np.int64), np.zeros(n, np.int64), np.zeros(n, np.int64), ledger, rows.wm,
       rows.wl, rows.wg, rows.wt, rows.seen_for("fire"), rows.begin_pass(), rows.stats)
    return ledger


@st.composite
def material_worlds(draw, max_w=9, max_h=8):
    """Random small worlds of every cell material and fluid, valid by construction: solids
    hold nothing, liquids and gases each total <= 8 per cell, fire cells have any timer."""
    w = draw(st.integers(1, max_w))
    h = draw(st.integers(1, max_h))
    n = w * h
    mats = [M.AIR, M.AIR, M.ROCK, M.DIRT, M.WOOD, M.MOSS, M.FIRE, M.SAND, M.BOULDER]
    world = World.empty(w, h, seed=draw(st.integers(0, 2**32 - 1)))
    world.tick = draw(st.integers(0, 10**6))
    world.mat[...] = np.array(
        draw(st.lists(st.sampled_from(mats), min_size=n, max_size=n))).reshape(h, w)
    world.timer[...] = np.where(world.mat == M.FIRE, np.array(
        draw(st.lists(st.integers(0, 12), min_size=n, max_size=n))).reshape(h, w), 0)
    open_ = ~world.solid
    for group in (M.LIQUIDS, M.GASES):
        room = np.full((h, w), M.CAPACITY, np.int64)
        for f in draw(st.permutations(list(group))):
            share = draw(st.sampled_from([0.0, 0.3, 0.7]))
            a = np.array(draw(st.lists(st.integers(0, 8), min_size=n, max_size=n))).reshape(h, w)
            roll = np.array(draw(st.lists(st.integers(0, 9), min_size=n, max_size=n))).reshape(h, w)
            a = np.where(open_ & (roll < share * 10), np.minimum(a, room), 0)
            world.fluid(f)[...] = a
            room -= a
    world.validate()
    return world


@settings(FAST, max_examples=150)
@given(material_worlds())
def test_the_pass_does_not_depend_on_scan_order(world):
    """The rules have no preferred direction and (with every roll succeeding) no randomness,
    so a buffered pass must commute with mirroring and transposing the world.  An in-place
    scan would not: what it wrote early would change what it decides later."""
    views = [
        (lambda a: a[:, :, ::-1]),  # mirror left-right
        (lambda a: a[:, ::-1, :]),  # upside down
        (lambda a: a.transpose(0, 2, 1)),  # swap rows and columns
    ]
    ref = world.copy()
    led = _tick_alone(ref)
    for v in views:
        other = World.from_cells(np.ascontiguousarray(v(world.cells)))
        assert np.array_equal(_tick_alone(other), led)
        assert np.array_equal(other.cells, v(ref.cells))


# ------------------------------------------------------------------ properties
@settings(FAST, max_examples=120)
@given(material_worlds(), st.integers(1, 12), st.booleans())
def test_ledger_exact_every_tick_and_engines_agree(world, ticks, alone):
    """Alone, the fire pass keeps every invariant (``World.validate``); in the pipeline, the
    ones main's water kernel (blind to other liquids) cannot break."""
    a, b = world.copy(), world.copy()
    sa, sb = Ledgered(a, "numba", alone), Ledgered(b, "python", alone)
    for _ in range(ticks):
        sa.step()
        sb.step()
        assert a.same_cells(b)
    assert np.array_equal(sa.ledger, sb.ledger)


@settings(FAST, max_examples=60)
@given(material_worlds(), st.integers(1, 15))
def test_step_n_equals_n_single_steps_and_runs_repeat(world, ticks):
    a, b, c = world.copy(), world.copy(), world.copy()
    sa = Simulator(a)
    sa.step(ticks)
    sb = Simulator(b)
    for _ in range(ticks):
        sb.step(1)
    Simulator(c).step(ticks)
    assert a.same_cells(b) and a.same_cells(c) and a.tick == b.tick
    assert np.array_equal(sa.ledger, sb.ledger)


def test_rolls_come_from_the_counter_hash_only():
    """Ignition is a pure function of (seed, tick, x, y, purpose): the same world at the same
    tick ignites the same cells, and another seed draws other rolls."""
    w = World.empty(40, 3, seed=1)
    w.mat[1, :] = M.WOOD
    w.mat[0, :] = M.FIRE
    w.timer[0, :] = 9
    a, b, c = w.copy(), w.copy(), w.copy()
    c.seed = 2
    for x in (a, b, c):
        Simulator(x).step(1)
    assert a.same_cells(b) and not a.same_cells(c)
    lit = set(np.nonzero(a.mat[1] == M.FIRE)[0])
    seed = Simulator(w).seed32
    want = {x for x in range(40)
            if (hashing.hash5(seed, 0, x, 1, F.PURPOSE_IGNITE + 1) & 255) < M.FUEL[M.WOOD]}
    assert lit == want


@pytest.mark.parametrize("engine", ["numba", "python"])
def test_shipped_fire_levels_keep_their_ledgers(engine, level_paths):
    from inprofundis_tui.core.levelfile import read_level

    for name in ("wood_bridge.txt", "lava_fall.txt", "torch_gas.txt"):
        p = next(q for q in level_paths if q.name == name)
        w = read_level(p)
        Ledgered(w, engine).step(60 if engine == "python" else 300)
