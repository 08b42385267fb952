"""Moss (simulation/growth.py): grows only on damp rock and dirt next to water, from moss; is
open to fluids; burns.  The growth rule is checked against its own definition on every cell."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.jitconfig import rebind
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation import growth as G
from inprofundis_tui.simulation.engine import Simulator
from inprofundis_tui.simulation.passes import TickContext
from inprofundis_tui.simulation.rowsleep import RowSleep

FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


def grow_alone(world, ticks, engine="numba"):
    """Run the growth pass by itself (fluids stand still) for ``ticks`` ticks."""
    sim = Simulator(world, engine=engine)
    for _ in range(ticks):
        G.run(TickContext(sim, world.tick, 1))
        world.tick += 1


def may_grow(world) -> np.ndarray:
    """The rule's conditions, except the roll, for every cell (numpy, written independently)."""
    mat = world.mat
    h, w = mat.shape
    pad = lambda a, v: np.pad(a, 1, constant_values=v)  # noqa: E731
    m = pad(mat, M.ROCK)
    wet = pad(world.water > 0, False)
    liquid = world.liquid_total() > 0
    surface = np.zeros((h, w), bool)
    moss = np.zeros((h, w), bool)
    damp = np.zeros((h, w), bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            sub = m[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
            damp |= wet[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
            if (dy, dx) != (0, 0):
                moss |= sub == M.MOSS
            if (dy == 0) != (dx == 0):
                # the world's border is no surface to cling to: pad with air there
                inside = np.zeros((h + 2, w + 2), bool)
                inside[1:-1, 1:-1] = True
                ok = inside[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
                surface |= ok & ((sub == M.ROCK) | (sub == M.DIRT))
    return (mat == M.AIR) & ~liquid & surface & damp & moss


def test_moss_grows_only_on_damp_rock_and_dirt_next_to_water(grid):
    w = grid("""
        ####%%%#######
        #m           #
        #~~~~~~~~    #
        ##############
    """, seed=4)
    for _ in range(4000):
        before = w.copy()
        grow_alone(w, 1)
        new = (w.mat == M.MOSS) & (before.mat != M.MOSS)
        assert not (new & ~may_grow(before)).any()  # every new moss cell met the rule
    grown = w.mat == M.MOSS
    # along the ceiling (rock and dirt) over the pool, and onto the floor beside it
    assert grown[1, 1:10].all() and grown[2, 9]
    assert not grown[1, 10:13].any() and not grown[2, 10:13].any()  # dry: no water near
    assert not grown[2, 1:9].any()  # the pool itself (moss grows in air only)
    assert not (w.mat[[0, 3]] == M.MOSS).any()


@settings(FAST, max_examples=150)
@given(st.integers(0, 2**32 - 1), st.integers(0, 10**6), st.integers(3, 10), st.integers(3, 9),
       st.lists(st.sampled_from([M.AIR, M.AIR, M.ROCK, M.DIRT, M.MOSS, M.WOOD]), min_size=90,
                max_size=90),
       st.lists(st.integers(0, 8), min_size=90, max_size=90))
def test_one_tick_grows_exactly_where_the_rule_and_the_roll_say(seed, tick, w, h, mats, water):
    world = World.empty(w, h, seed=seed)
    world.tick = tick
    world.mat[...] = np.array(mats[: w * h]).reshape(h, w)
    world.water[...] = np.where(world.solid, 0, np.array(water[: w * h]).reshape(h, w) // 3)
    allowed = may_grow(world)
    before = world.mat.copy()
    py = world.copy()
    grow_alone(world, 1)
    grow_alone(py, 1, engine="python")
    assert world.same_cells(py)
    from inprofundis_tui.core import hashing

    s32 = Simulator(world).seed32
    roll = np.array([[hashing.hash5(s32, tick, x, y, G.PURPOSE_GROW) & 1023 for x in range(w)]
                     for y in range(h)])
    want = np.where(allowed & (roll < G.GROW_CHANCE), M.MOSS, before)
    assert np.array_equal(world.mat, want)
    assert np.array_equal(world.water, py.water)


def test_growth_is_buffered_one_ring_a_tick():
    """With every roll succeeding, one tick grows exactly the cells next to the moss present at
    the start: moss grown this tick never seeds more in the same tick (any scan order)."""
    always = rebind(G.growth_tick, "growth_always", GROW_CHANCE=1024, hash_at=lambda *a: 0,
                    hash_key=lambda *a: 0)
    w = World.empty(9, 3)
    w.mat[2, :] = M.ROCK
    w.mat[1, 4] = M.MOSS
    w.water[0, :] = 1  # damp along the whole floor (the top row is within one cell of row 1)
    grown = np.zeros(w.width * w.height, np.int64)
    rows = RowSleep(w.height)  # all awake
    seen = rows.seen_for("growth")
    always(w.cells, 0, 0, grown, rows.wm, rows.wl, seen, rows.begin_pass(), rows.stats)
    assert (w.mat[1] == M.MOSS).nonzero()[0].tolist() == [3, 4, 5]
    always(w.cells, 0, 1, grown, rows.wm, rows.wl, seen, rows.begin_pass(), rows.stats)
    assert (w.mat[1] == M.MOSS).nonzero()[0].tolist() == [2, 3, 4, 5, 6]
    assert not (w.mat[0] == M.MOSS).any()  # row 0 holds water: moss grows in dry air only


def test_no_moss_never_runs_the_pass_and_grows_nothing(grid):
    w = grid("""
        #######
        #     #
        #~~~~~#
        #######
    """)
    sim = Simulator(w)
    assert "growth" not in [p.name for p in sim.active_passes()]
    before = w.copy()
    sim.force_pipeline = True
    sim.step(500)
    assert (w.mat == before.mat).all()


def test_moss_is_open_to_fluids(grid):
    w = grid("""
        ###
        #~#
        #m#
        #m#
        ###
    """)
    Simulator(w).step(2)
    assert w.water[3, 1] == 8 and (w.mat[2:4, 1] == M.MOSS).all()  # fell through the moss


def test_moss_burns(grid):
    w = grid("""
        #####
        #*mm#
        #####
    """, seed=9)
    sim = Simulator(w)
    lit = set()
    for _ in range(400):
        sim.step(1)
        lit |= {x for x in (2, 3) if w.mat[1, x] == M.FIRE}
        if not (w.mat[1, 2:4] == M.MOSS).any() and not (w.mat[1, 2:4] == M.FIRE).any():
            break
    assert lit == {2, 3} and (w.mat[1, 2:4] == M.AIR).all()  # caught in turn, burned away
