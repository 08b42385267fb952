"""Helpers for the game screen tests: a deterministic app on a hand-made game level."""

from __future__ import annotations

import asyncio
from pathlib import Path

from inprofundis_tui.core.levelfile import read_level
from inprofundis_tui.tui.app import InProfundisApp
from inprofundis_tui.tui.options import Options

GAME_LEVELS = Path(__file__).resolve().parents[1] / "game" / "data"


def game_app(name: str = "walk", seed: int = 1, **kw) -> InProfundisApp:
    level = GAME_LEVELS / f"{name}.txt"
    opts = Options(world=read_level(level), level=str(level), title=name, start="play",
                   mode="game", seed=seed, deterministic=True, **kw)
    return InProfundisApp(opts)


async def wait_game(pilot, timeout: float = 60.0):
    from inprofundis_tui.tui.screens.game import GameScreen

    app = pilot.app
    loop = asyncio.get_running_loop()
    end = loop.time() + timeout
    while loop.time() < end:
        await pilot.pause()
        screen = app.screen
        maps = screen.query("#map") if isinstance(screen, GameScreen) else []
        if maps and (maps.first().frames or screen.has_class("-tiny")):
            await pilot.pause()
            return screen
        await asyncio.sleep(0.02)
    raise AssertionError(f"no game screen after {timeout} s (screen: {app.screen!r})")
