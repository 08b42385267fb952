"""`inprofundis bench` (placeholder until its issue lands)."""

from inprofundis_tui.cli.errors import CliError


def add_parser(sub, help_text):
    p = sub.add_parser("bench", help=help_text)
    p.add_argument("rest", nargs="*")


def run(args):
    raise CliError("bench is not built yet")
