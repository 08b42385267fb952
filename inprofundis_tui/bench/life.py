"""Life benchmark: the article's two ways of updating every cell "at once", on one thread.

A 1024x1024 random soup (density 1/2, seed 1: ``simulation.life.random_soup``; the full run
adds 4096x4096) with a dead border and on a torus, run by three kernels that share the same eight-cells-a-word arithmetic
(so the table compares the tricks, not two levels of care):
- in place with placeholders, the two bits swapping roles each tick (``LifeBoard``, what
  ``inprofundis life`` runs);
- in place with placeholders and the article's fix-up pass after each tick (``FixupBoard``);
- the plain double-buffered kernel (``DoubleBufferedBoard``).
Cell-updates/s counts every cell once per tick (W x H x ticks / s).  The kernels' boards must be
equal after the same ticks (the run stops otherwise), so a fast wrong kernel cannot appear.
"""

from __future__ import annotations

import time

import numpy as np

from inprofundis_tui.bench.timing import Timing
from inprofundis_tui.simulation.life import (
    DoubleBufferedBoard,
    FixupBoard,
    LifeBoard,
    compile_kernels,
    random_soup,
)

SIZE = 1024
TARGET = 1e9  # cell-updates/s on one thread (the project's issue)
KERNELS = (
    ("in place, placeholders, phase swap", LifeBoard),
    ("in place, placeholders, fix-up pass", FixupBoard),
    ("double-buffered", DoubleBufferedBoard),
)


class LifeMismatch(AssertionError):
    pass


def _one_sample(cls, soup, wrap, ticks):
    b = cls(soup, wrap=wrap)
    t0 = time.perf_counter()
    b.step(ticks)
    return (time.perf_counter() - t0) / ticks, b.board()


def life_table(quick: bool) -> list[dict]:
    compile_kernels()
    # (size, ticks, repeats): 1024x1024 is the target's board (1 MiB, fits this machine's L2);
    # the full run adds 4096x4096 (16 MiB a grid), where memory traffic starts to count.
    runs = [(SIZE, 50, 5)] if quick else [(SIZE, 200, 9), (4096, 20, 5)]
    records = []
    for size, ticks, repeats in runs:
        soup = random_soup(size, size, seed=1)
        for wrap in (False, True):
            records += _compare(soup, wrap, ticks, repeats)
    return records


def _compare(soup, wrap, ticks, repeats) -> list[dict]:
    h, w = soup.shape
    samples = {name: [] for name, _ in KERNELS}
    boards = {}
    # The kernels take turns, sample by sample, so a burst of load from the machine's other
    # users falls on all of them alike and the ratios stay meaningful.
    for _ in range(repeats):
        for name, cls in KERNELS:
            seconds, boards[name] = _one_sample(cls, soup, wrap, ticks)
            samples[name].append(seconds)
    first = boards[KERNELS[0][0]]
    if not all(np.array_equal(first, b) for b in boards.values()):
        raise LifeMismatch(f"the kernels disagree after {ticks} ticks (wrap={wrap})")
    records = []
    for name, _ in KERNELS:
        timing = Timing.of(samples[name])
        records.append(dict(
            table="life",
            kernel=name,
            border="torus (--wrap)" if wrap else "dead",
            width=w,
            height=h,
            ticks=ticks,
            ms_per_tick=timing.median * 1e3,
            ms_min=timing.lo * 1e3,
            ms_max=timing.hi * 1e3,
            cells_per_s=w * h / timing.median,
            meets_target=w * h / timing.median >= TARGET,
            population=int(np.count_nonzero(boards[name])),
            repeats=timing.n,
        ))
    return records


def format_life(records: list[dict]) -> str:
    lines = [
        f"| kernel | border | size | ms/tick median (min-max) | cell-updates/s | >= {TARGET:.0e} |"
        " population after |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in records:
        if r["table"] != "life":
            continue
        lines.append(
            f"| {r['kernel']} | {r['border']} | {r['width']}x{r['height']} | "
            f"{r['ms_per_tick']:.3f} ({r['ms_min']:.3f}-{r['ms_max']:.3f}) | "
            f"{r['cells_per_s']:.3g} | {'yes' if r['meets_target'] else 'NO'} | "
            f"{r['population']} ({r['ticks']} ticks) |"
        )
    return "\n".join(lines)
