"""``inprofundis generate``: write a procedurally generated cave as a level file (SPEC 4).

    inprofundis generate --seed S --width W --height H --out FILE [--no-settle] [--depth D]

The same seed, size and depth give the same file, byte for byte.  Unless ``--no-settle`` the cave
is pre-settled (fast settle, then ticks until at rest), so one more tick after loading it changes
nothing.  A progress line appears on stderr when the run lasts longer than half a second.  One
JSON line on stdout summarises the cave.  Every bad argument is one ``error: ...`` line on
stderr, exit status 2, and nothing is written.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from inprofundis_tui.cli.errors import CliError, int_between, nonneg_int
from inprofundis_tui.generation import caves


def add_parser(sub, help_text: str) -> None:
    p = sub.add_parser("generate", help=help_text, description=help_text)
    p.add_argument("--seed", type=nonneg_int("--seed"), default=0,
                   help="any whole number >= 0 (default 0)")
    p.add_argument("--width", type=int_between("--width", caves.MIN_WIDTH, caves.MAX_WIDTH),
                   default=200, help=f"{caves.MIN_WIDTH}..{caves.MAX_WIDTH} (default 200)")
    p.add_argument("--height", type=int_between("--height", caves.MIN_HEIGHT, caves.MAX_HEIGHT),
                   default=60, help=f"{caves.MIN_HEIGHT}..{caves.MAX_HEIGHT} (default 60)")
    p.add_argument("--depth", type=int_between("--depth", 1, caves.MAX_DEPTH), default=1,
                   help=f"1..{caves.MAX_DEPTH}: deeper caves are tighter and wetter (default 1)")
    p.add_argument("--out", required=True, help="the level file to write")
    p.add_argument("--no-settle", action="store_true",
                   help="skip the warm-up: water stays where generation put it")


def check_out_path(out: str) -> Path:
    p = Path(out)
    if out == "" or p.is_dir():
        raise CliError(f"{out}: is a directory, not a level file" if out else "--out is empty")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise CliError(f"{out}: folder {parent} does not exist")
    return p


def run(args) -> int:
    out = check_out_path(args.out)
    from inprofundis_tui.core.levelfile import write_level
    from inprofundis_tui.generation.progress import TerminalProgress
    from inprofundis_tui.generation.settle import make_cave

    t0 = time.perf_counter()
    try:
        with TerminalProgress() as progress:
            world = make_cave(args.seed, args.width, args.height, depth=args.depth,
                              settle=not args.no_settle, progress=progress)
    except ValueError as e:  # sizes etc. are checked by argparse; keep any other one-line too
        raise CliError(str(e)) from None
    try:
        write_level(world, out)
    except OSError as e:
        raise CliError(f"{out}: cannot write: {e.strerror or e}") from None
    report = world.meta.get("settle")
    summary = {
        "seed": args.seed,
        "width": world.width,
        "height": world.height,
        "depth": args.depth,
        "out": str(out),
        "settled": not args.no_settle,
        "at_rest": bool(report["at_rest"]) if report else None,
        "ticks": report["ticks"] if report else 0,
        "water": world.total_water(),
        "start": list(world.start),
        "exit": list(world.exit),
        "hash": world.state_hash(),
        "seconds": round(time.perf_counter() - t0, 3),
    }
    print(json.dumps(summary))
    return 0
