"""``inprofundis sim LEVEL``: run a level headless and print a one-line JSON summary (SPEC 4)."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

from inprofundis_tui.cli.errors import CliError, choice, nonneg_int, positive_int
from inprofundis_tui.core.levelfile import write_level
from inprofundis_tui.core.npzfile import read_world, write_npz
from inprofundis_tui.simulation.engine import DEFAULT_ENGINE, DEFAULT_RULES, ENGINES, RULESETS

OUT_SUFFIXES = (".txt", ".npz")
MAX_TICKS = 10**9


def add_parser(sub, help_text: str) -> None:
    p = sub.add_parser("sim", help=help_text, description=help_text)
    p.add_argument("level", help="level file (SPEC section 3) or a world written by --out FILE.npz")
    p.add_argument("--ticks", type=nonneg_int("--ticks"), default=100)
    p.add_argument("--rules", type=choice("rules", RULESETS), default=DEFAULT_RULES)
    p.add_argument("--seed", type=nonneg_int("--seed"), default=None,
                   help="seed of the tick hash (default: the level's own, else 0)")
    p.add_argument("--engine", type=choice("engine", ENGINES), default=DEFAULT_ENGINE)
    p.add_argument("--out", default=None, help="write the final world: FILE.txt or FILE.npz")
    p.add_argument("--threads", type=positive_int("--threads"), default=None,
                   help="threads (SPEC 10; default: every core).  Water-only worlds (any "
                        "ruleset) run several ticks at once, bit-identical; "
                        "other scenes run one thread: the JSON's threads_used says which")


def check_out_path(out: str) -> Path:
    p = Path(out)
    if p.suffix.lower() not in OUT_SUFFIXES:
        raise CliError(f"{out}: --out must end in .txt or .npz")
    if p.is_dir():
        raise CliError(f"{out}: is a directory")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise CliError(f"{out}: folder {parent} does not exist")
    return p


def ledger(start: dict, end: dict, made) -> dict:
    """SPEC 7: per fluid, start + created - destroyed == end (checked here, not assumed)."""
    from inprofundis_tui.core import materials as M

    out = {}
    for f, name in enumerate(M.FLUID_NAMES):
        created, destroyed = int(made[f, 0]), int(made[f, 1])
        if start[name] + created - destroyed != end[name]:
            raise RuntimeError(f"ledger broken for {name}: {start[name]} + {created} - "
                               f"{destroyed} != {end[name]}")
        out[name] = {"start": start[name], "created": created, "destroyed": destroyed,
                     "end": end[name]}
    return out


def run(args) -> int:
    if args.threads is not None and args.threads < 1:
        raise CliError(f"--threads must be at least 1, got {args.threads}")
    if args.ticks > MAX_TICKS:
        raise CliError(f"--ticks must be at most {MAX_TICKS}, got {args.ticks}")
    out = check_out_path(args.out) if args.out else None
    world = read_world(args.level)  # LevelError -> one line, exit 2, nothing written
    if args.seed is not None:
        world.seed = args.seed

    from inprofundis_tui.simulation.engine import Simulator, compile_kernels

    units_start = world.units()
    threads = args.threads if args.threads is not None else (os.cpu_count() or 1)
    sim = Simulator(world, rules=args.rules, engine=args.engine, threads=threads)
    if args.engine == "numba":
        compile_kernels()  # JIT (or cache load) is start-up, not simulation time
    t0 = time.perf_counter()
    per_tick = sim.step(args.ticks, count="last")
    seconds = time.perf_counter() - t0
    changed = int(per_tick[-1]) if args.ticks else 0

    if out is not None:
        try:
            if out.suffix.lower() == ".npz":
                write_npz(world, out)
            else:
                write_level(world, out)
        except OSError as e:
            raise CliError(f"{out}: cannot write: {e.strerror or e}") from None
        except ValueError as e:  # format_level refuses a world it could not give back
            raise CliError(f"{out}: cannot write this world as a level file: {e} "
                           f"(FILE.npz holds any world)") from None
    summary = {
        "ticks": args.ticks,
        "seconds": round(seconds, 6),
        "water": world.total_water(),
        "changed": changed,
        "rules": args.rules,
        "engine": args.engine,
        "width": world.width,
        "height": world.height,
        "seed": world.seed,
        "at_rest": changed == 0 if args.ticks else None,  # unknown when no tick ran
        "hash": world.state_hash(),
        # Threads: asked for, and actually used (``Simulator.wave_threads``: 1 whenever the
        # scene, the rules or the engine run one thread).  The result is the same for every N.
        "threads": threads,
        "threads_used": sim.threads_used if args.ticks else 1,
        "units": world.units(),
        "ledger": ledger(units_start, world.units(), sim.ledger),
    }
    print(json.dumps(summary))
    return 0
