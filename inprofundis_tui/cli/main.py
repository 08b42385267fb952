"""The ``inprofundis`` command: sim, generate, play, sandbox, replay, serve, bench, life, stress.

Each subcommand lives in its own module exposing ``add_parser(subparsers)`` and ``run(args)``;
modules are imported only when their subcommand runs, so ``inprofundis sim`` never loads the
UI.  Every user error is a ``CliError`` (or ``LevelError``): one line on stderr,
``error: PATH:LINE:COL: what`` / ``error: what``, exit status 2, no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from inprofundis_tui.cli.errors import CliError, UsageError

SUBCOMMANDS = {
    "sim": ("inprofundis_tui.cli.sim", "run a level headless and print a JSON summary"),
    "generate": ("inprofundis_tui.cli.generate", "write a procedurally generated cave"),
    "play": ("inprofundis_tui.cli.play", "play the explorer game on a new cave or a level"),
    "sandbox": ("inprofundis_tui.cli.sandbox", "the sandbox: shape a cave and watch the water"),
    "replay": ("inprofundis_tui.cli.replay", "replay a recorded game headless and check its hash"),
    "serve": ("inprofundis_tui.cli.serve", "serve the app to a web browser (textual-serve)"),
    "bench": ("inprofundis_tui.cli.bench", "print the benchmark tables"),
    "stress": ("inprofundis_tui.cli.stress", "check random worlds' invariants after every tick"),
    "life": ("inprofundis_tui.cli.life", "run Conway's Life on a .cells or RLE pattern"),
}


class _Parser(argparse.ArgumentParser):
    """argparse that reports bad arguments in the project's one-line form (exit 2)."""

    def error(self, message: str):  # noqa: D401 - argparse API
        raise UsageError(f"{self.prog}: {message}")


def build_parser(wanted: str | None = None) -> argparse.ArgumentParser:
    """The parser; only the ``wanted`` subcommand's module is imported (the others get a cheap
    placeholder so ``--help`` still lists them) -- ``inprofundis sim`` never loads the UI."""
    parser = _Parser(prog="inprofundis", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    for name, (modname, help_text) in SUBCOMMANDS.items():
        if name != wanted:
            sub.add_parser(name, help=help_text, add_help=False)
            continue
        importlib.import_module(modname).add_parser(sub, help_text)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:
        argv = ["play", "--title"]  # `inprofundis` with no arguments: the title screen
    command = next((a for a in argv if not a.startswith("-")), None)
    try:
        parser = build_parser(command if command in SUBCOMMANDS else None)
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 0
        mod = importlib.import_module(SUBCOMMANDS[args.command][0])
        return int(mod.run(args) or 0)
    except (CliError, UsageError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # LevelError and friends carry their own one-line text
        from inprofundis_tui.core.levelfile import LevelError

        if isinstance(e, LevelError):
            print(f"error: {e}", file=sys.stderr)
            return 2
        raise


if __name__ == "__main__":
    raise SystemExit(main())
