"""The Life viewer (``inprofundis life PATTERN --watch``), driven by Pilot: keys, drawing, and
the CLI hook's summary and --out after quitting."""

from __future__ import annotations

import json

import numpy as np

from inprofundis_tui.core.lifefile import read_pattern
from inprofundis_tui.simulation.life import LifeBoard
from inprofundis_tui.tui.screens import life as view

from .helpers import ROOT

BLINKER = ROOT / "levels" / "life" / "blinker.cells"


def blinker_board() -> np.ndarray:
    board = np.zeros((6, 5), np.uint8)
    board[2, 1:4] = 1  # horizontal blinker in the middle
    return board


def lines_of(app) -> list[str]:
    v = app.view
    return [v.render_line(y).text for y in range(v.size.height)]


async def test_step_pause_speed_and_the_half_block_drawing():
    life = LifeBoard(blinker_board())
    app = view.LifeApp(life, name="blinker", paused=True)
    async with app.run_test(size=(20, 8)) as pilot:
        await pilot.pause()
        text = "\n".join(lines_of(app))
        assert "▀▀▀" in text or "▄▄▄" in text  # horizontal: three half blocks side by side
        await pilot.press("full_stop")
        assert life.tick == 1 and app.paused
        assert np.array_equal(life.board().T[2], [0, 1, 1, 1, 0, 0])  # vertical now
        text = "\n".join(lines_of(app))
        assert "▀▀▀" not in text and "▄▄▄" not in text and "█" in text
        assert "tick 1" in str(app.status.render()) and "population 3" in str(app.status.render())
        rate = app.rate
        await pilot.press("plus", "plus", "minus")
        assert app.rate == view.RATES[view.RATES.index(rate) + 1]
        await pilot.press("space")
        assert not app.paused
        await pilot.pause(0.3)  # the clock runs ticks while not paused
        assert life.tick > 1
        await pilot.press("space")
        t = life.tick
        await pilot.pause(0.2)
        assert life.tick == t and np.count_nonzero(life.board()) == 3


async def test_a_board_larger_than_the_view_is_centred_and_pans():
    board = np.zeros((100, 100), np.uint8)
    board[50, 50] = 1
    app = view.LifeApp(LifeBoard(board), paused=True)
    async with app.run_test(size=(20, 6)) as pilot:
        await pilot.pause()
        v = app.view
        ox, oy = v.ox, v.oy
        assert (ox, oy) == ((100 - 20) // 2, (100 - 10) // 2)
        await pilot.press("right", "shift+down")
        assert (v.ox, v.oy) == (ox + 1, oy + 10)
        for _ in range(20):
            await pilot.press("shift+left")
        assert v.ox == 0  # clamped to the board


def test_cli_watch_prints_the_summary_of_the_board_shown(cli, tmp_path, monkeypatch):
    def fake_run(self):  # stands in for the terminal: three ticks watched, then quit
        self.life.step(3)

    monkeypatch.setattr(view.LifeApp, "run", fake_run)
    out = tmp_path / "end.cells"
    rc, stdout, err = cli("life", BLINKER, "--watch", "--ticks", "2", "--out", out)
    assert rc == 0, err
    s = json.loads(stdout)
    assert s["ticks"] == 5
    expect = LifeBoard(np.pad(read_pattern(BLINKER), 16))
    expect.step(5)
    assert np.array_equal(read_pattern(out), expect.board())
