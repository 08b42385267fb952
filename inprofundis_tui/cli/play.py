"""`inprofundis play` (placeholder until its issue lands)."""

from inprofundis_tui.cli.errors import CliError


def add_parser(sub, help_text):
    p = sub.add_parser("play", help=help_text)
    p.add_argument("rest", nargs="*")


def run(args):
    raise CliError("play is not built yet")
