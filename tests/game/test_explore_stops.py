"""Auto-explore stops for a danger it has not noticed yet, not for one it has: a boulder
resting by the corridor flickers in and out of sight as the explorer walks (rays at shallow
angles), and every time it came back into sight explore stopped again."""

import numpy as np

from inprofundis_tui.game import travel

from .helpers import level_game


def test_explore_stops_once_for_a_boulder_that_flickers_in_sight():
    g = level_game("niche")
    known = g.visible()
    assert "boulder" not in g.dangers()
    assert travel.explore(g, known) == "You stop exploring: boulder."  # noticed: stop
    assert "boulder" in g.dangers()
    msg = travel.explore(g, known)  # on: out of sight and back in sight is not new
    assert msg != "You stop exploring: boulder.", (msg, g.player.pos)
    assert g.player.x > 12 and g.alive


def test_travel_still_stops_for_a_boulder_first_seen_on_the_way():
    g = level_game("niche")
    known = np.ones((g.world.height, g.world.width), bool)
    assert travel.travel_to(g, (20, 1), known) == "You stop: boulder."
    assert travel.travel_to(g, (20, 1), known) == "You are at the exit." or g.player.pos == (20, 1)
