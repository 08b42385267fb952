"""The first cave generated from the process's start (``worldsource.start_warmup(job)``,
called by ``cli/play.py``): the app claims it once; ready within the grace, the game screen
is the first screen; slower, the loading screen shows the same work's progress, then the game.
"""

from __future__ import annotations

import asyncio
import threading
import time

import pytest

from inprofundis_tui.core.levelfile import read_level
from inprofundis_tui.game import worldsource as ws
from inprofundis_tui.tui.app import InProfundisApp
from inprofundis_tui.tui.options import Options

from .gamehelpers import GAME_LEVELS


@pytest.fixture
def fresh(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))
    monkeypatch.setattr(ws, "_warm", None)
    monkeypatch.setattr(ws, "_prefetch", None)
    monkeypatch.setattr(ws, "_ui_ready", threading.Event())


def _slow_generate(delay: float):
    def gen(job, report, compiles=False):
        report("generate", None, "Generating (slowly, for the test)...")
        time.sleep(delay)
        return read_level(GAME_LEVELS / "walk.txt")
    return gen


async def _screens(app, until: float = 20.0):
    """Names of the screens on top, in the order they appeared, until the game screen."""
    seen = []
    end = time.monotonic() + until
    async with app.run_test(size=(80, 24)) as pilot:
        while time.monotonic() < end:
            await pilot.pause()
            name = type(app.screen).__name__
            if not seen or seen[-1] != name:
                seen.append(name)
            if name == "GameScreen" and app.screen.map.frames:
                return seen, app.screen.game
            await asyncio.sleep(0.01)
    raise AssertionError(f"no game screen: {seen}")


def _app(seed: int = 4) -> InProfundisApp:
    return InProfundisApp(Options(start="play", mode="game", seed=seed, cave_size=(80, 24)))


def test_a_world_ready_in_time_opens_the_game_first(fresh, monkeypatch):
    monkeypatch.setattr(ws, "_generate", _slow_generate(0.0))
    ws.start_warmup(ws.Job(seed=4, size=(80, 24)))
    seen, game = asyncio.run(_screens(_app()))
    assert "LoadingScreen" not in seen and seen[-1] == "GameScreen"
    assert game.world.width == 10  # the prefetched world (walk.txt), not a new cave
    assert ws.claim_prefetch(ws.Job(seed=4, size=(80, 24))) is None  # claimed once only


def test_a_slow_world_shows_the_loading_screen_then_the_game(fresh, monkeypatch):
    monkeypatch.setattr(ws, "_generate", _slow_generate(1.5))
    ws.start_warmup(ws.Job(seed=4, size=(80, 24)))
    seen, game = asyncio.run(_screens(_app()))
    assert seen[-2:] == ["LoadingScreen", "GameScreen"]
    assert game.world.width == 10


def test_another_job_is_not_given_the_prefetched_world(fresh, monkeypatch):
    monkeypatch.setattr(ws, "_generate", _slow_generate(0.0))
    ws.start_warmup(ws.Job(seed=4, size=(80, 24)))
    assert ws.claim_prefetch(ws.Job(seed=5, size=(80, 24))) is None
    assert ws.claim_prefetch(ws.Job(seed=4, size=(81, 24))) is None
    assert ws.claim_prefetch(ws.Job(seed=4, size=(80, 24))) is not None
