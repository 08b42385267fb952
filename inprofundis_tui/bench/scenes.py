"""Benchmark scenes: deterministic worlds built from a seed (no dependency on the generator).

``flowing_cave`` is a cave whose water was just released high up: most of the world is rock or
air, a good part holds moving water.  ``resting_cave`` is the same cave stepped to rest.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World


def _smooth(rock: np.ndarray, rounds: int) -> np.ndarray:
    for _ in range(rounds):
        p = np.pad(rock, 1, constant_values=True).astype(np.int8)
        n = sum(
            p[1 + dy : p.shape[0] - 1 + dy, 1 + dx : p.shape[1] - 1 + dx]
            for dy in (-1, 0, 1)
            for dx in (-1, 0, 1)
        )
        rock = n >= 5  # the classic 4-5 rule (counting the cell itself)
    return rock


def flowing_cave(width: int, height: int, seed: int = 1, water_fraction: float = 0.35) -> World:
    """A cave of open chambers with water filling the open cells of its upper part."""
    rng = np.random.Generator(np.random.PCG64(seed))
    rock = rng.random((height, width)) < 0.45
    rock = _smooth(rock, 5)
    world = World.empty(width, height, seed=seed)
    world.mat[rock] = M.ROCK
    open_ = ~rock
    rows = np.arange(height)[:, None]
    upper = rows < int(height * water_fraction * 1.4)
    fill = open_ & upper & (rng.random((height, width)) < 0.8)
    world.water[fill] = rng.integers(1, M.CAPACITY + 1, size=int(fill.sum()), dtype=np.uint8)
    return world
