"""Level files, version 1 (SPEC section 3): read, write, and the errors bad input gets.

Format: UTF-8 text, one line per row (top row first), one character per cell.  Short rows are
padded with open air on the right.  The characters are documented in ``levels/README.md``.

Optional metadata (a project extension that never changes what a plain grid means): lines at
the very top of the file that start with ``;``.  ``;`` is not a cell character, so a plain grid
can never contain such a line.  Recognised keys:
- ``; start X Y`` / ``; exit X Y`` -- the marker positions.  The writer emits them only when a
  marker's cell holds water (then the grid shows the water digit), so the round trip stays exact.
- ``; seed S`` -- the world's seed (written when non-zero).
- ``; cell X Y NAME=UNITS ...`` -- the exact fluid contents of one cell whose mixture has no
  one-character form (several liquids, a partial oil cell, gas over water...).  The grid shows
  the most plentiful fluid's character there, so a reader that ignores metadata still sees a
  sensible cave; with the line the round trip is exact.
Level files hold the material and fluid layers; flags and timers start at zero on load (the
``.npz`` form, ``core.npzfile``, holds every layer).
Other ``;`` lines are comments and are ignored.

Reading never returns a half-loaded world: every check runs before the World is built.
Writing is atomic (temporary file + rename), so a failed write never damages an existing file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import FLUID_LAYERS, LAYER_INDEX, LAYER_NAMES, World

#: Documented size limit (also in levels/README.md).
MAX_WIDTH = 8192
MAX_HEIGHT = 8192
#: Refuse files larger than this before reading them (a 8192x8192 grid is 64 MiB + newlines).
MAX_BYTES = (MAX_WIDTH + 2) * MAX_HEIGHT * 4 + 1_000_000

START_CHAR = "@"
EXIT_CHAR = ">"
FULL_WATER_CHAR = "~"
META_PREFIX = ";"


class LevelError(Exception):
    """Bad level input.  ``str(err)`` is the one-line message ``PATH:LINE:COL: what``."""

    def __init__(self, path: str, message: str, line: int | None = None, col: int | None = None):
        self.path, self.line, self.col, self.message = str(path), line, col, message
        where = self.path
        if line is not None:
            where += f":{line}"
            if col is not None:
                where += f":{col}"
        super().__init__(f"{where}: {message}")


def _char_table() -> dict[str, tuple[int, int, int]]:
    """char -> (material id, fluid layer index or 0, units) for every plain cell character."""
    water = LAYER_INDEX["water"]
    table = {c: (m, 0, 0) for c, m in M.CHAR_TO_MATERIAL.items()}
    for units in range(1, M.CAPACITY + 1):
        table[str(units)] = (M.AIR, water, units)
    table[FULL_WATER_CHAR] = (M.AIR, water, M.CAPACITY)
    for c, f in M.CHAR_TO_FLUID.items():
        table[c] = (M.AIR, FLUID_LAYERS[f], M.CAPACITY)
    table[START_CHAR] = (M.AIR, 0, 0)
    table[EXIT_CHAR] = (M.AIR, 0, 0)
    return table


CHAR_TABLE = _char_table()


def _describe(ch: str) -> str:
    if ch.isprintable() and not ch.isspace():
        return f"unknown character {ch!r}"
    return f"unknown character U+{ord(ch):04X}"


def parse_level(text: str, path: str = "<string>") -> World:
    """Parse level text into a World, or raise LevelError (nothing is built on error)."""
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()  # the final newline ends the last row, it does not start a new one
    lines = [ln[:-1] if ln.endswith("\r") else ln for ln in lines]

    meta: dict = {}
    first_row = 0
    while first_row < len(lines) and lines[first_row].startswith(META_PREFIX):
        _parse_meta(lines[first_row], first_row + 1, path, meta)
        first_row += 1
    rows = lines[first_row:]
    if not rows or all(len(r) == 0 for r in rows):
        raise LevelError(path, "empty grid: no rows to load")
    height = len(rows)
    width = max(len(r) for r in rows)
    if height > MAX_HEIGHT:
        # LINE:COL point at the first row past the limit.
        raise LevelError(
            path, f"grid has {height} rows, the limit is {MAX_HEIGHT}", first_row + MAX_HEIGHT + 1, 1
        )
    if width > MAX_WIDTH:
        # LINE:COL point at the first cell past the limit on the first row that is too wide.
        longest = next(i for i in range(height) if len(rows[i]) > MAX_WIDTH)
        raise LevelError(
            path,
            f"row is {len(rows[longest])} cells wide, the limit is {MAX_WIDTH}",
            first_row + longest + 1,
            MAX_WIDTH + 1,
        )

    cells = np.zeros((len(LAYER_NAMES), height, width), np.uint8)
    mat = cells[LAYER_INDEX["mat"]]
    start = meta.get("start")
    exit_ = meta.get("exit")
    start_at = exit_at = None
    table = CHAR_TABLE
    for y, row in enumerate(rows):
        if not row:
            continue
        try:
            codes = [table[c] for c in row]
        except KeyError:
            for x, c in enumerate(row):
                if c not in table:
                    raise LevelError(path, _describe(c), first_row + y + 1, x + 1) from None
            raise
        arr = np.array(codes, np.int64).reshape(-1, 3)
        xs = np.arange(len(row))
        mat[y, : len(row)] = arr[:, 0]
        cells[arr[:, 1], y, xs] += arr[:, 2].astype(np.uint8)  # plane 0 (mat) gets += 0
        for marker in (START_CHAR, EXIT_CHAR):
            x = row.find(marker)
            while x >= 0:
                here = (x, y, first_row + y + 1, x + 1)
                if marker == START_CHAR:
                    if start_at is not None or start is not None:
                        raise LevelError(path, "a second player start '@'", here[2], here[3])
                    start_at = here
                else:
                    if exit_at is not None or exit_ is not None:
                        raise LevelError(path, "a second exit '>'", here[2], here[3])
                    exit_at = here
                x = row.find(marker, x + 1)
    if start_at is not None:
        start = (start_at[0], start_at[1])
    if exit_at is not None:
        exit_ = (exit_at[0], exit_at[1])
    for key, pos in (("start", start), ("exit", exit_)):
        if pos is not None:
            x, y = pos
            # (a marker from the grid is an open cell: only a metadata line can be wrong here)
            lineno = meta.get(key + "_line")
            where = (lineno, 1) if lineno is not None else ()
            if not (0 <= x < width and 0 <= y < height):
                raise LevelError(path, f"metadata {key} {x} {y} lies outside the grid", *where)
            if M.SOLID[mat[y, x]]:
                raise LevelError(path, f"metadata {key} {x} {y} lies inside a solid cell", *where)
    for (x, y, lineno, values) in meta.get("cells", ()):
        if not (0 <= x < width and 0 <= y < height):
            raise LevelError(path, f"metadata cell {x} {y} lies outside the grid", lineno, 1)
        if M.SOLID[mat[y, x]]:
            raise LevelError(path, f"metadata cell {x} {y} lies inside a solid cell", lineno, 1)
        cells[list(FLUID_LAYERS), y, x] = 0  # the line gives the cell's whole contents
        for name, units in values.items():
            cells[LAYER_INDEX[name], y, x] = units
    seed = int(meta.get("seed", 0))
    world = World.from_cells(cells, seed=seed, tick=0, start=start, exit=exit_)
    try:
        world.validate()
    except ValueError as e:
        raise LevelError(path, str(e)) from None
    return world


def is_whole_number(text: str) -> bool:
    """A whole number 0 or more in ASCII digits: what every reader of numbers typed by a user
    accepts (str.isdigit alone also takes '²', which int() then refuses, or '١')."""
    return text.isascii() and text.isdigit()


def _parse_meta(line: str, lineno: int, path: str, meta: dict) -> None:
    words = line[1:].split()
    if not words:
        return
    key = words[0]
    if key in ("start", "exit"):
        if len(words) != 3 or not all(is_whole_number(w) for w in words[1:]):
            raise LevelError(path, f"metadata '{key}' needs two whole numbers X Y", lineno, 1)
        if key in meta:
            raise LevelError(path, f"metadata '{key}' given twice", lineno, 1)
        meta[key] = (int(words[1]), int(words[2]))
        meta[key + "_line"] = lineno
    elif key == "cell":
        # ; cell X Y NAME=UNITS ...  -- the exact fluid contents of one cell whose mixture has
        # no one-character form (format_level writes these; the grid shows an approximation).
        if len(words) < 4 or not all(is_whole_number(w) for w in words[1:3]):
            raise LevelError(path, "metadata 'cell' needs X Y then NAME=UNITS pairs", lineno, 1)
        values = {}
        for pair in words[3:]:
            name, _, units = pair.partition("=")
            if name not in M.FLUID_NAMES or not is_whole_number(units) or int(units) > M.CAPACITY:
                raise LevelError(path, f"metadata 'cell': bad fluid amount {pair!r}", lineno, 1)
            values[name] = int(units)
        meta.setdefault("cells", []).append((int(words[1]), int(words[2]), lineno, values))
    elif key == "seed":
        if len(words) != 2 or not is_whole_number(words[1]):
            raise LevelError(path, "metadata 'seed' needs one whole number", lineno, 1)
        meta["seed"] = int(words[1])
    # any other ';' line is a comment


def read_utf8(path: str | os.PathLike, kind: str = "level", max_bytes: int | None = None) -> str:
    """A text file's contents; every failure (missing, a directory, unreadable, larger than
    ``max_bytes`` -- default ``MAX_BYTES`` -- not UTF-8) is a LevelError naming ``kind``."""
    max_bytes = MAX_BYTES if max_bytes is None else max_bytes
    p = Path(path)
    shown = str(path)
    if not p.exists():
        raise LevelError(shown, "no such file")
    if p.is_dir():
        raise LevelError(shown, f"is a directory, not a {kind} file")
    try:
        size = p.stat().st_size
        if size > max_bytes:
            raise LevelError(shown, f"file is {size} bytes, larger than any {kind} within the size limit")
        data = p.read_bytes()
    except LevelError:
        raise
    except OSError as e:
        raise LevelError(shown, f"cannot read: {e.strerror or e}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        col_start = data.rfind(b"\n", 0, e.start) + 1
        col = len(data[col_start : e.start].decode("utf-8", "replace")) + 1
        raise LevelError(shown, "bytes are not valid UTF-8", line, col) from None


def read_level(path: str | os.PathLike) -> World:
    """Load a level file; every failure is a LevelError carrying the one-line message."""
    text = read_utf8(path)
    if text.startswith("\ufeff"):
        text = text[1:]  # tolerate a byte-order mark
    return parse_level(text, str(path))


def format_level(world: World) -> str:
    """The level text of a world (exact: parse_level(format_level(w)) has the same cells)."""
    # Refuse a world the reader could not give back (liquid in rock, a marker in rock or off the
    # grid) instead of silently writing a different one: the round trip must stay exact.
    world.validate()
    h, w = world.mat.shape
    for key, pos in (("start", world.start), ("exit", world.exit)):
        if pos is not None:
            x, y = pos
            if not (0 <= x < w and 0 <= y < h):
                raise ValueError(f"{key} {x} {y} lies outside the {w}x{h} grid")
            if M.SOLID[world.mat[y, x]]:
                raise ValueError(f"{key} {x} {y} lies inside a solid cell")
    chars = np.empty((h, w), dtype="<U1")
    char_of_mat = np.array([M.MATERIALS["char"][i] or "?" for i in range(len(M.MATERIALS))])
    chars[:] = char_of_mat[world.mat]
    if np.any(chars == "?"):
        names = sorted({str(M.MATERIALS["name"][m]) for m in np.unique(world.mat[chars == "?"])})
        raise ValueError(f"it holds {', '.join(names)}, a material without a level-file "
                         f"character")
    fl = world.cells[list(FLUID_LAYERS)]  # (NFLUID, H, W)
    total = fl.sum(axis=0)
    in_air = world.mat == M.AIR
    wet = (world.water > 0) & in_air
    digits = np.array([" "] + [str(i) for i in range(1, M.CAPACITY)] + [FULL_WATER_CHAR])
    chars[wet] = digits[world.water[wet]]
    # Cells the grid character says everything about: no fluid, or an air cell holding only
    # water, or an air cell full of one fluid that has a character.
    exact = (total == 0) | (in_air & (total == world.water))
    for c, f in M.CHAR_TO_FLUID.items():
        full = in_air & (fl[f] == M.CAPACITY) & (total == M.CAPACITY)
        chars[full] = c
        exact |= full
    cell_lines = []
    for y, x in zip(*np.nonzero(~exact)):
        # A mixture, a partial non-water fluid, or fluid in an open material (moss, fire) has
        # no one-character form: the grid shows the material, or in air the most plentiful
        # fluid's character, and a `; cell` line gives the exact contents.
        if in_air[y, x]:
            top = int(np.argmax(fl[:, y, x]))
            chars[y, x] = digits[min(fl[top, y, x], M.CAPACITY)] if top == M.WATER else (
                M.FLUIDS["char"][top])
        pairs = " ".join(f"{M.FLUID_NAMES[f]}={int(fl[f, y, x])}" for f in range(M.NFLUID)
                         if fl[f, y, x])
        cell_lines.append(f"; cell {x} {y} {pairs}")
    meta_lines = []
    marked = None  # the cell already showing a marker character
    for key, pos, ch in (("start", world.start, START_CHAR), ("exit", world.exit, EXIT_CHAR)):
        if pos is None:
            continue
        x, y = pos
        # A marker goes in the grid only on a dry cell not already showing the other marker;
        # otherwise as a metadata line (a wet cell keeps its digit, a shared cell keeps '@').
        if not fl[:, y, x].any() and marked != (x, y):
            chars[y, x] = ch
            marked = (x, y)
        else:
            meta_lines.append(f"; {key} {x} {y}")
    if world.seed:
        meta_lines.insert(0, f"; seed {world.seed}")
    meta_lines += cell_lines
    rows = ["".join(r) for r in chars]
    return "".join(m + "\n" for m in meta_lines) + "".join(r + "\n" for r in rows)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file in the same folder, fsync and a rename:
    a failed write never leaves a half file nor damages an existing one."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    try:
        mode = p.stat().st_mode & 0o7777  # replacing a file keeps its permissions
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask  # a new file gets what open() would give it, not mkstemp's 0600
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=folder)
    try:
        os.fchmod(fd, mode)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """``atomic_write_bytes`` of ``text`` as UTF-8 (newlines written as they are)."""
    atomic_write_bytes(path, text.encode("utf-8"))


def write_level(world: World, path: str | os.PathLike) -> None:
    """Write a world as a level file, atomically (OSError on failure, old file untouched)."""
    atomic_write_text(path, format_level(world))
