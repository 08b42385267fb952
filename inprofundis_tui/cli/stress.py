"""``inprofundis stress``: random worlds checked after every tick; one JSON line (SPEC 4).

Exit status 0 when no invariant was violated, 1 when one was (the JSON names the first: its
world, tick and cell), 2 for bad arguments.  ``--inject-fault`` adds a unit of water to one
world mid-run, so a run that reports nothing is known to be able to report something.
"""

from __future__ import annotations

import json

from inprofundis_tui.cli.errors import CliError, nonneg_int

MAX_SECONDS = 24 * 3600


def seconds_arg(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise CliError(f"--seconds must be a number, got {text!r}") from None
    if not 0 <= value <= MAX_SECONDS:  # also rejects nan
        raise CliError(f"--seconds must be between 0 and {MAX_SECONDS}, got {text}")
    return value


def add_parser(sub, help_text: str) -> None:
    p = sub.add_parser("stress", help=help_text, description=help_text)
    p.add_argument("--seconds", type=seconds_arg, default=10.0,
                   help="how long to keep checking new worlds (default 10)")
    p.add_argument("--seed", type=nonneg_int("--seed"), default=0,
                   help="seed of the world generator (default 0)")
    p.add_argument("--inject-fault", action="store_true",
                   help="corrupt one world mid-run: the run must report it and exit 1")


def run(args) -> int:
    from inprofundis_tui.simulation.stress import stress

    summary = stress(args.seconds, seed=args.seed, inject_fault=args.inject_fault)
    print(json.dumps(summary, sort_keys=True))
    return 1 if summary["violations"] else 0
