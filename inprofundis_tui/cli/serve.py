"""``inprofundis serve [--port N] [--host 127.0.0.1]``: the app in a web browser.

textual-serve runs one ``inprofundis`` process per browser tab (its web driver speaks to the
page over a websocket) and serves the page at ``http://HOST:PORT/``.  Bound to 127.0.0.1 by
default: put it behind your own proxy (and authentication) to share it.  Stop with Ctrl+C.
"""

from __future__ import annotations

import shlex
import sys

from inprofundis_tui.cli.errors import CliError, nonneg_int


def add_parser(sub, help_text: str) -> None:
    p = sub.add_parser("serve", help=help_text, description=help_text)
    p.add_argument("--port", type=nonneg_int("--port"), default=8000, help="port (default 8000)")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    p.add_argument("args", nargs="*", metavar="ARG",
                   help="what each tab runs, after 'inprofundis' (default: the title screen)")


def run(args) -> int:
    if not 1 <= args.port <= 65535:
        raise CliError(f"--port must be between 1 and 65535, got {args.port}")
    try:
        from textual_serve.server import Server
    except ImportError:
        raise CliError("serve needs the textual-serve package (python3 run.py installs it)") from None
    command = " ".join(shlex.quote(a) for a in [sys.executable, "-m", "inprofundis_tui", *args.args])
    print(f"serving In Profundis on http://{args.host}:{args.port}/ (Ctrl+C stops)", flush=True)
    Server(command, host=args.host, port=args.port, title="In Profundis").serve()
    return 0
