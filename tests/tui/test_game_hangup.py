"""The terminal going away mid-game (SIGHUP) saves the game, as NetHack and DCSS do: closing
the window or losing the SSH link used to lose the game, neither saved nor scored."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest

from inprofundis_tui.game import userdata

from .gamehelpers import game_app, wait_game


@pytest.fixture(autouse=True)
def data_home(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    return tmp_path / "data" / "inprofundis"


async def test_hang_up_saves_the_game_and_its_recording(tmp_path):
    from inprofundis_tui.game.saves import read_save

    rec = tmp_path / "r.json"
    app = game_app("walk", record=str(rec))
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("l", "l")
        h = gs.game.state_hash()
        app.hang_up()
        await pilot.pause()
    assert read_save(userdata.save_path()).state_hash() == h
    assert json.loads(rec.read_text())["final"]["outcome"] == "alive"


async def test_hang_up_never_replaces_another_games_save():
    from inprofundis_tui.core.levelfile import read_level
    from inprofundis_tui.game.explorer import Game
    from inprofundis_tui.game.saves import write_save

    from .gamehelpers import GAME_LEVELS

    path = userdata.save_path()
    write_save(Game(9, world=read_level(GAME_LEVELS / "walk.txt")), path)
    before = path.read_bytes()
    app = game_app("walk")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("l")
        assert gs.hang_up() is False
        app.hang_up()
        await pilot.pause()
    assert path.read_bytes() == before


def test_closing_the_terminal_saves_the_game(tmp_path):
    """In tmux: a few turns, then the tmux server is killed (the pane's processes get
    SIGHUP, as when a terminal window is closed): the save is there and continues."""
    from .test_terminal import _game_cmd, ensure_tool, run_in_tmux

    tmux = ensure_tool("tmux", "tmux")
    cmd, rec, data = _game_cmd(tmp_path)
    t = run_in_tmux(tmux, cmd)
    try:
        t.wait_for("turn 0")
        for turn, key in enumerate(("l", "l"), start=1):
            t("send-keys", "-t", "t", key)
            t.wait_for(f"turn {turn} ")
    finally:
        t("kill-server", check=False)
    save = data / "inprofundis" / "save.inprofundis"
    end = time.monotonic() + 20
    while time.monotonic() < end and not (save.exists() and rec.exists()):
        time.sleep(0.1)
    assert save.exists() and rec.exists()
    r = subprocess.run([sys.executable, "-c",
                        "import sys; from inprofundis_tui.game.saves import read_save; "
                        "print(read_save(sys.argv[1]).turn)", str(save)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "2", r.stderr
