"""``inprofundis bench``: print the benchmark tables (``--json FILE`` also writes the records).

Tables: the engine (numba and pure Python, flowing cave and the same cave at rest, ratio to a
memory-scan floor), the warm start of ``inprofundis sim``, the warm-up methods' run time against
error (generation), pressure's run time against error (with a text plot; ``--plot DIR`` also
writes DIR/pressure.svg), the terminal app's frame costs, and one thread against two
(``threads``: the wavefront across ticks).  ``--quick`` keeps it under ~30 s.
Speed targets are checked here, not by timed tests: these machines are shared and noisy.
"""

from __future__ import annotations

import importlib
import json
import os
import platform
import time
from pathlib import Path

from inprofundis_tui.cli.errors import CliError

TABLES = ("engine", "warm", "warmup", "pressure", "app", "life", "region", "game", "partial",
          "threads")


def add_parser(sub, help_text: str) -> None:
    p = sub.add_parser("bench", help=help_text, description=help_text)
    p.add_argument("--quick", action="store_true", help="small scenes only (under ~30 s)")
    p.add_argument("--json", dest="json_path", default=None, help="also write the records here")
    p.add_argument("--only", default=None, help=f"comma-separated subset of: {', '.join(TABLES)}")
    p.add_argument("--plot", dest="plot_dir", default=None, metavar="DIR",
                   help="also draw the pressure table's curves into DIR/pressure.svg")


def machine() -> dict:
    return dict(
        python=platform.python_version(),
        machine=platform.machine(),
        processor=platform.processor() or platform.machine(),
        cpus=os.cpu_count(),
        system=platform.system(),
    )


def run(args) -> int:
    only = set(TABLES)
    if args.only:
        only = {t.strip() for t in args.only.split(",") if t.strip()}
        unknown = only - set(TABLES)
        if unknown:
            raise CliError(f"unknown table {sorted(unknown)[0]!r} (choose from {', '.join(TABLES)})")
    if args.json_path:
        out = Path(args.json_path)
        if out.is_dir() or not (out.parent if str(out.parent) else Path(".")).is_dir():
            raise CliError(f"{args.json_path}: cannot write the records there")

    plot_dir = None
    if args.plot_dir is not None:
        plot_dir = Path(args.plot_dir)
        if plot_dir.exists() and not plot_dir.is_dir():
            raise CliError(f"{args.plot_dir}: not a directory")
        try:
            plot_dir.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise CliError(f"{args.plot_dir}: cannot create the directory ({e.strerror})") from None
        if "pressure" not in only:
            only.add("pressure")  # the plot draws the pressure table's curves

    from inprofundis_tui.bench import engine as E

    records: list[dict] = []
    t_start = time.perf_counter()
    info = machine()
    print(f"machine: {info['cpus']} cpus, {info['machine']}, Python {info['python']}"
          f"{'  (--quick)' if args.quick else ''}")
    if "engine" in only:
        rec = E.engine_table(args.quick)
        records += rec
        print("\n## Engine (numba one thread unless noted; level and pressure rules)\n")
        print(E.format_engine(rec))
    if "warm" in only:
        rec = E.warm_start_table()
        records += rec
        print("\n## Warm start (whole process, JIT cache filled)\n")
        print(E.format_warm(rec))
    # Tables of the other packages: (name, module, table function, formatter, heading).
    optional = (
        ("warmup", "inprofundis_tui.bench.warmup", "warmup_table", "format_table",
         "Warm-up: run time against error"),
        ("pressure", "inprofundis_tui.bench.pressure", "pressure_table", "format_table",
         "Pressure: run time against error"),
        ("app", "inprofundis_tui.bench.app", "app_table", "format_app", "Terminal app"),
        ("life", "inprofundis_tui.bench.life", "life_table", "format_life",
         "Life: random soup, in place (placeholders) vs double-buffered, one thread"),
        ("region", "inprofundis_tui.bench.region", "region_table", "format_table",
         "Region mode: the view plus a margin simulated, the rest frozen (run time against error)"),
        ("game", "inprofundis_tui.bench.game", "game_table", "format_game", "The game"),
        ("partial", "inprofundis_tui.bench.partial", "partial_table", "format_table",
         "Partial ticks: the longest lock hold, whole ticks vs a tick in pieces"),
        ("threads", "inprofundis_tui.bench.threads", "threads_table", "format_table",
         "Threads: step(n) on one thread vs two (the wavefront across ticks): the flood, the wet "
         "cave, numba"),
    )
    for name, modname, table_fn, format_fn, heading in optional:
        if name not in only:
            continue
        mod = importlib.import_module(modname)
        rec = getattr(mod, table_fn)(args.quick)
        records += rec
        print(f"\n## {heading}\n")
        print(getattr(mod, format_fn)(rec))
        if name == "pressure":
            print()
            print(mod.text_plot(rec))
            if plot_dir is not None:
                print(f"\nwrote {mod.write_svg(rec, plot_dir / 'pressure.svg')}")
    print(f"\n(bench took {time.perf_counter() - t_start:.1f} s)")
    if args.json_path:
        payload = dict(machine=info, quick=args.quick, records=records)
        Path(args.json_path).write_text(json.dumps(payload, indent=1) + "\n", encoding="utf-8")
    return 0

