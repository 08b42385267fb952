"""Resting (Z) beside deep water (being wet is not something to recover from), and what > says
in a cave without an exit."""

from inprofundis_tui.game import explorer as E
from inprofundis_tui.game.player import MAX_BREATH, MAX_HP

from .helpers import level_game, play


def floating_game():
    g = play(level_game("pond"), ["right"])  # on the pond's surface, head dry
    p = g.player
    assert "wet" in p.effects and p.hp == MAX_HP and p.breath == MAX_BREATH
    return g


def test_rest_while_wet_and_well_is_a_short_rest():
    """'wet' is renewed every turn next to deep water, and rest counted it as something to
    recover from: one Z at a pond's edge ran 500 turns (10 x REST_MAX) instead of 50."""
    g = floating_game()
    t = g.turn
    g.act("rest")
    assert g.alive and g.turn - t == E.REST_MAX


def test_rest_while_wet_and_hurt_stops_when_healed():
    g = floating_game()
    g.player.hp = MAX_HP - 4
    t = g.turn
    g.act("rest")
    assert g.player.hp == MAX_HP and "wet" in g.player.effects
    assert g.log.entries[-1].text == "You feel rested."
    assert g.turn - t <= 4 * 5 + 5  # 1 health every 5 turns


def test_descend_in_a_cave_without_an_exit_says_so():
    """A level without '>': '>' said 'find the exit (>)', sending the player looking for
    something that is not there."""
    from inprofundis_tui.core.levelfile import parse_level

    g = E.Game(1, world=parse_level("#####\n#@  #\n#####\n"), name="closed")
    g.act("descend")
    assert g.turn == 0 and g.inputs == []
    assert g.log.entries[-1].text == "This cave has no exit."
    g = level_game("walk")
    g.act("descend")
    assert g.log.entries[-1].text == "There is no way down here: find the exit (>)."
