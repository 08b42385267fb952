"""Benchmark scenes: deterministic worlds built from a seed, independent of the cave generator's
version (so the stress scene stays the same while generation evolves).

``flowing_cave`` ("flood" in the tables) is a cave whose upper part is poured full of water just
released: a stress scene far wetter than any generated cave.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.generation.cellular import RULE_45, smooth


def flowing_cave(width: int, height: int, seed: int = 1, water_fraction: float = 0.35) -> World:
    """A cave of open chambers with water filling the open cells of its upper part."""
    rng = np.random.Generator(np.random.PCG64(seed))
    open_ = (rng.random((height, width)) >= 0.45).astype(np.uint8)
    open_ = smooth(open_, RULE_45, 5) != 0  # the classic 4-5 rule, outside counts as rock
    world = World.empty(width, height, seed=seed)
    world.mat[~open_] = M.ROCK
    rows = np.arange(height)[:, None]
    upper = rows < int(height * water_fraction * 1.4)
    fill = open_ & upper & (rng.random((height, width)) < 0.8)
    world.water[fill] = rng.integers(1, M.CAPACITY + 1, size=int(fill.sum()), dtype=np.uint8)
    return world
