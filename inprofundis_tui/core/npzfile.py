"""The ``.npz`` form of a world: every layer of ``core.world.LAYERS`` as a uint8 H x W array,
plus what SPEC 4 and 7 name (``solid``, ``mat_names``) and the world's seed, tick and markers.

Exact: ``read_npz(write_npz(w))`` gives back every layer (flags and timers included), so any
world state -- mixtures, partial fluids, fire timers -- round-trips through ``sim --out``.
Format version ``NPZ_VERSION``; a file from another version, or one whose arrays break the
world's invariants, is refused with a one-line ``LevelError``.

Scalars: ``tick``, ``npz_version`` and ``seed`` are whole numbers 0 or more (0-d integer
arrays); a seed too large for int64 (seeds are any whole number 0 or more, folded by the tick
hash) is stored as its decimal digits (a 0-d unicode array).  ``start`` / ``exit``: two whole
numbers X Y inside the grid on an open cell (or the player's: a saved game, ``game.saves``,
holds the player as a material), or (-1, -1) for none.
"""

from __future__ import annotations

import io
import os
import zipfile
from pathlib import Path

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import (
    MAX_HEIGHT,
    MAX_WIDTH,
    LevelError,
    atomic_write_bytes,
    is_whole_number,
)
from inprofundis_tui.core.world import LAYER_NAMES, World

NPZ_VERSION = 2  # 1: water, solid, mat, flags, tick (before the schema); 2: every layer


INT64_MAX = 2**63 - 1


def _seed_array(seed: int) -> np.ndarray:
    seed = int(seed)
    return np.int64(seed) if 0 <= seed <= INT64_MAX else np.array(str(seed))


def npz_bytes(world: World) -> bytes:
    buf = io.BytesIO()
    arrays = {name: np.ascontiguousarray(a) for name, a in world.layers().items()}
    np.savez_compressed(
        buf,
        **arrays,
        solid=M.MATERIALS["solid"][world.mat],
        mat_names=np.array([str(n) for n in M.MATERIALS["name"]]),
        fluid_names=np.array(M.FLUID_NAMES),
        tick=np.int64(world.tick),
        seed=_seed_array(world.seed),
        start=np.int64(world.start if world.start is not None else (-1, -1)),
        exit=np.int64(world.exit if world.exit is not None else (-1, -1)),
        npz_version=np.int64(NPZ_VERSION),
    )
    return buf.getvalue()


def write_npz(world: World, path: str | os.PathLike) -> None:
    """Write every layer, atomically (OSError on failure, an old file untouched)."""
    atomic_write_bytes(path, npz_bytes(world))


def read_npz(path: str | os.PathLike) -> World:
    """Load a world written by ``write_npz``; any failure is a one-line LevelError."""
    shown = str(path)
    p = Path(path)
    if not p.exists():
        raise LevelError(shown, "no such file")
    if p.is_dir():
        raise LevelError(shown, "is a directory, not a world file")
    try:
        with np.load(p, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as e:
        # numpy reads a file that is no zip archive as a pickle, refused (allow_pickle=False):
        # its message then advises loading it unsafely, which this command never does.
        if "pickle" not in str(e):
            why = str(e)
        elif zipfile.is_zipfile(p):
            why = "it holds an object array (pickled data), refused"
        else:
            why = "not an .npz archive"
        raise LevelError(shown, f"not a readable .npz world: {why}") from None
    version = _whole_scalar(data, "npz_version", 1, shown)
    if version != NPZ_VERSION:
        raise LevelError(shown, f".npz world version {version}; this build reads {NPZ_VERSION}")
    names = [str(n) for n in data.get("mat_names", [])]
    if names != [str(n) for n in M.MATERIALS["name"]][: len(names)]:
        raise LevelError(shown, "material table differs from this build's")
    missing = [n for n in LAYER_NAMES if n not in data]
    if missing:
        raise LevelError(shown, f"missing layer {missing[0]!r}")
    shape = data["mat"].shape
    if len(shape) != 2 or not (1 <= shape[0] <= MAX_HEIGHT and 1 <= shape[1] <= MAX_WIDTH):
        raise LevelError(shown, f"grid shape {shape} is outside the size limit")
    for n in LAYER_NAMES:
        if data[n].shape != shape or data[n].dtype != np.uint8:
            raise LevelError(shown, f"layer {n!r}: shape {data[n].shape} {data[n].dtype}, "
                                    f"expected {shape} uint8")
    cells = np.stack([data[n] for n in LAYER_NAMES])

    seed = _whole_scalar(data, "seed", 0, shown, digits=True)
    tick = _whole_scalar(data, "tick", 0, shown)
    world = World.from_cells(cells, seed=seed, tick=tick)
    try:
        world.validate()
    except ValueError as e:
        raise LevelError(shown, str(e)) from None

    def marker(key):
        a = np.asarray(data.get(key, np.int64([-1, -1])))
        if a.dtype.kind not in "iu" or a.shape != (2,):
            raise LevelError(shown, f"{key!r} must be two whole numbers X Y, or -1 -1 for none")
        x, y = (int(v) for v in a)
        if (x, y) == (-1, -1):
            return None
        if not (0 <= x < shape[1] and 0 <= y < shape[0]):
            raise LevelError(shown, f"{key} {x} {y} lies outside the {shape[1]}x{shape[0]} grid")
        if world.solid[y, x] and world.mat[y, x] != M.PLAYER:  # (a saved game's player
            raise LevelError(shown, f"{key} {x} {y} lies inside a solid cell")  # may stand there)
        return (x, y)

    world.start, world.exit = marker("start"), marker("exit")
    return world


def _whole_scalar(data: dict, key: str, default: int, shown: str, digits: bool = False) -> int:
    """A 0-d integer array's value, 0 or more (``digits``: also a 0-d string of ASCII digits,
    the form of a seed too large for int64); anything else is a LevelError."""
    if key not in data:
        return default
    a = data[key]
    if a.shape == () and a.dtype.kind in "iu" and int(a) >= 0:
        return int(a)
    if digits and a.shape == () and a.dtype.kind == "U":
        if is_whole_number(str(a)):
            return int(str(a))
    raise LevelError(shown, f"{key!r} must be a whole number 0 or more")


def read_world(path: str | os.PathLike) -> World:
    """A level file (text) or an ``.npz`` world, by suffix."""
    from inprofundis_tui.core.levelfile import read_level

    if str(path).lower().endswith(".npz"):
        return read_npz(path)
    return read_level(path)
