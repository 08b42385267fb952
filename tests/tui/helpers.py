"""Shared helpers for the app tests (deterministic app, waiting for the cave, screen text)."""

from __future__ import annotations

import asyncio
from pathlib import Path

from inprofundis_tui.core.levelfile import read_level
from inprofundis_tui.tui.app import InProfundisApp
from inprofundis_tui.tui.options import Options

ROOT = Path(__file__).resolve().parents[2]
LEVELS = ROOT / "levels"
DATA_LEVELS = Path(__file__).resolve().parent / "data" / "levels"


def demo_levels() -> list[Path]:
    return sorted(LEVELS.glob("*.txt"))


def cave_app(level: Path | str = DATA_LEVELS / "pond.txt", **kw) -> InProfundisApp:
    """A deterministic app straight on a level: paused, no clock thread, no wall-clock text."""
    world = read_level(level)
    opts = Options(world=world, level=str(level), title=Path(level).stem, start="play",
                   deterministic=True, **kw)
    return InProfundisApp(opts)


def title_app(**kw) -> InProfundisApp:
    return InProfundisApp(Options(start="title", deterministic=True, seed=42,
                                  levels_dir=DATA_LEVELS, **kw))


async def wait_cave(pilot, timeout: float = 60.0):
    """Wait until the cave screen has drawn its first frame (kernels load in a thread)."""
    from inprofundis_tui.tui.screens.cave import CaveScreen

    app = pilot.app
    loop = asyncio.get_running_loop()
    end = loop.time() + timeout
    while loop.time() < end:
        await pilot.pause()
        if isinstance(app.screen, CaveScreen) and (app.screen.map.frames or app.screen.has_class("-tiny")):
            await pilot.pause()
            return app.screen
        await asyncio.sleep(0.02)
    raise AssertionError(f"no cave screen after {timeout} s (screen: {app.screen!r})")


def screen_text(app) -> str:
    """Every character on the screen, row by row (what a terminal would show)."""
    strips = app.screen._compositor.render_strips()
    return "\n".join("".join(seg.text for seg in strip) for strip in strips)
