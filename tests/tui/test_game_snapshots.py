"""Snapshots of the game's screens (fixed sizes, deterministic mode: no clock, no dates).

Regenerate with ``--snapshot-update`` after a deliberate UI change, and look at the SVGs."""

import pytest

from .gamehelpers import game_app, wait_game


@pytest.fixture(autouse=True)
def data_home(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    return tmp_path


async def _game(pilot):
    await wait_game(pilot)


def test_game_screen(snap_compare):
    assert snap_compare(game_app("pond"), press=["l", "j"], terminal_size=(80, 24),
                        run_before=_game)


def test_game_screen_ascii(snap_compare):
    assert snap_compare(game_app("pond", glyphs="ascii"), press=["l", "j"],
                        terminal_size=(80, 24), run_before=_game)


def test_game_screen_no_color(snap_compare, monkeypatch):
    monkeypatch.setenv("NO_COLOR", "1")
    assert snap_compare(game_app("pond"), press=["l", "j"], terminal_size=(80, 24),
                        run_before=_game)


def test_game_screen_large(snap_compare):
    assert snap_compare(game_app("walk"), press=["l", "l"], terminal_size=(120, 40),
                        run_before=_game)


MODES = {"unicode": {}, "ascii": {"glyphs": "ascii"}, "no_color": {}}


def _mode(monkeypatch, mode):
    if mode == "no_color":
        monkeypatch.setenv("NO_COLOR", "1")
    return MODES[mode]


@pytest.mark.parametrize("mode", list(MODES))
def test_game_help(snap_compare, monkeypatch, mode):
    kw = _mode(monkeypatch, mode)
    assert snap_compare(game_app("walk", **kw), press=["question_mark"], terminal_size=(80, 24),
                        run_before=_game)


@pytest.mark.parametrize("mode", list(MODES))
def test_death_screen(snap_compare, monkeypatch, mode):
    kw = _mode(monkeypatch, mode)
    keys = ["l", "j", "j"] + ["full_stop"] * 20
    assert snap_compare(game_app("pond", **kw), press=keys, terminal_size=(80, 24),
                        run_before=_game)


@pytest.mark.parametrize("mode", list(MODES))
def test_high_scores(snap_compare, monkeypatch, mode):
    from inprofundis_tui.game import userdata
    from inprofundis_tui.game.scores import add_score

    from inprofundis_tui.core.levelfile import read_level
    from inprofundis_tui.game.explorer import Game

    from .gamehelpers import GAME_LEVELS

    g = Game(1, world=read_level(GAME_LEVELS / "pond.txt"), name="pond")
    for a in ["right", "down", "down"] + ["wait"] * 30:
        g.act(a)
    add_score(userdata.scores_path(), g, date="2026-01-02 03:04:05")
    w = Game(7, world=read_level(GAME_LEVELS / "walk.txt"), name="walk")
    for a in ["right"] * 7:
        w.act(a)
    w.outcome = "quit"
    add_score(userdata.scores_path(), w, date="2026-01-03 03:04:05")
    from .helpers import title_app

    kw = _mode(monkeypatch, mode)
    assert snap_compare(title_app(**kw), press=["S"], terminal_size=(80, 24))
