"""Saved games: one zip holding a JSON header, the game state (JSON) and the world (npz).

Never pickle: the state is JSON, the world is ``core.npzfile`` arrays (``allow_pickle=False``).
The header names the format version and the game version and carries the sha256 of the two
other members; a save of another format version, or whose checksums do not match, is refused
with one clear line (``SaveError``).  Written atomically (a temporary file in the same
folder, fsync, rename): a save killed mid-write leaves the previous save as it was.
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import io
import json
import zipfile

import numpy as np

from inprofundis_tui import __version__
from inprofundis_tui.core.levelfile import LevelError, atomic_write_bytes
from inprofundis_tui.core.npzfile import npz_bytes
from inprofundis_tui.game.explorer import RULES_VERSION, Game
from inprofundis_tui.game.messages import MessageLog
from inprofundis_tui.game.player import Player

FORMAT = "inprofundis-save"
VERSION = 1


class SaveError(ValueError):
    """A save that cannot be loaded; ``str()`` is one line."""


def game_state(game: Game, known=None) -> dict:
    """The state as JSON; ``known`` (bool (H, W), the cells the explorer has seen on this
    depth: travel's map and the screen's memory) is kept too when given."""
    out = {
        "seed": game.seed, "size": list(game.size), "depth": game.depth, "turn": game.turn,
        "score": game.score, "outcome": game.outcome, "win_depth": game.win_depth,
        "rules": game.rules, "name": game.name, "level_text": game.level_text,
        "player": game.player.to_json(),
        "treasure": sorted([x, y, v] for (x, y), v in game.treasure.items()),
        "start": list(game.start) if game.start else None,
        "exit": list(game.exit) if game.exit else None,
        "messages": game.log.to_json(), "inputs": list(game.inputs),
        "hash": game.state_hash(),
    }
    if known is not None and known.shape == game.world.mat.shape:
        out["known"] = base64.b64encode(np.packbits(known.astype(bool)).tobytes()).decode("ascii")
    return out


def known_of(state: dict, world):
    """The saved ``known`` cells (None in a save without them)."""
    text = state.get("known")
    if text is None:
        return None
    bits = np.frombuffer(base64.b64decode(str(text), validate=True), np.uint8)
    n = world.height * world.width
    if len(bits) != (n + 7) // 8:
        raise ValueError("known cells of another size than the world")
    return np.unpackbits(bits, count=n).astype(bool).reshape(world.height, world.width)


def save_bytes(game: Game, known=None) -> bytes:
    state = json.dumps(game_state(game, known), sort_keys=True).encode("utf-8")
    world = npz_bytes(game.world)
    header = {
        "format": FORMAT, "version": VERSION, "game_version": __version__,
        "rules_version": RULES_VERSION,
        "sha256": {"state.json": hashlib.sha256(state).hexdigest(),
                   "world.npz": hashlib.sha256(world).hexdigest()},
    }
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("header.json", json.dumps(header, sort_keys=True))
        z.writestr("state.json", state)
        z.writestr("world.npz", world)  # already compressed
    return buf.getvalue()


def write_save(game: Game, path, known=None) -> None:
    """Save atomically (OSError on failure; any previous save is left untouched)."""
    from pathlib import Path

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(path, save_bytes(game, known))


def read_save(path, engine: str = "numba") -> Game:
    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        raise SaveError(f"{path}: no saved game") from None
    except OSError as e:
        raise SaveError(f"{path}: cannot read: {e.strerror or e}") from None
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as z:
            header = json.loads(z.read("header.json"))
            if not isinstance(header, dict) or header.get("format") != FORMAT:
                raise SaveError(f"{path}: not an inprofundis save")
            if header.get("version") != VERSION or header.get("rules_version") != RULES_VERSION:
                raise SaveError(
                    f"{path}: saved by game version {header.get('game_version')} (save format "
                    f"{header.get('version')}, rules {header.get('rules_version')}); this is "
                    f"{__version__} (format {VERSION}, rules {RULES_VERSION}) and cannot load it")
            members = {n: z.read(n) for n in ("state.json", "world.npz")}
    except SaveError:
        raise
    except (zipfile.BadZipFile, KeyError, json.JSONDecodeError, UnicodeDecodeError, EOFError):
        raise SaveError(f"{path}: damaged save (not a readable save file)") from None
    for name, blob in members.items():
        if hashlib.sha256(blob).hexdigest() != header.get("sha256", {}).get(name):
            raise SaveError(f"{path}: damaged save ({name} fails its checksum)")
    try:
        state = json.loads(members["state.json"])
        world = _world_from(members["world.npz"], path)
        return restore(state, world, engine)
    except (KeyError, TypeError, ValueError, binascii.Error) as e:
        if isinstance(e, SaveError):
            raise
        raise SaveError(f"{path}: damaged save ({type(e).__name__}: {e})") from None


def _world_from(blob: bytes, path):
    import os
    import tempfile

    from inprofundis_tui.core.npzfile import read_npz

    fd, tmp = tempfile.mkstemp(suffix=".npz")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(blob)
        return read_npz(tmp)
    except LevelError as e:
        raise SaveError(f"{path}: damaged world: {e}") from None
    finally:
        os.unlink(tmp)


def restore(state: dict, world, engine: str = "numba") -> Game:
    """A Game exactly as saved (continuing it plays as the original would have)."""
    from inprofundis_tui.simulation.engine import DEFAULT_RULES, Simulator

    g = Game.__new__(Game)
    g.seed = int(state["seed"])
    g.size = tuple(int(v) for v in state["size"])
    g.rules = state["rules"]
    g.engine = engine
    g.win_depth = int(state["win_depth"])
    g.name = str(state["name"])
    g.depth = int(state["depth"])
    g.turn = int(state["turn"])
    g.score = int(state["score"])
    g.outcome = str(state["outcome"])
    g.level_text = state["level_text"]
    g.log = MessageLog.from_json(state["messages"])
    g.inputs = [str(a) for a in state["inputs"]]
    g.player = Player.from_json(state["player"])
    g.treasure = {(int(x), int(y)): int(v) for x, y, v in state["treasure"]}
    g.start = tuple(state["start"]) if state["start"] else None
    g.exit = tuple(state["exit"]) if state["exit"] else None
    g.world = world
    g.sim = Simulator(world, rules=g.rules or DEFAULT_RULES, engine=engine)
    if g.state_hash() != state["hash"]:
        raise SaveError("the restored game's hash differs from the saved one")
    g.known = known_of(state, world)  # not part of the game's state (nor of its hash)
    return g
