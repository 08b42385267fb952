"""Depths: the cave of each depth, from the game's seed and the depth, through one function.

``cave_for_depth`` is the only place the game asks generation for a world, so what deeper caves
hold (more water, lava, gas: ``generation``'s ``depth`` mix) changes there without the game.
Depth 1 of seed S is exactly ``inprofundis generate --seed S`` at the same size.
"""

from __future__ import annotations

from inprofundis_tui.core import hashing
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World

#: Purpose tags of the game's own counter-hash streams (distinct from the kernels' 1-59).
PURPOSE_DEPTH_SEED = 70
PURPOSE_TREASURE = 71
#: Generation's deepest mix; deeper depths reuse it (the game may go on below it).
GEN_MAX_DEPTH = 50


def depth_seed(seed: int, depth: int) -> int:
    """The generation seed of ``depth`` (depth 1 is the game's seed itself)."""
    if depth <= 1:
        return int(seed)
    from inprofundis_tui.simulation.engine import seed32

    return hashing.hash5(seed32(seed), depth, 0, 0, PURPOSE_DEPTH_SEED)


def cave_for_depth(seed: int, depth: int, size: tuple[int, int], progress=None) -> World:
    """A pre-settled cave for ``depth`` (``generation.settle.make_cave``)."""
    from inprofundis_tui.generation.settle import make_cave

    w, h = size
    return make_cave(depth_seed(seed, depth), w, h, depth=min(depth, GEN_MAX_DEPTH), settle=True,
                     progress=progress)


def place_treasure(world: World, seed: int, depth: int, avoid=()) -> dict[tuple[int, int], int]:
    """Treasure of a depth: positions and values, a pure function of (world, seed, depth).

    Treasure is the game's, not the world's (no cell material): it lies on open, dry cells
    with a solid floor, and stays where it is if sand or water later covers it (dig or swim
    to it).  Deeper: more pieces, worth more.
    """
    import numpy as np

    from inprofundis_tui.simulation.engine import seed32

    mat = world.mat
    H, W = mat.shape
    solid = M.SOLID[mat].astype(bool)
    dry = world.liquid_total() == 0
    floor = np.zeros_like(solid)
    floor[:-1] = solid[1:] & (mat[1:] != M.PLAYER)
    ok = (mat == M.AIR) & dry & floor
    for x, y in avoid:
        if 0 <= x < W and 0 <= y < H:
            ok[y, x] = False
    ys, xs = np.nonzero(ok)
    if len(xs) == 0:
        return {}
    s = seed32(seed)
    keys = [hashing.hash5(s, depth, int(x), int(y), PURPOSE_TREASURE) for x, y in zip(xs, ys)]
    order = sorted(range(len(keys)), key=lambda i: (keys[i], int(ys[i]), int(xs[i])))
    count = min(len(order) // 6, 4 + 2 * depth + (W * H) // 2000)
    out: dict[tuple[int, int], int] = {}
    for i in order[:count]:
        out[(int(xs[i]), int(ys[i]))] = 10 * depth + (keys[i] >> 8) % (10 * depth)
    return out
