"""``inprofundis play [LEVEL] [--seed S] [--glyphs unicode|ascii] [--record FILE]``: the
explorer game (SPEC 4, 9); ``cli/sandbox.py`` starts the sandbox with the same options.

Everything that can be wrong with the arguments, the level file or keys.toml is checked here,
before the terminal is taken over, so a bad input gets the one-line ``error: ...`` and exit
status 2 -- never a half-drawn screen.
"""

from __future__ import annotations

import argparse
import os
import sys

from inprofundis_tui.cli.errors import CliError, choice, int_between, nonneg_int, positive_int

GLYPH_SETS = ("unicode", "ascii")
MAX_FPS = 240
MAX_RATE = 100_000


def _size(text: str) -> tuple[int, int]:
    from inprofundis_tui.core.levelfile import is_whole_number  # (not at import: numpy)

    parts = text.lower().split("x")
    if len(parts) != 2 or not all(is_whole_number(p) for p in parts):
        raise CliError(f"--size must look like WIDTHxHEIGHT, got {text!r}")
    w, h = int(parts[0]), int(parts[1])
    if not (16 <= w <= 4096 and 8 <= h <= 4096):
        raise CliError(f"--size must be between 16x8 and 4096x4096, got {text!r}")
    return w, h


_size.__name__ = "--size"


def add_parser(sub, help_text: str) -> None:
    p = sub.add_parser("play", help=help_text, description=help_text)
    add_common(p)
    p.add_argument("--record", default=None, metavar="FILE",
                   help="write the game's recording (inputs, seed, version, hashes) to FILE")
    p.add_argument("--no-cosmetics", action="store_true",
                   help="no cosmetic effects (water glints, flicker, drips); the game is the same")
    p.add_argument("--realtime", action="store_true",
                   help="real-time: the world runs at --rate ticks per second without waiting")


def add_common(p) -> None:
    """The options ``play`` and ``sandbox`` share."""
    p.add_argument("level", nargs="?", default=None,
                   help="level file to open (default: generate a cave)")
    p.add_argument("--seed", type=nonneg_int("--seed"), default=None,
                   help="seed of the generated cave (default: a random one, shown on screen)")
    p.add_argument("--glyphs", type=choice("glyphs", GLYPH_SETS), default=None,
                   help="glyph set (default unicode; ascii when TERM=linux)")
    p.add_argument("--size", type=_size, default=None,
                   help="size of a generated cave, WIDTHxHEIGHT (default 160x60)")
    p.add_argument("--fps", type=int_between("--fps", 1, MAX_FPS), default=None,
                   help="frame cap (default 30; 20 over SSH)")
    p.add_argument("--rate", type=int_between("--rate", 1, MAX_RATE), default=None,
                   help="ticks per second at start (default 30)")
    p.add_argument("--rules", default=None, help="ruleset (default: the most accurate)")
    p.add_argument("--paused", action="store_true", help="start with the simulation paused")
    p.add_argument("--threads", type=positive_int("--threads"), default=None,
                   help="simulation threads (SPEC 10; default: every core; same results for "
                        "every N): the sandbox runs batches of ticks of big water-only worlds "
                        "on them")
    # `inprofundis` with no arguments opens the title screen (cli/main.py passes this).
    p.add_argument("--title", action="store_true", help=argparse.SUPPRESS)


def build_options(args, environ=None, mode: str = "game"):
    """The app's Options from the parsed arguments (every user error raised as CliError)."""
    from inprofundis_tui.tui.keymap import KeymapError, load_user_keymap
    from inprofundis_tui.tui.options import (
        DEFAULT_CAVE, DEFAULT_RATE, Options, default_fps, default_glyphs,
    )

    fps = args.fps if args.fps is not None else default_fps(environ)
    if not 1 <= fps <= MAX_FPS:
        raise CliError(f"--fps must be between 1 and {MAX_FPS}, got {fps}")
    rate = args.rate if args.rate is not None else DEFAULT_RATE
    threads = getattr(args, "threads", None)
    if threads is not None and threads < 1:
        raise CliError(f"--threads must be at least 1, got {threads}")
    if not 1 <= rate <= MAX_RATE:
        raise CliError(f"--rate must be between 1 and {MAX_RATE}, got {rate}")
    if args.rules is not None:
        from inprofundis_tui.simulation.engine import RULESETS

        if args.rules not in RULESETS:
            raise CliError(f"unknown rules {args.rules!r} (choose from {', '.join(RULESETS)})")
    try:
        user_keys = load_user_keymap()
    except KeymapError as e:
        raise CliError(str(e)) from None
    opts = Options(
        seed=args.seed,
        glyphs=args.glyphs or default_glyphs(environ),
        rules=args.rules,
        rate=rate,
        fps=fps,
        threads=threads,
        cave_size=args.size or DEFAULT_CAVE,
        keymap=user_keys,
        paused=args.paused,
        start="title" if args.title and args.level is None else "play",
        mode=mode,
        record=getattr(args, "record", None),
        realtime=bool(getattr(args, "realtime", False)),
        cosmetics=False if getattr(args, "no_cosmetics", False) else None,
    )
    if opts.record is not None:
        from pathlib import Path

        folder = Path(opts.record).parent
        if not (folder if str(folder) else Path(".")).is_dir():
            raise CliError(f"--record: folder {folder} does not exist")
    if args.level is not None:
        from pathlib import Path

        from inprofundis_tui.core.levelfile import read_level

        opts.world = read_level(args.level)  # LevelError -> one line, exit 2
        opts.level = args.level
        opts.title = Path(args.level).stem
    return opts


def run(args, mode: str = "game") -> int:
    import gc

    # Start-up builds hundreds of thousands of long-lived objects (Textual, numba, CSS): the
    # collector would walk them again and again for nothing.  It is switched back on, after a
    # gc.freeze(), once the first screen is up (tui.app.startup_done).
    # Measured: warm start to the first frame 0.83 s instead of 0.96 s (median of 6, A/B).
    gc.disable()
    opts = build_options(args, mode=mode)
    web = "web_driver" in os.environ.get("TEXTUAL_DRIVER", "")  # under `inprofundis serve`
    if not web and (not sys.stdout.isatty() or not sys.stdin.isatty()):
        raise CliError("play needs a terminal (stdin and stdout must be a tty)")
    # Textual sizes the screen with shutil.get_terminal_size(), which trusts exported COLUMNS
    # and LINES over the tty: a shell that exported them would freeze the size and resizing
    # would never reach the app.  The tty knows the truth.
    if not web:
        os.environ.pop("COLUMNS", None)
        os.environ.pop("LINES", None)
    from inprofundis_tui.game.worldsource import Job, start_warmup

    job = None
    if opts.start == "play" and opts.world is None and opts.replay is None:
        # A generated cave: pick the seed now and start generating it at once, in the
        # warm-up thread, while Textual imports and starts (the app claims the world).
        if opts.seed is None:
            import secrets

            opts.seed = secrets.randbelow(1_000_000)
        job = Job(seed=opts.seed, size=opts.cave_size, title=f"cave {opts.seed}")
    elif opts.start == "play" and opts.world is not None and opts.replay is None:
        job = Job(world=opts.world, rules=opts.rules)  # a level: its first tick's kernels first
    start_warmup(job)  # JIT work overlaps the UI's imports and start-up
    from inprofundis_tui.tui.app import InProfundisApp

    app = InProfundisApp(opts)
    app.run()
    return int(app.return_code or 0)
