"""Travel to the exit and auto-explore (paths over known, safe cells)."""

import numpy as np
import pytest

from inprofundis_tui.game import travel
from inprofundis_tui.game.explorer import Game
from inprofundis_tui.game.player import MAX_HP

from .helpers import level_game


def test_plan_to_the_exit_climbs_the_step():
    g = level_game("walk")
    plan = travel.plan_to(g, g.exit)
    assert plan and plan[-1][1] == g.exit
    assert [a for a, _ in plan] == ["right"] * 7


def test_travel_walks_there_with_the_plain_actions():
    g = level_game("walk")
    known = np.ones((g.world.height, g.world.width), bool)
    msg = travel.travel_to(g, g.exit, known)
    assert g.player.pos == g.exit and msg == "You are at the exit."
    assert g.inputs == ["right"] * 7  # a recording holds the plain moves


def test_no_path_through_lava_or_unknown():
    g = level_game("lava")
    assert travel.plan_to(g, g.exit) is None
    w = level_game("walk")
    known = np.zeros((w.world.height, w.world.width), bool)
    assert travel.plan_to(w, w.exit, known) is None


def test_no_path_through_deep_water():
    g = level_game("pond")
    assert travel.plan_to(g, g.exit) is None  # the exit is under water


def test_explore_reveals_the_cave():
    g = level_game("walk")
    known = g.visible()
    known[:, 5:] = False  # pretend only the left part was seen
    before = int(known.sum())
    travel.explore(g, known, max_steps=40)
    assert int(known.sum()) > before and g.player.x > 1


# ----------------------------------------------------------------------- generated caves
# Generation guarantees a walk from the start to the exit with the walker travel plans with
# (generation/walkable.py); these play that promise out through the game itself.


def walk_the_plan(g, plan):
    """Take a plan's actions one at a time through ``Game.act`` (the world ticking every
    turn, as in the UI); every step must land where the plan says, unharmed."""
    for i, (action, expected) in enumerate(plan):
        assert g.act(action) == ""
        assert (g.player.pos, g.player.hp, g.outcome) == (expected, MAX_HP, "alive"), \
            (g.depth, i, action)


@pytest.mark.needs_jit
@pytest.mark.parametrize("seed", range(1, 31))
def test_a_game_is_won_by_walking_to_the_exit_of_every_depth(seed):
    """Depths 1..5 of the game's default size, each cave made by game/depths.py (descending
    builds the next): travel finds the exit, walking its plan reaches it, '>' goes down."""
    g = Game(seed)
    for depth in range(1, g.win_depth + 1):
        assert g.depth == depth
        plan = travel.plan_to(g, g.exit)
        assert plan, f"no way to the exit at depth {depth}"
        walk_the_plan(g, plan)
        assert g.player.pos == g.exit
        g.act("descend")
    assert g.outcome == "won"


@pytest.mark.slow
@pytest.mark.parametrize("size, seeds", [((160, 60), range(31, 101)), ((320, 100), range(1, 9)),
                                         ((80, 24), range(1, 41))])
def test_sweep_more_games_are_won_by_walking(size, seeds):
    for seed in seeds:
        g = Game(seed, size=size)
        while g.alive:
            plan = travel.plan_to(g, g.exit)
            assert plan, (seed, size, g.depth)
            walk_the_plan(g, plan)
            g.act("descend")
        assert g.outcome == "won", (seed, size)


@pytest.mark.needs_jit
@pytest.mark.parametrize("seed", range(1, 7))
def test_travel_to_the_exit_as_the_ui_does(seed):
    """``travel_to`` (the UI's key) stops when something new and dangerous comes into sight;
    pressing it again goes on.  It gets there unharmed within a few presses."""
    g = Game(seed, depth=(seed - 1) % 5 + 1)
    known = np.ones((g.world.height, g.world.width), bool)
    presses = 0
    while g.player.pos != g.exit:
        presses += 1
        assert presses <= 20
        msg = travel.travel_to(g, g.exit, known)
        assert not msg.startswith("No safe way"), msg
    assert g.player.hp == MAX_HP and msg == "You are at the exit."


def test_travel_climbs_a_wall_without_stopping(grid):
    """Clinging to a wall on the way is not the "falling" danger that stops travel (the game
    counts a player without floor as falling, clinging or not)."""
    g = Game(1, world=grid("""
        #####
        #..>#
        #.###
        #.###
        #@###
        #####
    """), size=(5, 6))
    known = np.ones((6, 5), bool)
    # up twice (clinging), then onto the step from the wall, and along
    assert [a for a, _ in travel.plan_to(g, g.exit)] == ["up", "up", "right", "right"]
    assert travel.travel_to(g, g.exit, known) == "You are at the exit."
    assert g.inputs == ["up", "up", "right", "right"]


@pytest.mark.needs_jit
@pytest.mark.parametrize("seed", range(1, 7))
def test_explore_reveals_generated_caves_and_stops(seed):
    """Auto-explore keeps learning the cave (every plan goes where something unknown comes
    into sight) until nothing safe is left, and never harms the player."""
    g = Game(seed, depth=(seed - 1) % 5 + 1)
    known = g.visible()
    before = int(known.sum())
    for _press in range(40):
        turn = g.turn
        seen = int(known.sum())
        msg = travel.explore(g, known)
        assert g.alive and g.player.hp == MAX_HP
        if msg.startswith("Nothing left"):
            break
        if msg.startswith("You stop exploring: "):
            why = msg.removeprefix("You stop exploring: ").rstrip(".")
            if why not in ("you are hurt", "the way is deadly"):
                # it stopped on a danger coming into sight: what it names is there now
                assert set(why.split(", ")) <= travel._dangers(g), msg
        else:  # a press that walked learned something (no walking to and fro)
            assert int(known.sum()) > seen or g.turn == turn, msg
    else:
        pytest.fail("exploring never ended")
    assert int(known.sum()) > 3 * before
