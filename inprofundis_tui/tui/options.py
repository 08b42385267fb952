"""How the app was asked to start (built by ``cli/play.py``, read by the app and screens)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

# No numba/engine import here: the loading screen must show before the JIT stack loads.
from inprofundis_tui.game.defaults import DEFAULT_RATE
DEFAULT_FPS = 30
#: Over SSH (``SSH_CONNECTION`` set) fewer frames: each frame costs bytes on a slow link.
SSH_FPS = 20
DEFAULT_CAVE = (160, 60)
#: Below this the app shows "terminal too small" instead of the map (it never crashes).
MIN_SIZE = (40, 12)
#: Narrower than this, the side panel collapses and the map takes the whole width.
PANEL_MIN_WIDTH = 72


@dataclass
class Options:
    level: str | None = None  # a level file to open (already validated by the CLI)
    world: object = None  # a World to open directly (tests, the CLI after reading LEVEL)
    title: str = ""  # name shown for the world
    seed: int | None = None  # seed of a generated cave (title screen default too)
    cave_size: tuple[int, int] = DEFAULT_CAVE
    glyphs: str = "unicode"
    rules: str | None = None  # None: the engine's default ruleset
    engine: str = "numba"
    rate: int = DEFAULT_RATE
    fps: int = DEFAULT_FPS
    #: The sandbox's simulation threads (SPEC 10, ``--threads``; None: every core).  A batch of
    #: several ticks of a big water-only world runs on them (any ruleset), same results.
    threads: int | None = None
    start: str = "title"  # "title" or "play"
    paused: bool = False  # start the simulation paused
    #: Tests and snapshots: no clock thread, start paused, no wall-clock numbers on screen.
    deterministic: bool = False
    levels_dir: Path | None = None
    save_dir: Path | None = None
    keymap: dict = field(default_factory=dict)
    #: What ``start="play"`` opens: the explorer "game" or the "sandbox".
    mode: str = "sandbox"
    record: str | None = None  # play --record FILE: where the game's recording goes
    win_depth: int | None = None  # None: the game's default deepest depth
    #: Real-time game: the world does not wait; a "wait" turn runs whenever no key came for
    #: a turn's worth of ticks at ``rate`` ticks per second (0: turn-based, the default).
    realtime: bool = False
    replay: dict | None = None  # a loaded recording to view (``replay FILE --view``)
    #: The game map's cosmetic effects (``tui/cosmetics.py``); None: on, except under
    #: ``deterministic`` (snapshots stay what they were; a test may still turn them on).
    cosmetics: bool | None = None

    @property
    def cosmetics_on(self) -> bool:
        return (not self.deterministic) if self.cosmetics is None else bool(self.cosmetics)


def default_glyphs(environ=None) -> str:
    """ascii on the Linux console (its font has no block elements), else unicode."""
    env = os.environ if environ is None else environ
    if env.get("INPROFUNDIS_GLYPHS") in ("unicode", "ascii"):
        return env["INPROFUNDIS_GLYPHS"]
    return "ascii" if env.get("TERM") == "linux" else "unicode"


def default_fps(environ=None) -> int:
    env = os.environ if environ is None else environ
    return SSH_FPS if env.get("SSH_CONNECTION") else DEFAULT_FPS


def levels_dir(explicit: Path | None = None) -> Path:
    """Where the demo levels are: $INPROFUNDIS_LEVELS, ./levels, or the checkout's levels/."""
    if explicit is not None:
        return Path(explicit)
    env = os.environ.get("INPROFUNDIS_LEVELS")
    if env:
        return Path(env)
    here = Path("levels")
    if here.is_dir():
        return here
    return Path(__file__).resolve().parents[2] / "levels"


def list_levels(folder: Path) -> list[tuple[Path, str]]:
    """(path, one-line description) of each ``*.txt`` level in ``folder``, sorted by name."""
    out = []
    try:
        paths = sorted(p for p in Path(folder).glob("*.txt") if p.is_file())
    except OSError:
        return out
    for p in paths:
        desc = ""
        try:
            with p.open(encoding="utf-8", errors="replace") as f:
                first = f.readline().strip()
            if first.startswith(";"):
                desc = first.lstrip("; ").strip()
        except OSError:
            pass
        out.append((p, desc))
    return out
