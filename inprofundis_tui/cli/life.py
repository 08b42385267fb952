"""``inprofundis life PATTERN``: run Conway's Life headless and print a one-line JSON summary
(SPEC section 8).

The board is W x H (default: the pattern plus 16 dead cells on every side); the pattern's top-left
corner goes to column (W - pw) // 2, row (H - ph) // 2.  Cells beyond the board are dead unless
``--wrap`` joins opposite edges.  The run uses the in-place placeholder kernel
(``simulation.life.LifeBoard``); ``seconds`` is simulation only (loading and JIT excluded).
``--watch`` then opens a small viewer (``tui.screens.life``) on the board.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from inprofundis_tui.cli.errors import CliError, nonneg_int, positive_int
from inprofundis_tui.core.lifefile import MAX_SIDE, read_pattern, write_cells

MARGIN = 16
MAX_TICKS = 10**9
OUT_SUFFIX = ".cells"


def add_parser(sub, help_text: str) -> None:
    p = sub.add_parser("life", help=help_text, description=help_text)
    p.add_argument("pattern", help="a plaintext .cells or RLE pattern file")
    p.add_argument("--ticks", type=nonneg_int("--ticks"), default=100)
    p.add_argument("--width", type=positive_int("--width"), default=None,
                   help=f"board width (default: the pattern's + {2 * MARGIN})")
    p.add_argument("--height", type=positive_int("--height"), default=None,
                   help=f"board height (default: the pattern's + {2 * MARGIN})")
    p.add_argument("--wrap", action="store_true", help="join opposite edges (a torus)")
    p.add_argument("--out", default=None, help="write the final board as FILE.cells")
    p.add_argument("--watch", action="store_true",
                   help="then watch it run in the terminal; on quitting, the summary (ticks counts "
                        "the watched ticks too, seconds only the --ticks run) and --out "
                        "describe the board shown")


def check_out_path(out: str) -> Path:
    p = Path(out)
    if p.suffix.lower() != OUT_SUFFIX:
        raise CliError(f"{out}: --out must end in {OUT_SUFFIX}")
    if p.is_dir():
        raise CliError(f"{out}: is a directory")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise CliError(f"{out}: folder {parent} does not exist")
    return p


def place(pattern: np.ndarray, width: int | None, height: int | None, path: str) -> np.ndarray:
    """The H x W board with ``pattern`` at column (W - pw) // 2, row (H - ph) // 2."""
    ph, pw = pattern.shape
    w = pw + 2 * MARGIN if width is None else width
    h = ph + 2 * MARGIN if height is None else height
    for name, value in (("--width", w), ("--height", h)):
        if value < 1:
            raise CliError(f"{name} must be at least 1, got {value}")
        if value > MAX_SIDE:
            raise CliError(f"the board's {name[2:]} {value} is over the limit of {MAX_SIDE}")
    if pw > w or ph > h:
        raise CliError(f"{path}: the pattern is {pw}x{ph} cells, larger than the {w}x{h} board")
    board = np.zeros((h, w), np.uint8)
    x0, y0 = (w - pw) // 2, (h - ph) // 2
    board[y0 : y0 + ph, x0 : x0 + pw] = pattern
    return board


def run(args) -> int:
    if args.ticks > MAX_TICKS:
        raise CliError(f"--ticks must be at most {MAX_TICKS}, got {args.ticks}")
    out = check_out_path(args.out) if args.out else None
    pattern = read_pattern(args.pattern)  # LevelError -> one line, exit 2, nothing written
    board = place(pattern, args.width, args.height, args.pattern)

    from inprofundis_tui.simulation.life import LifeBoard, board_hash, compile_kernels

    compile_kernels()  # JIT (or cache load) is start-up, not simulation time
    life = LifeBoard(board, wrap=args.wrap)
    t0 = time.perf_counter()
    life.step(args.ticks)
    seconds = time.perf_counter() - t0
    if args.watch:
        from inprofundis_tui.tui.screens.life import LifeApp

        LifeApp(life, name=Path(args.pattern).name).run()  # seconds stays the headless ticks'
    final = life.board()

    if out is not None:
        try:
            write_cells(final, out)
        except OSError as e:
            raise CliError(f"{out}: cannot write: {e.strerror or e}") from None
    summary = {
        "ticks": life.tick,
        "population": int(np.count_nonzero(final)),
        "width": life.width,
        "height": life.height,
        "seconds": round(seconds, 6),
        "hash": board_hash(final),
        "wrap": life.wrap,
    }
    print(json.dumps(summary))
    return 0
