"""Benchmark scenes: deterministic worlds built from a seed, independent of the cave generator's
version (so the stress scene stays the same while generation evolves).

``flowing_cave`` ("flood" in the tables) is a cave whose upper part is poured full of water just
released: a stress scene far wetter than any generated cave.  ``wet_cave`` ("wet 4-5 cave" in the tables) is the wet
scene of issues 8 and 9: the same kind of 4-5 cave with about a fifth of its open cells, spread
over the whole cave, holding 1..8 units each, unsettled.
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


def wet_cave(width: int, height: int, seed: int = 1, wet_share: float = 0.2) -> World:
    """A 4-5-rule random cave (random fill, then five steps of the 4-5 smoothing rule) with
    about ``wet_share`` of its open cells, anywhere in the cave, holding 1..8 units of water
    (uniform, seeded) -- "a flowing cave with a fifth of its open cells wet" (issues 8, 9)."""
    rng = np.random.Generator(np.random.PCG64(seed))
    open_ = (rng.random((height, width)) >= 0.45).astype(np.uint8)
    open_ = smooth(open_, RULE_45, 5) != 0
    world = World.empty(width, height, seed=seed)
    world.mat[~open_] = M.ROCK
    fill = open_ & (rng.random((height, width)) < wet_share)
    world.water[fill] = rng.integers(1, M.CAPACITY + 1, size=int(fill.sum()), dtype=np.uint8)
    return world


def with_oil_and_lava(world: World, seed: int = 1, oil_share: float = 1 / 3,
                      lava_share: float = 0.05) -> World:
    """A copy of ``world`` with about ``oil_share`` of its water cells turned wholly into oil
    and ``lava_share`` of them into lava (seeded; the fluids then sort themselves by density)."""
    out = world.copy()
    rng = np.random.Generator(np.random.PCG64(seed))
    wet = out.water > 0
    roll = rng.random(out.water.shape)
    to_oil = wet & (roll < oil_share)
    to_lava = wet & (roll >= oil_share) & (roll < oil_share + lava_share)
    out.oil[to_oil] = out.water[to_oil]
    out.lava[to_lava] = out.water[to_lava]
    out.water[to_oil | to_lava] = 0
    return out


def with_every_material(world: World, seed: int = 1) -> World:
    """A copy of ``world`` holding every material and fluid, seeded -- the "living cave".

    Oil and lava as in ``with_oil_and_lava``; of the dry air cells 2% become sand, 0.5%
    boulders, 1% wood and 0.2% torches (fire with timer 0: it burns until water reaches it, so
    the scene keeps a fire); air cells beside rock become moss (3%); a tenth of the rock turns
    to dirt; 4% of the open cells get 6 units of cave gas and 3% 5 units of steam; one player
    cell.  Every pass runs on every tick."""
    out = with_oil_and_lava(world, seed=seed)
    rng = np.random.Generator(np.random.PCG64(seed + 1))
    roll = rng.random(out.mat.shape)
    rock = out.mat == M.ROCK
    air = out.mat == M.AIR
    dry = air & (out.liquid_total() == 0)
    beside_rock = np.zeros_like(rock)
    beside_rock[1:] |= rock[:-1]
    beside_rock[:-1] |= rock[1:]
    beside_rock[:, 1:] |= rock[:, :-1]
    beside_rock[:, :-1] |= rock[:, 1:]
    for mat, lo, hi in ((M.SAND, 0.0, 0.02), (M.BOULDER, 0.02, 0.025), (M.WOOD, 0.025, 0.035),
                        (M.FIRE, 0.035, 0.037)):
        out.mat[dry & (roll >= lo) & (roll < hi)] = mat
    out.mat[air & ~dry & beside_rock & (roll < 0.03)] = M.MOSS  # damp walls grow moss
    out.mat[dry & beside_rock & (roll >= 0.04) & (roll < 0.07)] = M.MOSS
    out.mat[rock & (roll < 0.1)] = M.DIRT
    open_ = ~out.solid
    roll2 = rng.random(out.mat.shape)
    out.gas[open_ & (roll2 < 0.04)] = 6
    out.steam[open_ & (roll2 >= 0.04) & (roll2 < 0.07)] = 5
    ys, xs = np.nonzero(dry & (out.mat == M.AIR) & (out.gas_total() == 0))
    if len(ys):
        out.mat[ys[len(ys) // 2], xs[len(ys) // 2]] = M.PLAYER
    out.validate()
    return out


def water_only(world: World) -> World:
    """The same cave with rock, dirt and water only -- what generated caves held before the
    other materials (generator 1): wood back to rock (it was carved from rock), sand,
    boulders, moss and fire to air, the other fluids removed.  Keeps the water kernel's own
    fast path measurable on a generated cave."""
    from inprofundis_tui.core import materials as M
    from inprofundis_tui.core.world import FLUID_LAYERS

    w = world.copy()
    w.mat[w.mat == M.WOOD] = M.ROCK
    for m in (M.SAND, M.BOULDER, M.MOSS, M.FIRE, M.PLAYER):
        w.mat[w.mat == m] = M.AIR
    for f in range(M.NFLUID):
        if f != M.WATER:
            w.cells[FLUID_LAYERS[f]] = 0
    w.timer[...] = 0
    return w
