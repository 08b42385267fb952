"""The walker of ``generation.walkable`` against the game itself: every move it allows is one
``Game.act`` makes, landing exactly where the walker says, without harm, and leaving the player
where it stays (standing or clinging).  Generation guarantees caves with this walker and travel
plans with it, so a move it allows that the game refuses would break both.
"""

from __future__ import annotations

import numpy as np
import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.game.explorer import Game
from inprofundis_tui.game.player import MAX_HP
from inprofundis_tui.generation import walkable as wk
from inprofundis_tui.simulation.engine import Simulator

W, H = 14, 12


def random_world(rng: np.random.Generator) -> World:
    """Rock, dirt and wood walls with shafts and ledges, a little moss, sometimes water in
    one-cell pits (full, at rest: the cells over them are too wet to walk)."""
    solid = rng.random((H, W)) < rng.uniform(0.15, 0.45)
    for _ in range(int(rng.integers(0, 4))):  # shafts: deep drops to climb or hang over
        x = int(rng.integers(1, W - 1))
        y0 = int(rng.integers(1, H - 6))
        solid[y0 : y0 + int(rng.integers(5, H)), x] = False
    for _ in range(int(rng.integers(0, 4))):  # ledges
        y = int(rng.integers(2, H - 1))
        x0 = int(rng.integers(1, W - 3))
        solid[y, x0 : x0 + int(rng.integers(2, 6))] = True
    mat = np.where(solid, M.ROCK, M.AIR).astype(np.uint8)
    kinds = rng.random((H, W))
    mat[solid & (kinds < 0.2)] = M.DIRT
    mat[solid & (kinds > 0.9)] = M.WOOD
    mat[~solid & (kinds < 0.04)] = M.MOSS
    mat[0, :] = mat[-1, :] = mat[:, 0] = mat[:, -1] = M.ROCK
    water = np.zeros((H, W), np.uint8)
    for _ in range(int(rng.integers(0, 3))):
        x, y = int(rng.integers(1, W - 1)), int(rng.integers(1, H - 1))
        pit = mat[y, x] == M.AIR and all(M.SOLID[mat[yy, xx]] for xx, yy in
                                          ((x - 1, y), (x + 1, y), (x, y + 1)))
        if pit:
            mat[y, x] = M.AIR
            water[y, x] = M.CAPACITY
    return World(mat, water, np.zeros_like(mat), seed=1)


def walker_moves(world: World):
    """(position, action, where the walker says it ends) for every position the walker reaches
    from some floor cell."""
    open_ = wk.open_mask(world)
    safe = wk.dry_safe(world, open_)
    flags, land = wk.cell_flags(open_, safe)
    solid = ~open_.astype(bool)
    floor = (open_ != 0) & (safe != 0)
    floor[:-1] &= solid[1:]
    floor[-1] = False
    seen = set()
    for sy, sx in zip(*np.nonzero(floor)):
        dist = wk.walk_search(open_, safe, sx, sy, np.zeros_like(open_))[0]
        for y, x in zip(*np.nonzero(dist >= 0)):
            seen.add((int(x), int(y)))
    out = []
    for x, y in sorted(seen):
        for a in range(4):
            q = int(wk.walk_move(flags, land, x, y, a))
            if q >= 0:
                out.append(((x, y), wk.ACTIONS[a], (q % W, q // W)))
    return out


def game_at(world: World, pos) -> Game:
    w = world.copy()
    w.start, w.exit = pos, None
    g = Game(1, world=w, size=(W, H))
    x, y = pos
    # A walker position without floor is one the player clings to (it got there climbing).
    g.player.clinging = not bool(M.SOLID[g.world.mat[y + 1, x]])
    return g


@pytest.mark.parametrize("seed", range(40))
def test_every_walker_move_is_the_game_s_move(seed):
    rng = np.random.default_rng(seed)
    world = random_world(rng)
    assert Simulator(world.copy()).step(1)[0] == 0  # at rest: only the player moves
    moves = walker_moves(world)
    assert moves, "a world with nowhere to walk tests nothing"
    for i in rng.permutation(len(moves))[:60]:
        pos, action, end = moves[i]
        g = game_at(world, pos)
        assert g.act(action) == ""
        p = g.player
        assert (p.pos, p.hp, g.turn) == (end, MAX_HP, 1), (seed, pos, action)
        g.act("wait")  # it stays there: standing, or holding on
        assert (g.player.pos, g.player.hp) == (end, MAX_HP), (seed, pos, action, "wait")


def test_the_random_worlds_hold_every_kind_of_move():
    """The worlds above exercise climbing up and down, hanging over deep edges, steps, falls."""
    kinds = set()
    for seed in range(40):
        world = random_world(np.random.default_rng(seed))
        open_ = wk.open_mask(world)
        for (x, y), action, (ex, ey) in walker_moves(world):
            clinging = not M.SOLID[world.mat[ey + 1, ex]]
            if action == "up":
                kinds.add("climb up")
            elif action == "down":
                kinds.add("climb down" if clinging else "drop" if ey > y + 1 else "step down")
            elif ey < y:
                kinds.add("step up")
            elif clinging:
                kinds.add("hang over an edge")
            elif ey > y:
                kinds.add("fall")
            else:
                kinds.add("walk")
            assert open_[ey, ex]
    assert kinds == {"climb up", "climb down", "drop", "step down", "step up",
                     "hang over an edge", "fall", "walk"}


def test_a_fall_of_four_lands_in_its_own_turn_and_the_walker_falls_three(grid):
    """A 4-cell fall ends on the turn's last gravity pull; it lands that turn (rules 3), so the
    next action's drop is a new fall, not a fifth cell of the old one.  The walker still keeps
    its falls to MAX_FALL = 3, short enough to be over before the turn's last pull."""
    world = grid("""
        #####
        #@..#
        ##.##
        ##.##
        ##.##
        ##..#
        ###.#
        #####
    """)
    g = Game(1, world=world.copy(), size=(5, 8))
    g.act("right")  # 4 cells down the shaft: no harm, and landed
    assert (g.player.pos, g.player.hp, g.player.fall) == ((2, 5), MAX_HP, 0)
    g.act("right")  # one more cell down: a fall of 1
    assert g.player.pos == (3, 6) and g.player.hp == MAX_HP and g.player.cause != "fell"
    w = world.copy()
    open_ = wk.open_mask(w)
    flags, land = wk.cell_flags(open_, wk.dry_safe(w, open_))
    assert wk.walk_move(flags, land, 1, 1, wk.RIGHT) == -1  # the walker does not take it
    assert wk.MAX_FALL == 3 < wk.SAFE_FALL
