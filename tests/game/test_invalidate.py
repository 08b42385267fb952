"""The game reports only the cells it wrote (``Game._invalidate_cells``: the player's swap, a
dig, moss or fire taken, a pushed boulder) instead of the whole world, and the result stays
bit-identical to the simulator's always-awake oracle, turn by turn.

The level is water and rock only, so the engine takes its water-only path, the one whose
sleep lasts from one ``step`` to the next (the pipeline path wakes everything at each call).
A mutant game that reports nothing must diverge from the oracle: the check has teeth.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.game.explorer import Game

from .helpers import level_game

SCRIPT = (["wait"] * 8 + ["left"] * 3 + ["wait"] * 4 + ["left"] * 6 + ["wait"] * 6
          + ["right"] * 10 + ["up", "up", "up"] + ["right"] * 6 + ["wait"] * 5 + ["left"] * 8
          + ["dig_right", "dig_right"] + ["wait"] * 10 + ["rest"])


def _run(oracle: bool, report: bool = True):
    g = level_game("lakes", seed=3)
    assert [p.name for p in g.sim.active_passes()] == ["water"]  # the water-only path
    if oracle:
        g.sim.always_awake = True
    if not report:  # the mutant: writes the world and tells no one
        g._invalidate = lambda *a, **k: None
    states = []
    for a in SCRIPT:
        if g.over:
            break
        g.act(a)
        states.append((g.turn, g.state_hash()))
    return g, states


def test_rectangle_invalidation_matches_the_always_awake_oracle():
    rect, a = _run(oracle=False)
    awake, b = _run(oracle=True)
    assert len(a) == len(b) and a[-1][0] > 30  # a real walk: many turns
    assert a == b  # every turn's hash
    assert np.array_equal(rect.world.cells, awake.world.cells)


def test_a_game_that_reports_nothing_diverges():
    _, a = _run(oracle=False, report=False)
    _, b = _run(oracle=True)
    assert a != b


def test_the_rectangle_is_the_cells_written():
    g = level_game("lakes", seed=3)
    seen = []
    g.sim.invalidate = lambda *r: seen.append(r)
    x, y = g.player.pos
    g.act("right")
    assert seen[0] == (x, y, x + 2, y + 1)  # the swap of the player's two cells
    assert all((r[2] - r[0]) * (r[3] - r[1]) <= 2 for r in seen)
    assert isinstance(g, Game)
