"""Life pattern files (SPEC section 8): plaintext ``.cells`` and RLE, read; ``.cells``, written.

Which format a file is: decided by its content, not its name.  A file whose first line that is
not blank starts with ``#``, or is a ``key = ..`` line (an RLE header: ``x = ..``, in any case),
or a line of RLE runs (digits, ``b``, ``o``, ``$``, ``!``: a header-less RLE body, refused as
such) is RLE; anything else is plaintext.

Plaintext (LifeWiki's ``.cells``): lines starting with ``!`` are comments; every other line is a
row, top row first, ``.`` dead and ``O`` alive (leniently, as LifeWiki's readers are: ``o`` and
``*`` are alive too).  Rows may differ in length: short rows are dead on the right.  An empty
line is a row of dead cells; empty lines after the last row (and trailing spaces, tabs and
``\\r`` on a line) are ignored.

RLE: lines starting with ``#`` are comments (``#N``, ``#C``, ``#O``, ...); then the header
``x = W, y = H[, rule = B3/S23]``; then runs ``<count><tag>`` with tags ``b`` (dead), ``o``
(alive) and ``$`` (end of row), an omitted count meaning 1, whitespace and line breaks allowed
between runs, ending with ``!`` (anything after it is ignored).  The only rule accepted is
Conway's Life, written ``B3/S23`` or ``23/3`` in any case; any other is refused by name.  A row
longer than ``x`` or more rows than ``y`` is an error; fewer is fine (dead cells).

Size limit (documented in levels/README.md): a pattern is at most ``MAX_SIDE`` cells on each side
and a file at most ``MAX_BYTES`` bytes.  Every bad input raises ``LevelError`` with the one-line
message ``PATH:LINE:COL: what`` (the CLI prints it after ``error:`` and exits 2); nothing is
returned half-parsed.
"""

from __future__ import annotations

import os
import re

import numpy as np

from inprofundis_tui.core.levelfile import LevelError, atomic_write_text, is_whole_number, read_utf8

#: Largest pattern (and board) side, in cells: 8192 x 8192 is 64 MiB of cells.
MAX_SIDE = 8192
#: Refuse files larger than this before reading them (a full-size plaintext grid plus slack).
MAX_BYTES = (MAX_SIDE + 2) * MAX_SIDE + 1_000_000

ALIVE_CHARS = "Oo*"
DEAD_CHARS = "."
_NOT_A_CELL = re.compile(f"[^{re.escape(ALIVE_CHARS + DEAD_CHARS)}]")
_TO_DIGITS = str.maketrans({**{c: "1" for c in ALIVE_CHARS}, **{c: "0" for c in DEAD_CHARS}})
RULE_NAMES = ("b3/s23", "23/3")

_HEADER = re.compile(
    r"\s*x\s*=\s*(?P<x>\d+)\s*,\s*y\s*=\s*(?P<y>\d+)\s*(?:,\s*rule\s*=\s*(?P<rule>\S*)\s*)?$",
    re.IGNORECASE | re.ASCII,
)


def _describe(ch: str) -> str:
    return repr(ch) if ch.isprintable() and not ch.isspace() else f"U+{ord(ch):04X}"


def _lines(text: str) -> list[str]:
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()  # the final newline ends the last line
    return [ln.rstrip(" \t\r") for ln in lines]


#: A ``key = value`` line (an RLE header, however garbled: ``=`` is no plaintext character).
_KEY_LINE = re.compile(r"\s*[a-z]+\s*=", re.IGNORECASE | re.ASCII)
#: A line of RLE runs: only counts, tags and blanks, with at least one count, ``b`` or ``$``
#: (a plaintext row of ``o`` alone is plaintext; a line starting ``!`` is a plaintext comment).
_RUNS_LINE = re.compile(r"(?!!)[0-9bo$!\s]*[0-9b$][0-9bo$!\s]*$", re.ASCII)


def is_rle(text: str) -> bool:
    """True when the first non-blank line is a ``#`` comment, a ``key = ..`` line (an RLE
    header, in any case, even a broken one) or a line of RLE runs (a header-less RLE body, which
    then gets "RLE without a header line" rather than "unknown cell character 'b'")."""
    for line in _lines(text):
        if line.strip():
            return (line.lstrip().startswith("#") or _KEY_LINE.match(line) is not None
                    or _RUNS_LINE.match(line) is not None)
    return False


def parse_cells(text: str, path: str = "<string>") -> np.ndarray:
    """Plaintext ``.cells`` -> H x W uint8 array of 0/1, or LevelError."""
    rows: list[tuple[int, str]] = []  # (line number, row text)
    for i, line in enumerate(_lines(text)):
        if line.startswith("!"):
            continue
        rows.append((i + 1, line))
    while rows and rows[-1][1] == "":
        rows.pop()
    if not rows:
        raise LevelError(path, "empty pattern: no rows of cells")
    if len(rows) > MAX_SIDE:
        raise LevelError(path, f"pattern has {len(rows)} rows, the limit is {MAX_SIDE}",
                         rows[MAX_SIDE][0], 1)
    width = max(len(r) for _, r in rows)
    if width == 0:
        raise LevelError(path, "empty pattern: no cells")
    if width > MAX_SIDE:
        lineno = next(n for n, r in rows if len(r) > MAX_SIDE)
        raise LevelError(path, f"row is {width} cells wide, the limit is {MAX_SIDE}",
                         lineno, MAX_SIDE + 1)
    out = np.zeros((len(rows), width), np.uint8)
    for y, (lineno, row) in enumerate(rows):
        bad = _NOT_A_CELL.search(row)
        if bad is not None:
            raise LevelError(
                path, f"unknown cell character {_describe(bad[0])} (use '.' dead, 'O' alive)",
                lineno, bad.start() + 1,
            )
        if row:
            out[y, : len(row)] = np.frombuffer(row.translate(_TO_DIGITS).encode("ascii"), np.uint8) - 48
    return out


def parse_rle(text: str, path: str = "<string>") -> np.ndarray:
    """RLE -> H x W uint8 array of 0/1, or LevelError."""
    lines = _lines(text)
    i = 0
    while i < len(lines) and (not lines[i].strip() or lines[i].lstrip().startswith("#")):
        i += 1
    if i == len(lines):
        raise LevelError(path, "RLE without a header line 'x = .., y = ..'")
    m = _HEADER.match(lines[i])
    if m is None and _KEY_LINE.match(lines[i]) is None:
        raise LevelError(path, "RLE without a header line 'x = .., y = ..'", i + 1, 1)
    if m is None:
        raise LevelError(path, "bad RLE header: expected 'x = W, y = H[, rule = B3/S23]'", i + 1, 1)
    width, height = int(m["x"]), int(m["y"])
    rule = m["rule"]
    if rule is not None and rule.lower() not in RULE_NAMES:
        col = m.start("rule") + 1
        raise LevelError(path, f"unsupported rule {rule!r}: only Conway's Life (B3/S23) runs here",
                         i + 1, col)
    if width == 0 or height == 0:
        raise LevelError(path, f"empty pattern: header says x = {width}, y = {height}", i + 1, 1)
    if width > MAX_SIDE or height > MAX_SIDE:
        raise LevelError(path, f"pattern is {width}x{height} cells, the limit is {MAX_SIDE} a side",
                         i + 1, 1)
    out = np.zeros((height, width), np.uint8)
    x = y = 0
    count = None  # digits read so far, with where they started
    count_at = (0, 0)
    for lineno in range(i + 2, len(lines) + 1):
        line = lines[lineno - 1]
        for col, ch in enumerate(line, start=1):
            if is_whole_number(ch):
                if count is None:
                    count, count_at = 0, (lineno, col)
                count = count * 10 + int(ch)
                if count > MAX_SIDE * MAX_SIDE:
                    raise LevelError(path, "run count larger than any pattern within the size limit",
                                     *count_at)
                continue
            n = 1 if count is None else count
            if ch == "!":
                if count is not None:
                    raise LevelError(path, "a run count before '!': expected a tag after it",
                                     *count_at)
                return out
            if ch in " \t":
                if count is not None:
                    raise LevelError(path, "a space inside a run: expected a tag after the count",
                                     lineno, col)
                continue
            if count == 0:
                raise LevelError(path, "run count 0", *count_at)
            count = None
            if ch == "$":
                y += n
                x = 0
                if y > height:
                    raise LevelError(path, f"more rows than the header's y = {height}", lineno, col)
            elif ch in "bo":
                if x + n > width:
                    raise LevelError(path, f"row {y + 1} is wider than the header's x = {width}",
                                     lineno, col)
                if y >= height:
                    raise LevelError(path, f"more rows than the header's y = {height}", lineno, col)
                if ch == "o":
                    out[y, x : x + n] = 1
                x += n
            else:
                raise LevelError(path, f"unknown RLE tag {_describe(ch)} (use b, o, $ and a final !)",
                                 lineno, col)
        if count is not None:
            raise LevelError(path, "a run count at the end of a line: expected a tag after it",
                             *count_at)
    raise LevelError(path, "RLE ends without '!'", len(lines) + 1 if lines else 1, 1)


def parse_pattern(text: str, path: str = "<string>") -> np.ndarray:
    """Either format (see the module docstring for how it is told apart)."""
    if text.startswith("\ufeff"):
        text = text[1:]  # tolerate a byte-order mark
    return parse_rle(text, path) if is_rle(text) else parse_cells(text, path)


def read_text(path: str | os.PathLike) -> str:
    """A pattern file's text: every failure (missing, a directory, unreadable, too big, not
    UTF-8) is a LevelError, with the level reader's checks (``levelfile.read_utf8``)."""
    return read_utf8(path, "pattern", MAX_BYTES)


def read_pattern(path: str | os.PathLike) -> np.ndarray:
    """Load a ``.cells`` or RLE file as an H x W uint8 array of 0/1 (LevelError on bad input)."""
    return parse_pattern(read_text(path), str(path))


def format_cells(board: np.ndarray) -> str:
    """A board as plaintext: exactly H lines of W characters, ``.`` dead and ``O`` alive (no
    comment line, so the file is the board and nothing else)."""
    chars = np.array([".", "O"])[(np.asarray(board) != 0).astype(np.intp)]
    return "".join("".join(row) + "\n" for row in chars)


def write_cells(board: np.ndarray, path: str | os.PathLike) -> None:
    """Write a board as a ``.cells`` file, atomically (OSError on failure, old file untouched)."""
    atomic_write_text(path, format_cells(board))
