"""``inprofundis bench``: print the benchmark tables (``--json FILE`` also writes the records).

Tables: the engine (numba and pure Python, flowing cave and the same cave at rest, ratio to a
memory-scan floor), the warm start of ``inprofundis sim``, the warm-up methods' run time against
error (generation), and the terminal app's frame costs.  ``--quick`` keeps it under ~30 s.
Speed targets are checked here, not by timed tests: these machines are shared and noisy.
"""

from __future__ import annotations

import json
import os
import platform
import time
from pathlib import Path

from inprofundis_tui.cli.errors import CliError

TABLES = ("engine", "warm", "warmup", "app")


def add_parser(sub, help_text: str) -> None:
    p = sub.add_parser("bench", help=help_text, description=help_text)
    p.add_argument("--quick", action="store_true", help="small scenes only (under ~30 s)")
    p.add_argument("--json", dest="json_path", default=None, help="also write the records here")
    p.add_argument("--only", default=None, help=f"comma-separated subset of: {', '.join(TABLES)}")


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

    from inprofundis_tui.bench import engine as E

    records: list[dict] = []
    t_start = time.perf_counter()
    info = machine()
    print(f"machine: {info['cpus']} cpus, {info['machine']}, Python {info['python']}"
          f"{'  (--quick)' if args.quick else ''}")
    if "engine" in only:
        rec = E.engine_table(args.quick)
        records += rec
        print("\n## Engine (numba one thread unless noted; level rules)\n")
        print(E.format_engine(rec))
    if "warm" in only:
        rec = E.warm_start_table()
        records += rec
        print("\n## Warm start (whole process, JIT cache filled)\n")
        print(E.format_warm(rec))
    if "warmup" in only:
        try:
            from inprofundis_tui.bench import warmup as WU
        except ImportError:
            WU = None
        if WU is not None:
            rec = WU.warmup_table(args.quick)
            records += rec
            print("\n## Warm-up: run time against error\n")
            print(WU.format_table(rec))
    if "app" in only:
        try:
            from inprofundis_tui.bench import app as AP
        except ImportError:
            AP = None
        if AP is not None:
            rec = AP.app_table(args.quick)
            records += rec
            print("\n## Terminal app\n")
            print(AP.format_app(rec) if hasattr(AP, "format_app") else _generic(rec))
    print(f"\n(bench took {time.perf_counter() - t_start:.1f} s)")
    if args.json_path:
        payload = dict(machine=info, quick=args.quick, records=records)
        Path(args.json_path).write_text(json.dumps(payload, indent=1) + "\n", encoding="utf-8")
    return 0


def _generic(records: list[dict]) -> str:
    if not records:
        return "(no records)"
    keys = [k for k in records[0] if k != "table"]
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in records:
        cells = []
        for k in keys:
            v = r.get(k, "")
            cells.append(f"{v:.4g}" if isinstance(v, float) else str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
