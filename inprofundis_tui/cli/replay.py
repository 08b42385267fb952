"""``inprofundis replay FILE``: replay a recording headless (SPEC 9).

Prints one JSON line: ``turns``, ``outcome``, ``depth``, ``score``, ``hash`` (plus
``seconds``, the replay's own time).  A replay whose state hash differs from the recording's
prints ``desync at turn N`` on stderr and exits 1; a file that is not a readable recording is
one ``error: FILE: what`` line and exit 2.
"""

from __future__ import annotations

import json
import sys
import time

from inprofundis_tui.cli.errors import CliError


def add_parser(sub, help_text: str) -> None:
    p = sub.add_parser("replay", help=help_text, description=help_text)
    p.add_argument("file", help="a recording written by play --record FILE")
    p.add_argument("--view", action="store_true",
                   help="watch it in the terminal (space play/pause, . step, +/- speed, q quit)")
    p.add_argument("--glyphs", choices=("unicode", "ascii"), default=None, help="glyph set")


def run(args) -> int:
    from inprofundis_tui.game.record import RecordingError, load, replay

    try:
        doc = load(args.file)
        _check_size(doc)
        if args.view:
            return _view(doc, args)
        t = time.perf_counter()
        res = replay(doc)
        seconds = time.perf_counter() - t
    except RecordingError as e:
        raise CliError(f"{args.file}: {e}") from None
    out = dict(res.summary, seconds=round(seconds, 3))
    print(json.dumps(out))
    if res.desync_turn is not None:
        print(f"desync at turn {res.desync_turn}", file=sys.stderr)
        return 1
    return 0


def _check_size(doc: dict) -> None:
    """The size of the caves deeper depths generate must be one generation makes: a level
    recording only generates on the first descent, where a bad size was a ValueError
    traceback (``game.record._check`` only checks its form)."""
    from inprofundis_tui.game.record import RecordingError
    from inprofundis_tui.generation.caves import check_size

    try:
        check_size(*doc["size"])
    except ValueError as e:
        raise RecordingError(f"field 'size': {e}") from None


def _view(doc: dict, args) -> int:
    import os

    if not sys.stdout.isatty() or not sys.stdin.isatty():
        raise CliError("replay --view needs a terminal (stdin and stdout must be a tty)")
    os.environ.pop("COLUMNS", None)
    os.environ.pop("LINES", None)
    from inprofundis_tui.game.worldsource import start_warmup

    start_warmup()
    from inprofundis_tui.tui.app import InProfundisApp
    from inprofundis_tui.tui.options import Options, default_glyphs

    app = InProfundisApp(Options(replay=doc, glyphs=args.glyphs or default_glyphs(),
                                 start="play", mode="game"))
    app.run()
    return int(app.return_code or 0)
