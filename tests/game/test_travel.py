"""Travel to the exit and auto-explore (paths over known, safe cells)."""

import numpy as np

from inprofundis_tui.game import travel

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
