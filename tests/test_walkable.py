"""The walker (generation/walkable.py) and the wood that makes a cave walkable
(generation/ladders.py).  Whether the walker's moves are the game's: tests/game/."""

from __future__ import annotations

import numpy as np
import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.generation import ladders
from inprofundis_tui.generation import walkable as wk
from inprofundis_tui.generation.settle import make_cave
from inprofundis_tui.simulation.engine import Simulator


def moves(world, x, y) -> dict:
    """{action: (x, y) it ends at} for the walker at (x, y) (refused moves left out)."""
    open_ = wk.open_mask(world)
    flags, land = wk.cell_flags(open_, wk.dry_safe(world, open_))
    out = {}
    for a, name in enumerate(wk.ACTIONS):
        q = int(wk.walk_move(flags, land, x, y, a))
        if q >= 0:
            out[name] = (q % world.width, q // world.width)
    return out


def test_walk_and_climb_a_one_cell_step(grid):
    w = grid("""
        #####
        #...#
        #@#.#
        #####
    """)
    assert moves(w, 1, 2) == {"up": (1, 1), "right": (2, 1)}  # the step, and up its side


def test_climbing_needs_a_wall(grid):
    w = grid("""
        #######
        #.....#
        #.....#
        #..@..#
        #######
    """)
    assert set(moves(w, 3, 3)) == {"left", "right"}  # nothing to hold on to up there
    shaft = grid("""
        ###
        #.#
        #.#
        #@#
        ###
    """)
    assert moves(shaft, 1, 3) == {"up": (1, 2)}
    assert moves(shaft, 1, 2) == {"up": (1, 1), "down": (1, 3)}  # clinging: up or down


def test_hang_over_a_deep_edge_and_climb_down_the_face(grid):
    w = grid("""
        #####
        #@..#
        ##..#
        ##..#
        ##..#
        ##..#
        ##..#
        #####
    """)
    assert moves(w, 1, 1)["right"] == (2, 1)  # a drop of 5: holds on to the edge
    assert moves(w, 2, 1)["down"] == (2, 2)  # the rock under the ledge is a wall beside


def test_falls_last_at_most_max_fall_cells(grid):
    w = grid("""
        ######
        #@...#
        ##.#.#
        ##.#.#
        ##.#.#
        ####.#
        ######
    """)
    assert moves(w, 1, 1)["right"] == (2, 4)  # 3 cells down
    assert "right" not in moves(w, 3, 1)  # 4 cells down: refused (see MAX_FALL)
    assert wk.MAX_FALL == 3


def test_no_walking_where_the_player_would_swim_or_burn(grid):
    wet = grid("""
        #####
        #@..#
        ##~##
        #####
    """)
    assert moves(wet, 1, 1) == {}  # over deep water it would float
    hot = grid("""
        ######
        #@..L#
        ######
    """)
    assert moves(hot, 1, 1) == {"right": (2, 1)}  # (3, 1) is beside the lava


# ----------------------------------------------------------------------- ladders
CHASM = """
    ##############
    #@...........#
    ###..........#
    #............#
    #............#
    #............#
    #............#
    #...........>#
    ##############
"""


def test_wood_makes_a_chasm_walkable(grid):
    world = grid(CHASM)
    assert not wk.has_walk(world)  # down the face, then a 4-cell fall: too far
    before = world.copy()
    settled = world.copy()
    added = ladders.repair(world, settled)
    assert added and added == int((world.mat == M.WOOD).sum())
    assert wk.has_walk(world) and wk.has_walk(settled)
    assert (world.mat == settled.mat).all()
    wood = world.mat == M.WOOD
    assert (before.mat[wood] == M.AIR).all() and (before.water[wood] == 0).all()
    route = wk.route_cells(world)
    assert not (route & wood).any()


def test_no_wood_where_it_cannot_help(grid):
    world = grid("""
        ##########
        #@......>#
        ##~~~~~~##
        ##########
    """)
    assert ladders.repair(world, world.copy()) is None  # no room to bridge the pool


def test_water_under_new_wood_is_moved_aside_unit_for_unit(grid):
    world = grid("""
        #####
        #...#
        #.5.#
        #####
    """)
    total = world.total_water()
    free = np.ones((4, 5), np.uint8)
    assert ladders._place(world, world.copy(), [(2, 2)], free) == 1
    assert world.mat[2, 2] == M.WOOD and world.water[2, 2] == 0
    assert world.total_water() == total
    world.validate()


@pytest.mark.parametrize("seed", range(6))
def test_generated_caves_add_wood_only_to_make_the_walk(seed):
    """The wood ladders adds is counted in meta, and the cave is at rest with it."""
    world = make_cave(seed, 120, 40, depth=1 + seed % 5)
    assert wk.has_walk(world)
    assert world.meta["ladder_wood"] >= 0
    assert Simulator(world.copy()).step(1)[0] == 0


@pytest.mark.slow
@pytest.mark.parametrize("depth", range(1, 9))
def test_sweep_many_caves_are_walkable_and_at_rest(depth):
    for seed in range(60):
        world = make_cave(seed, 160, 60, depth)
        assert wk.has_walk(world), (seed, depth)
        assert Simulator(world.copy()).step(1)[0] == 0, (seed, depth)


@pytest.mark.slow
@pytest.mark.parametrize("size", [(512, 256), (1024, 512), (333, 97)])
def test_sweep_big_caves_are_walkable(size):
    for seed in range(3):
        world = make_cave(seed, *size, depth=1 + seed * 2)
        assert wk.has_walk(world), (seed, size)
        assert Simulator(world.copy()).step(1)[0] == 0
