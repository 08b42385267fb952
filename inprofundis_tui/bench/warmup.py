"""Warm-up run time against error: for each warm-up method and budget, the seconds spent and how
far the world still is from rest.

For one generated (unsettled) cave per size:
- the *reference* is the world the ordinary ticks settle to: ``settle_until_rest`` on a copy
  with no tick budget (a time cap keeps the full run bounded; ``reference_at_rest`` says whether
  it got there);
- each method runs on its own copy: ``ticks`` (method 1) for N ticks, ``until_rest`` (method 2)
  under a time budget, ``fast`` (method 3) with no ticks (placement only) and until at rest;
- the error is measured twice: ``changing`` = cells one more tick would change (0 = at rest),
  and ``misplaced`` = water units not where the reference has them (sum of the positive part of
  the difference, so each misplaced unit counts once), also as a share of all water.

The fast settle ends at *a* rest state, not the very one ordinary ticks reach (they leave thin
films on ledges and fill basins in a different order); ``misplaced`` shows that difference.

``warmup_table(quick)`` returns the records; ``format_table`` prints them; run
``python -m inprofundis_tui.bench.warmup [--full]`` to see it.
"""

from __future__ import annotations

import time

import numpy as np

from inprofundis_tui.generation.caves import generate_cave
from inprofundis_tui.generation.settle import settle_fast, settle_ticks, settle_until_rest
from inprofundis_tui.simulation.engine import Simulator, compile_kernels

SEED = 1
QUICK_SIZES = ((256, 128), (1024, 512))
FULL_SIZES = QUICK_SIZES + ((4096, 2048),)
#: Reference runs stop after this many seconds (quick, full) even if not yet at rest.
REFERENCE_CAP = (60.0, 300.0)
#: Tick budgets expected to take longer than this (from the reference run's pace) are skipped.
MAX_BUDGET_SECONDS = 60.0


def _changing(world) -> int:
    """Cells one more tick would change (on a copy: the measured world is left as it is)."""
    return int(Simulator(world.copy()).step(1)[0])


def misplaced_units(water, reference_water) -> int:
    """Water units not where the reference has them: the positive part of the difference, so
    each misplaced unit counts once (arrays of the same shape; also used by bench/region.py)."""
    diff = water.astype(np.int64) - reference_water.astype(np.int64)
    return int(diff[diff > 0].sum())


def _misplaced(world, reference) -> int:
    return misplaced_units(world.water, reference.water)


def _record(size, method, budget, report, world, reference, ref_at_rest) -> dict:
    total = world.total_water()
    misplaced = _misplaced(world, reference)
    changing = _changing(world)
    return {
        "width": size[0],
        "height": size[1],
        "method": method,
        "budget": budget,
        "seconds": round(report.seconds, 4),
        "ticks": report.ticks,
        "rest_tick": report.rest_tick,  # the first tick that changed nothing, if one did
        "changing": changing,
        "misplaced": misplaced,
        "misplaced_share": round(misplaced / total, 6) if total else 0.0,
        "at_rest": changing == 0,
        "water": total,
        "reference_at_rest": ref_at_rest,
    }


def _warm_jit() -> None:
    compile_kernels()
    settle_fast(generate_cave(0, 80, 24))  # the generator's and the placement's kernels


def warmup_table(quick: bool = True) -> list[dict]:
    """Records for each warm-up method and budget (see the module doc)."""
    _warm_jit()
    sizes = QUICK_SIZES if quick else FULL_SIZES
    tick_budgets = (10, 100, 1000) if quick else (10, 100, 1000, 10000)
    records: list[dict] = []
    for size in sizes:
        start = generate_cave(SEED, size[0], size[1])
        reference = start.copy()
        cap = REFERENCE_CAP[0 if quick else 1]
        ref_report = settle_until_rest(reference, max_seconds=cap)
        ref_at_rest = ref_report.at_rest
        second_scale = max(size[0] * size[1] / (1024 * 512), 1.0)
        time_budgets = tuple(round(b * second_scale, 3) for b in (0.1, 0.5, 2.0))

        pace = ref_report.seconds / max(ref_report.ticks, 1)
        for n in tick_budgets:
            if ref_at_rest and n > ref_report.ticks:
                continue  # past rest: the same as the reference run
            if n * pace > MAX_BUDGET_SECONDS:
                continue
            w = start.copy()
            records.append(_record(size, "ticks", f"{n} ticks", settle_ticks(w, n), w,
                                   reference, ref_at_rest))
        for b in time_budgets:
            if b >= ref_report.seconds:
                continue
            w = start.copy()
            records.append(_record(size, "until_rest", f"{b:g} s",
                                   settle_until_rest(w, max_seconds=b), w, reference, ref_at_rest))
        records.append(_record(size, "until_rest", "none" if ref_at_rest else f"{cap:g} s",
                               ref_report, reference, reference, ref_at_rest))
        w = start.copy()
        records.append(_record(size, "fast", "placement only", settle_fast(w, max_ticks=0), w,
                               reference, ref_at_rest))
        w = start.copy()
        records.append(_record(size, "fast", "none", settle_fast(w), w, reference, ref_at_rest))
    return records


def format_table(records: list[dict]) -> str:
    """A Markdown table of the records."""
    head = ("| size | method | budget | seconds | ticks | changing | misplaced units | share |"
            " at rest |")
    rule = "|---|---|---|---:|---:|---:|---:|---:|---|"
    rows = [head, rule]
    for r in records:
        ref = "" if r["reference_at_rest"] else " (ref. not at rest)"
        rows.append(
            f"| {r['width']}x{r['height']} | {r['method']} | {r['budget']} | {r['seconds']:.3f} |"
            f" {r['ticks']} | {r['changing']} | {r['misplaced']}{ref} |"
            f" {100 * r['misplaced_share']:.2f}% | {'yes' if r['at_rest'] else 'no'} |"
        )
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    import sys

    args = sys.argv[1:] if argv is None else argv
    t = time.perf_counter()
    records = warmup_table(quick="--full" not in args)
    print(format_table(records))
    print(f"\n({time.perf_counter() - t:.1f} s, seed {SEED})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
