"""``inprofundis sim LEVEL``: run a level headless and print a one-line JSON summary (SPEC 4)."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from inprofundis_tui.cli.errors import CliError, choice, nonneg_int
from inprofundis_tui.core.levelfile import atomic_write_bytes, read_level, write_level
from inprofundis_tui.simulation.engine import DEFAULT_ENGINE, DEFAULT_RULES, ENGINES, RULESETS

OUT_SUFFIXES = (".txt", ".npz")
MAX_TICKS = 10**9


def add_parser(sub, help_text: str) -> None:
    p = sub.add_parser("sim", help=help_text, description=help_text)
    p.add_argument("level", help="level file (SPEC section 3)")
    p.add_argument("--ticks", type=nonneg_int("--ticks"), default=100)
    p.add_argument("--rules", type=choice("rules", RULESETS), default=DEFAULT_RULES)
    p.add_argument("--seed", type=nonneg_int("--seed"), default=None,
                   help="seed of the tick hash (default: the level's own, else 0)")
    p.add_argument("--engine", type=choice("engine", ENGINES), default=DEFAULT_ENGINE)
    p.add_argument("--out", default=None, help="write the final world: FILE.txt or FILE.npz")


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


def write_npz(world, path: Path) -> None:
    """The final world as numpy arrays (SPEC 4: at least ``water`` and ``solid``), atomically."""
    import io

    from inprofundis_tui.core import materials as M

    buf = io.BytesIO()
    np.savez_compressed(
        buf,
        water=world.water,
        solid=M.MATERIALS["solid"][world.mat],
        mat=world.mat,
        flags=world.flags,
        tick=np.int64(world.tick),
    )
    atomic_write_bytes(path, buf.getvalue())


def run(args) -> int:
    if args.ticks > MAX_TICKS:
        raise CliError(f"--ticks must be at most {MAX_TICKS}, got {args.ticks}")
    out = check_out_path(args.out) if args.out else None
    world = read_level(args.level)  # LevelError -> one line, exit 2, nothing written
    if args.seed is not None:
        world.seed = args.seed

    from inprofundis_tui.simulation.engine import Simulator, compile_kernels

    sim = Simulator(world, rules=args.rules, engine=args.engine)
    if args.engine == "numba":
        compile_kernels()  # JIT (or cache load) is start-up, not simulation time
    t0 = time.perf_counter()
    per_tick = sim.step(args.ticks)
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
    }
    print(json.dumps(summary))
    return 0
