"""Recordings (SPEC 9): the inputs of a game, its seed, the game version, and hashes.

A recording is one versioned JSON document, written atomically::

    {"format": "inprofundis-recording", "version": 1, "game_version": "0.1.0",
     "rules_version": 1, "seed": 42, "size": [160, 60], "win_depth": 5, "rules": null,
     "level": null | {"name": ..., "text": <the first depth's level file>},
     "inputs": ["right", "wait", ...],
     "hashes": ["<state hash after input 1>", ...],       # one per input: desync turn exact
     "turns": [<turn after input 1>, ...],
     "final": {"turns": ..., "outcome": ..., "depth": ..., "score": ..., "hash": ...}}

``replay`` rebuilds the game from the seed (or the embedded level) and feeds the inputs; the
first input after which the state hash differs names the turn of the desync.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

from inprofundis_tui import __version__
from inprofundis_tui.game.explorer import ACTIONS, RULES_VERSION, Game

FORMAT = "inprofundis-recording"
VERSION = 1


class RecordingError(ValueError):
    """A recording that cannot be replayed (one line, shown as ``error: PATH: what``)."""


class Recorder:
    """Wraps a Game: every ``act`` also records the state hash and turn after it."""

    def __init__(self, game: Game):
        self.game = game
        self.hashes: list[str] = []
        self.turns: list[int] = []
        self._seen = len(game.inputs)

    def act(self, action: str) -> str:
        g = self.game
        q = g.act(action)
        self.sync()
        return q

    def sync(self) -> None:
        """Record a hash for every input the game took since the last call."""
        g = self.game
        while self._seen < len(g.inputs):
            self._seen += 1
            # Inputs appended by one act() share the state after it (one act, one input).
            self.hashes.append(g.state_hash())
            self.turns.append(g.turn)

    def document(self) -> dict:
        g = self.game
        self.sync()
        level = None if g.level_text is None else {"name": g.name, "text": g.level_text}
        return {
            "format": FORMAT, "version": VERSION, "game_version": __version__,
            "rules_version": RULES_VERSION, "seed": g.seed, "size": list(g.size),
            "win_depth": g.win_depth, "rules": g.rules, "level": level,
            "inputs": list(g.inputs), "hashes": list(self.hashes), "turns": list(self.turns),
            "final": g.summary(),
        }

    def write(self, path) -> None:
        from inprofundis_tui.core.levelfile import atomic_write_text

        atomic_write_text(path, json.dumps(self.document(), separators=(",", ":")) + "\n")


@dataclass
class ReplayResult:
    summary: dict
    desync_turn: int | None  # the turn after the first input whose hash differs (None: none)
    recorded_hash: str


def load(path) -> dict:
    """Read and check a recording; RecordingError with one line on any problem."""
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except FileNotFoundError:
        raise RecordingError("no such file") from None
    except IsADirectoryError:
        raise RecordingError("is a directory, not a recording") from None
    except OSError as e:
        raise RecordingError(f"cannot read: {e.strerror or e}") from None
    try:
        doc = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise RecordingError("bytes are not valid UTF-8") from None
    except json.JSONDecodeError as e:
        raise RecordingError(f"not JSON: line {e.lineno} column {e.colno}: {e.msg}") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise RecordingError("not an inprofundis recording")
    if doc.get("version") != VERSION:
        raise RecordingError(f"recording format version {doc.get('version')!r}; "
                             f"this build reads version {VERSION}")
    if doc.get("rules_version") != RULES_VERSION:
        raise RecordingError(f"recorded with game rules version {doc.get('rules_version')!r} "
                             f"(game {doc.get('game_version')}); this build has rules "
                             f"version {RULES_VERSION} (game {__version__})")
    _check(doc)
    return doc


def _check(doc: dict) -> None:
    def need(key, kind):
        if not isinstance(doc.get(key), kind) or isinstance(doc.get(key), bool) and kind is int:
            raise RecordingError(f"field {key!r} is missing or not {kind.__name__}")

    need("seed", int)
    need("win_depth", int)
    need("inputs", list)
    need("hashes", list)
    need("turns", list)
    need("final", dict)
    if doc["seed"] < 0:
        raise RecordingError("field 'seed' is negative")
    size = doc.get("size")
    if not (isinstance(size, list) and len(size) == 2 and all(isinstance(v, int) for v in size)):
        raise RecordingError("field 'size' must be [width, height]")
    bad = [a for a in doc["inputs"] if a not in ACTIONS]
    if bad:
        raise RecordingError(f"unknown input {str(bad[0])[:30]!r}")
    if len(doc["hashes"]) != len(doc["inputs"]) or len(doc["turns"]) != len(doc["inputs"]):
        raise RecordingError("hashes/turns do not match the inputs")
    level = doc.get("level")
    if level is not None and not (isinstance(level, dict) and isinstance(level.get("text"), str)):
        raise RecordingError("field 'level' must be null or {name, text}")
    if not isinstance(doc["final"].get("hash"), str):
        raise RecordingError("field 'final' has no hash")


def game_of(doc: dict, engine: str = "numba") -> Game:
    """The game a recording starts from (its first depth rebuilt)."""
    world = None
    name = ""
    if doc.get("level") is not None:
        from inprofundis_tui.core.levelfile import LevelError, parse_level

        name = str(doc["level"].get("name", ""))
        try:
            world = parse_level(doc["level"]["text"], "<recorded level>")
        except LevelError as e:
            raise RecordingError(f"embedded level: {e}") from None
    try:
        return Game(doc["seed"], world=world, size=tuple(doc["size"]), win_depth=doc["win_depth"],
                    rules=doc.get("rules"), engine=engine, name=name)
    except ValueError as e:  # sizes or rules generation refuses
        raise RecordingError(str(e)) from None


def replay(doc: dict, engine: str = "numba") -> ReplayResult:
    g = game_of(doc, engine)
    desync = None
    for i, action in enumerate(doc["inputs"]):
        g.act(action)
        if desync is None and g.state_hash() != doc["hashes"][i]:
            desync = g.turn
    summary = g.summary()
    if desync is None and summary["hash"] != doc["final"]["hash"]:
        desync = g.turn
    return ReplayResult(summary, desync, doc["final"]["hash"])
