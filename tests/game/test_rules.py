"""The explorer's rules, headless, on hand-made levels (tests/game/data/)."""

import numpy as np
import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.game import explorer as E
from inprofundis_tui.game.messages import MessageLog
from inprofundis_tui.game.player import MAX_HP

from .helpers import level_game, play


def fluid_totals(world):
    return world.units()


def test_the_player_is_a_cell_of_the_world():
    g = level_game("walk")
    x, y = g.player.pos
    assert g.world.mat[y, x] == M.PLAYER
    assert (g.world.mat == M.PLAYER).sum() == 1


def test_walk_climb_a_step_and_dig():
    g = level_game("walk")
    assert g.player.pos == (1, 2)
    play(g, ["right"])
    assert g.player.pos == (2, 2) and g.turn == 1
    play(g, ["right"])  # rock at (3, 2) is a one-cell step: climbed
    assert g.player.pos == (3, 1)
    play(g, ["right"])  # off the step: falls back to the floor within the turn
    assert g.player.pos == (4, 2)
    play(g, ["right", "dig_right"])
    assert g.world.mat[2, 6] == M.AIR and g.player.inventory["dirt"] == 1
    play(g, ["right", "right"])
    assert g.player.pos == (7, 2)
    assert (g.world.mat == M.PLAYER).sum() == 1


def test_rock_is_never_dug_and_a_bump_takes_no_turn():
    g = level_game("walk")
    play(g, ["left", "dig_left", "dig_down"])
    assert g.turn == 0 and g.world.mat[2, 0] == M.ROCK and g.world.mat[3, 1] == M.ROCK
    assert "cannot dig the rock" in g.log.entries[-1].text


def test_a_long_fall_hurts():
    g = level_game("drop")
    play(g, ["right", "right"])  # holding on to the ledge's edge (a deep drop below)
    assert g.player.pos == (3, 1) and g.player.clinging
    play(g, ["right"] + ["wait"] * 4)  # out of reach of the edge: a fall of 10 cells
    assert g.player.pos == (4, 11)
    dmg = 2 * (10 - E.SAFE_FALL)
    assert any(m.text == f"You land hard after falling 10 cells (-{dmg})." for m in g.log.entries)
    assert g.player.hp <= MAX_HP - dmg + 1 and g.player.cause == "fell"  # +1: healing on turn 5


def test_swim_down_and_drown_with_mass_kept():
    g = level_game("pond")
    water = g.world.total_water()
    play(g, ["right"])  # floats on the surface
    assert g.player.pos == (2, 1) and g.swimming() and not g.submerged()
    play(g, ["down", "down"])
    assert g.player.pos == (2, 3) and g.submerged()
    play(g, ["right", "up", "down"])  # swims sideways, up and down
    assert g.player.pos == (3, 3)
    assert g.world.total_water() == water  # the player displaces water, never destroys it
    while g.alive and g.turn < 100:
        g.act("wait")
    assert g.outcome == "dead: drowned"
    assert g.world.total_water() == water


def test_breath_recovers_in_air():
    g = level_game("pond")
    play(g, ["right", "down", "down", "wait", "wait"])
    low = g.player.breath
    play(g, ["up", "up", "wait"])
    assert not g.submerged() and g.player.breath > low


def test_lava_asks_first_then_burns():
    g = level_game("lava")
    play(g, ["right"])
    q = g.act("right")
    assert q.startswith("Really step into the lava") and g.player.pos == (2, 1)
    assert g.inputs == ["right"]  # the question is not an input
    g.act("right!")
    assert g.outcome == "dead: burned"


def test_fire_sets_the_player_burning():
    g = level_game("fire")
    play(g, ["right", "right!"])
    assert "burning" in g.player.effects or g.player.hp < MAX_HP
    play(g, ["wait", "wait"])
    assert g.player.hp < MAX_HP and g.player.cause == "burned"


def test_gas_chokes():
    g = level_game("gas")
    while g.alive and g.turn < 100:
        g.act("wait")
    assert g.outcome == "dead: choked"


def test_a_real_falling_boulder_strikes_the_player():
    """The granular pass reports the cell a falling boulder lands on: here, the player."""
    g = level_game("boulder_drop")
    g.act("wait")
    assert g.player.hp == MAX_HP - E.CRUSH_DAMAGE[M.BOULDER]
    assert g.log.entries[-1].text == f"A falling boulder strikes you (-{E.CRUSH_DAMAGE[M.BOULDER]})."
    x, y = g.player.pos
    assert g.world.mat[y - 1, x] == M.BOULDER  # it rests on the player


def test_repeated_hits_crush(monkeypatch):
    """Hits at the player's cell (as the granular pass reports them) until dead."""
    g = level_game("boulder")
    px, py = g.player.pos
    real = g.sim.step

    def step(n=1):
        out = real(n)
        g.sim.hits = [(px, py, M.PLAYER)]
        return out

    monkeypatch.setattr(g.sim, "step", step)
    while g.alive and g.turn < 10:
        g.act("wait")
    assert g.outcome == "dead: crushed"


def test_descend_to_a_new_generated_cave():
    g = level_game("walk")
    play(g, ["right"] * 7)
    assert g.player.pos == g.exit
    g.act("descend")
    assert g.depth == 2 and g.world.width == 80 and g.world.height == 24
    assert (g.world.mat == M.PLAYER).sum() == 1
    g2 = level_game("walk")
    play(g2, ["right"] * 7 + ["descend"])
    assert g2.state_hash() == g.state_hash()  # the same seed and inputs: the same depth 2


def test_descend_off_the_exit_is_refused():
    g = level_game("walk")
    g.act("descend")
    assert g.depth == 1 and g.turn == 0 and g.inputs == []


def test_win_at_the_deepest_depth():
    g = level_game("walk", win_depth=1)
    play(g, ["right"] * 7 + ["descend"])
    assert g.outcome == "won" and g.score > 0


def test_same_seed_and_inputs_same_game_and_fluids_exact():
    acts = ["right", "down", "down", "left", "wait", "rest", "up", "up"]
    a = play(level_game("pond"), acts)
    b = play(level_game("pond"), acts)
    assert a.state_hash() == b.state_hash() and a.turn == b.turn
    c = play(level_game("pond", seed=2), acts)
    assert fluid_totals(c.world) == fluid_totals(a.world)


def test_rest_stops_on_a_new_danger():
    g = level_game("pond")
    play(g, ["right", "down", "down"])
    g.act("rest")
    assert any("stop resting" in m.text for m in g.log.entries)
    assert g.alive


def test_generated_game_starts_on_the_cave_start():
    g = E.Game(7, size=(80, 24))
    assert g.world.mat[g.player.y, g.player.x] == M.PLAYER
    assert g.treasure and all(g.world.mat[y, x] == M.AIR for x, y in g.treasure)


def test_messages_collapse():
    log = MessageLog()
    for _ in range(3):
        log.add("You are drowning!", 1)
    log.add("other", 2)
    assert log.last(2) == ["You are drowning! x3", "other"]


def test_unknown_action():
    with pytest.raises(E.GameError):
        level_game("walk").act("fly")


def test_swap_keeps_every_fluid_unit():
    g = level_game("pond")
    before = g.world.units()
    for a in ["right", "down", "down", "right", "right", "down", "left", "up"]:
        g.act(a)
        assert g.world.units() == before
        assert not np.any(g.world.water[g.world.mat == M.PLAYER])


def test_sight_is_limited_and_glowing_lava_shows_from_afar():
    from inprofundis_tui.core.levelfile import parse_level
    from inprofundis_tui.game.sight import visible_cells

    row = "#@" + " " * 8 + "L" + " " * 8 + "#"
    w = parse_level("#" * 20 + "\n" + row + "\n" + "#" * 20 + "\n")
    seen = visible_cells(w, 1, 1, 5)
    assert seen[1, 2] and seen[1, 6] and not seen[1, 7]  # the dark beyond a light of 5
    assert seen[1, 10] and seen[1, 9] and seen[1, 11]  # lava glows, and lights its neighbours
    assert not seen[1, 12] and not seen[1, 8]
    w.cells[1 + 2, 1, 10] = 0  # no lava: nothing glows, nothing seen there
    assert not visible_cells(w, 1, 1, 5)[1, 10]


def test_climb_up_and_down_a_shaft_wall():
    """The fall shaft, climbed: down the wall without a fall, then back up."""
    g = level_game("fall")
    play(g, ["right"])  # over the deep edge of the shaft: holding on, no fall
    assert g.player.pos == (2, 1) and g.player.clinging
    play(g, ["wait", "wait"])
    assert g.player.pos == (2, 1)  # holding on
    play(g, ["down"] * 9)
    assert g.player.pos == (2, 10) and g.player.hp == MAX_HP and g.player.cause == ""
    play(g, ["up"] * 3)
    assert g.player.pos == (2, 7)
    play(g, ["down"] * 4 + ["right"])  # off the wall at the bottom
    assert g.player.pos == (3, 11) and not g.player.clinging


def test_no_climbing_in_open_air():
    g = level_game("drop")
    play(g, ["right", "right", "right", "wait", "wait", "wait", "wait"])
    assert g.player.pos == (4, 11)
    play(g, ["right"])  # (5, 11): open all around, nothing to hold
    g.act("up")
    assert g.player.pos == (5, 11) and "nothing to hold on to" in g.log.entries[-1].text