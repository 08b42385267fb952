"""Small timing helpers shared by the benchmark tables: medians with min-max, a memory floor."""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass

import numpy as np


@dataclass
class Timing:
    median: float
    lo: float
    hi: float
    n: int

    @classmethod
    def of(cls, samples: list[float]) -> "Timing":
        return cls(statistics.median(samples), min(samples), max(samples), len(samples))


def repeat(fn, repeats: int) -> Timing:
    """Median of ``repeats`` runs of ``fn()``."""
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return Timing.of(out)


def memory_floor(cells: int, repeats: int = 15) -> Timing:
    """Seconds for numpy ``count_nonzero`` over ``cells`` uint8 cells: a memory-scan floor."""
    a = np.zeros(cells, np.uint8)
    a[:: 97] = 1
    np.count_nonzero(a)
    return repeat(lambda: np.count_nonzero(a), repeats)
