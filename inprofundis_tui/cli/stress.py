"""``inprofundis stress``: random worlds checked after every tick; one JSON line (SPEC 4).

Exit status 0 when no invariant was violated, 1 when one was (the JSON names the first: its
world, tick and cell), 2 for bad arguments.  ``--inject-fault`` adds a unit of water (of oil,
in a material world) to one world mid-run, so a run that reports nothing is known to be able
to report something.  ``--kinds`` keeps to some world kinds (``simulation/stress.py``).
"""

from __future__ import annotations

import json

from inprofundis_tui.cli.errors import CliError, nonneg_int

MAX_SECONDS = 24 * 3600
#: The kinds ``simulation.stress.fault_for`` injects a fault into (small water worlds, and
#: material worlds but the tiny ones); tests/test_stress.py checks the two agree.  A run with
#: --inject-fault keeps going until the fault was injected, so without one of these it would
#: never end.
FAULT_KINDS = ("small", "msmall", "mbig")


def seconds_arg(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise CliError(f"--seconds must be a number, got {text!r}") from None
    if not 0 <= value <= MAX_SECONDS:  # also rejects nan
        raise CliError(f"--seconds must be between 0 and {MAX_SECONDS}, got {text}")
    return value


def kinds_arg(text: str) -> tuple[str, ...]:
    from inprofundis_tui.simulation.stress import KINDS

    kinds = tuple(k for k in text.split(",") if k)
    unknown = [k for k in kinds if k not in KINDS]
    if unknown or not kinds:
        raise CliError(f"--kinds: unknown kind {','.join(unknown) or text!r} (choose from "
                       f"{', '.join(dict.fromkeys(KINDS))})")
    return kinds


def add_parser(sub, help_text: str) -> None:
    p = sub.add_parser("stress", help=help_text, description=help_text)
    p.add_argument("--seconds", type=seconds_arg, default=10.0,
                   help="how long to keep checking new worlds (default 10)")
    p.add_argument("--seed", type=nonneg_int("--seed"), default=0,
                   help="seed of the world generator (default 0)")
    p.add_argument("--inject-fault", action="store_true",
                   help="corrupt one world mid-run: the run must report it and exit 1")
    p.add_argument("--kinds", type=kinds_arg, default=None,
                   help="only these world kinds, comma-separated (default: all of "
                        "tiny,small,big water-only and mtiny,msmall,mbig with every material)")


def run(args) -> int:
    from inprofundis_tui.simulation.stress import stress

    if args.inject_fault and args.kinds is not None and not set(args.kinds) & set(FAULT_KINDS):
        raise CliError(f"--inject-fault needs one of the kinds {', '.join(FAULT_KINDS)} in "
                       f"--kinds (got {','.join(args.kinds)}): only those take the fault")
    kw = {} if args.kinds is None else {"kinds": args.kinds}
    summary = stress(args.seconds, seed=args.seed, inject_fault=args.inject_fault, **kw)
    print(json.dumps(summary, sort_keys=True))
    return 1 if summary["violations"] else 0
