"""Content placed on the fast-settled water (``settle.make_cave``): oil layers on lakes, lava
pools on dry chamber floors, and moss grown to saturation near water.  Each is at rest by
construction (the warm-up's ordinary ticks then confirm it):

- *Lava pools*: a whole row segment of a dry floor (every cell over rock, both ends rock) filled
  with 8 units a cell: nothing under it to fall into, no room beside it.  Only in the lower two
  thirds of the cave, never within 3 cells of water or oil (lava touching water reacts) nor 2
  cells of moss or gas (lava ignites fuel it touches; wood that near turns back to rock),
  never on or beside the walk from the start to the exit (``generation.walkable``).
- *Lava pits*: a pit dug into a dry rock floor, rock on both sides and under it, filled full:
  a closed basin of full cells (same distances as the pools; the floor over it is open air).
- *Gas domes*: cave gas released in the cave as blobs is moved straight to where it rests by
  the fast settle run upside down (``quickwater`` on the world flipped top to bottom: the gas
  rules are the water kernel's ``level`` rules with height inverted, and only solids block
  gas), so it gathers under the ceilings.  A gas body (4-connected) that touches the walk or a cell beside it
  is taken out whole, which leaves every other body as it was (gas moves only to 4-neighbours).
- *Oil layers*: a lake's surface row (the top row of a connected body of water: whole
  segments, each cell over rock or a full cell, levels L or L+1 after the fast settle) is
  topped up with oil to 8 units a cell, every segment of that row, so oil stands above every
  water unit (each cell's stack is lava, water, oil from the bottom up) and the row is full:
  no surface or interface left to level.  Deeper down whole rows of oil follow
  (``strata.oil_extra_rows``), each only where every segment of it stands on solid or full
  cells.  Never within 3 cells of lava, never on or beside the walk.
- *Moss* grows (``simulation.growth``) into an air cell holding no liquid, with rock or dirt
  among its 4-neighbours, water in its 3x3 block, and moss among its 8 neighbours.  A cave with
  moss is at rest only if no such cell is left: moss is placed SATURATED.  Seeds are picked
  among the eligible cells, then every eligible cell 8-connected to a seed through eligible
  cells becomes moss (the closure of the growth rule: turning a cell to moss changes no other
  cell's eligibility, as moss is neither air with room for it, rock, dirt nor water).  A
  component holding the start or the exit is left bare (the markers stay open air).  Moss is
  placed after the ticks that bring the liquids to rest, since eligibility reads the water.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.jitconfig import kernel
from inprofundis_tui.generation.noise import white_noise
from inprofundis_tui.generation.regions import label_regions
from inprofundis_tui.generation.segments import Segments
from inprofundis_tui.generation.solids import dilate, dilate4

LAVA_NEAR_WATER = 3  # no water or oil within this many cells of lava (Chebyshev)
LAVA_NEAR_FUEL = 2
LAVA_MAX_WIDTH = 48


def cave_mask(world) -> np.ndarray:
    """bool: the open region the start stands in (the connected cave network)."""
    labels, _ = label_regions((M.SOLID[world.mat] == 0).astype(np.uint8))
    x, y = world.start
    return labels == labels[y, x]


def _row_counts(mask: np.ndarray, ys, x0, x1) -> np.ndarray:
    """How many cells of ``mask`` lie in each run (ys, x0..x1)."""
    cs = np.zeros((mask.shape[0], mask.shape[1] + 1), np.int64)
    np.cumsum(mask, axis=1, out=cs[:, 1:])
    return cs[ys, x1 + 1] - cs[ys, x0]


def lava_pools(world, strata, key: int, forbid: np.ndarray, cave: np.ndarray) -> int:
    """Fill some dry floor segments in the lower two thirds with lava.  Returns the count."""
    per = strata.lava_pools_per_100k
    if per <= 0:
        return 0
    H, W = world.height, world.width
    want = max(1, H * W * per // 100000)
    mat = world.mat
    floor = (mat == M.AIR) & (world.liquid_total() == 0) & (world.gas_total() == 0) & cave
    floor[:-1] &= mat[1:] == M.ROCK
    floor[-1] = False
    floor[: H // 3] = False
    bad = _lava_bad(world, forbid)
    # A pool's segment may end at a sand pile or a boulder: filled, its open cells would let
    # the grains over the end slide in.  Keep pools clear of them.
    bad |= dilate((mat == M.SAND) | (mat == M.BOULDER), 2)
    seg = Segments(mat, M.SOLID)
    if len(seg) == 0:
        return 0
    ys, x0, x1 = seg.y.astype(np.int64), seg.x0.astype(np.int64), seg.x1.astype(np.int64)
    length = x1 - x0 + 1
    ok = (_row_counts(floor, ys, x0, x1) == length) & (_row_counts(bad, ys, x0, x1) == 0)
    ok &= (length >= 2) & (length <= LAVA_MAX_WIDTH)
    cand = np.flatnonzero(ok)
    if len(cand) == 0:
        return 0
    rank = white_noise(H, W, key, 31)[ys[cand], x0[cand]].astype(np.int64)
    chosen = cand[np.lexsort((cand, rank))][:want]
    for s in chosen.tolist():
        world.lava[ys[s], x0[s]:x1[s] + 1] = M.CAPACITY
    return len(chosen)


def _lava_bad(world, forbid) -> np.ndarray:
    """bool: where no lava may go (near water, oil, moss, fire, gas, or the walk)."""
    mat = world.mat
    bad = dilate((world.water > 0) | (world.oil > 0), LAVA_NEAR_WATER)
    bad |= dilate((mat == M.MOSS) | (mat == M.FIRE) | (world.gas > 0), LAVA_NEAR_FUEL)
    bad |= dilate(forbid, 1)
    return bad


def lava_pits(world, strata, key: int, forbid: np.ndarray, cave: np.ndarray) -> int:
    """Dig some pits into dry rock floors of the lower two thirds and fill them with lava.

    A pit is 3, 5 or 7 cells wide and ``strata.lava_pit_rows`` deep, dug only where rock
    surrounds it on both sides and below (so the lava, full cells in a closed basin, cannot
    move) and the floor row over it and one cell past each side is open air (no sand grain or
    boulder there, which would slide or fall into it).  Returns the number of pits."""
    from inprofundis_tui.core.hashing import hash4

    per = strata.lava_pools_per_100k
    rows = strata.lava_pit_rows
    if per <= 0 or rows <= 0:
        return 0
    H, W = world.height, world.width
    want = max(1, H * W * per // 100000)
    mat = world.mat
    air = (mat == M.AIR) & (world.liquid_total() == 0) & (world.gas_total() == 0)
    bad = _lava_bad(world, forbid)
    floor = air & cave & ~bad
    floor[:-1] &= mat[1:] == M.ROCK
    floor[-1] = False
    floor[: H // 3] = False
    ys, xs = np.nonzero(floor)
    if len(ys) == 0:
        return 0
    rank = white_noise(H, W, key, 33)[ys, xs].astype(np.int64)
    order = np.lexsort((np.arange(len(ys)), rank))
    made = 0
    for i, c in enumerate(order[: 40 * want].tolist()):
        if made >= want:
            break
        x, yf = int(xs[c]), int(ys[c])
        half = 1 + hash4(key, i, 1, 0) % 3
        depth = 1 + hash4(key, i, 2, 0) % rows
        xa, xb = x - half, x + half
        if xa - 2 < 1 or xb + 2 > W - 2 or yf + depth + 1 >= H - 1 or yf < 2:
            continue
        if not (mat[yf + 1:yf + depth + 2, xa - 1:xb + 2] == M.ROCK).all():
            continue  # rock on both sides of the pit and under it
        if not (air[yf, xa - 2:xb + 3].all() and air[yf - 1, xa - 1:xb + 2].all()):
            continue  # open air over it: nothing standing there to slide or fall in
        if bad[yf - 1:yf + depth + 2, xa - 2:xb + 3].any():
            continue
        mat[yf + 1:yf + 1 + depth, xa:xb + 1] = M.AIR
        world.lava[yf + 1:yf + 1 + depth, xa:xb + 1] = M.CAPACITY
        air[yf + 1:yf + 1 + depth, xa:xb + 1] = False
        made += 1
    return made


def cool_wood_near_lava(world) -> None:
    """Wood near lava turns back to rock (both solid: nothing moves): lava ignites fuel."""
    world.mat[dilate(world.lava > 0, LAVA_NEAR_FUEL) & (world.mat == M.WOOD)] = M.ROCK


def gas_domes(world, strata, key: int, forbid: np.ndarray, cave: np.ndarray) -> int:
    """Release ``strata.gas_dome_permille`` of the ``cave``'s cells as gas, rest it under the
    ceilings (upside-down fast settle), drop bodies on the path.  Returns the gas units."""
    from inprofundis_tui.core.world import World
    from inprofundis_tui.generation.noise import blur_noise
    from inprofundis_tui.generation.quickwater import quick_settle

    per = strata.gas_dome_permille
    if per <= 0:
        return 0
    H, W = world.height, world.width
    cave = cave & (world.gas_total() == 0)
    n_open = int(cave.sum())
    n_gas = n_open * per // 1000
    if n_gas <= 0:
        return 0
    noise = blur_noise(H, W, key, 1, 4, 2, passes=2)
    vals = noise[cave]
    threshold = np.partition(vals, n_open - n_gas)[n_open - n_gas]
    released = np.where(cave & (noise >= threshold), M.CAPACITY, 0).astype(np.uint8)
    flipped = World(world.mat[::-1].copy(), released[::-1].copy())
    if quick_settle(flipped)["leftover"] != 0:
        return 0
    gas = flipped.water[::-1].copy()
    bodies, sizes = label_regions((gas > 0).astype(np.uint8))
    hit = np.unique(bodies[forbid & (gas > 0)])
    if len(hit):
        gas[np.isin(bodies, hit)] = 0
    world.gas[...] = np.maximum(world.gas, gas)  # the cells were gas-free (``cave`` above)
    return int(gas.sum(dtype=np.int64))


def oil_layers(world, strata, key: int, forbid: np.ndarray, cave: np.ndarray) -> int:
    """Top some lakes' surface rows up with oil.  Returns the number of lakes oiled."""
    from inprofundis_tui.core.hashing import hash4

    pct = strata.oil_lake_percent
    if pct <= 0:
        return 0
    H, W = world.height, world.width
    wet = (world.water > 0) & cave
    labels, sizes = label_regions(wet.astype(np.uint8))
    if len(sizes) == 0:
        return 0
    seg = Segments(world.mat, M.SOLID)
    liquid = world.liquid_total()
    held = np.ones((H, W), bool)  # the cell below is solid or full of liquid
    held[:-1] = (M.SOLID[world.mat[1:]] != 0) | (liquid[1:] >= M.CAPACITY)
    near_lava = dilate(world.lava > 0, LAVA_NEAR_WATER)
    # Each lake's top row: the first cell of the lake in scan order lies in it.
    ys, xs = np.nonzero(labels >= 0)
    labs = labels[ys, xs]
    first = np.full(len(sizes), -1, np.int64)
    order = np.argsort(labs, kind="stable")
    lab_sorted = labs[order]
    starts = np.flatnonzero(np.r_[True, lab_sorted[1:] != lab_sorted[:-1]])
    first[lab_sorted[starts]] = order[starts]
    oiled = 0
    for lake in range(len(sizes)):
        if hash4(key, lake, 5, 0) % 100 >= pct or first[lake] < 0:
            continue
        y0 = int(ys[first[lake]])
        row_x = np.flatnonzero(labels[y0] == lake)
        segs = np.unique(seg.seg_id[y0, row_x])
        cells = np.concatenate([np.arange(seg.x0[s], seg.x1[s] + 1) for s in segs.tolist()])
        if (not held[y0, cells].all() or forbid[y0, cells].any() or near_lava[y0, cells].any()
                or world.oil[y0, cells].any() or world.lava[y0, cells].any()):
            continue
        room = M.CAPACITY - liquid[y0, cells]
        if room.sum() == 0:
            continue
        world.oil[y0, cells] = room.astype(np.uint8)
        oiled += 1
        # Thicker layers deeper down: whole rows of oil over the filled row, while every
        # segment of the next row up over the layer has only solid or full cells under it.
        y = y0
        for _ in range(strata.oil_extra_rows):
            if y - 1 < 1:
                break
            above = seg.seg_id[y - 1, cells]
            ups = np.unique(above[above >= 0])
            if len(ups) == 0:
                break
            up_cells = [(int(seg.x0[u]), int(seg.x1[u])) for u in ups.tolist()]
            span = np.concatenate([np.arange(a, b + 1) for a, b in up_cells])
            under = (M.SOLID[world.mat[y, span]] != 0) | (
                world.water[y, span].astype(np.int64) + world.oil[y, span] + world.lava[y, span]
                >= M.CAPACITY)
            if (not under.all() or forbid[y - 1, span].any() or near_lava[y - 1, span].any()
                    or liquid[y - 1, span].any()):
                break
            world.oil[y - 1, span] = M.CAPACITY
            y -= 1
            cells = span
    return oiled


@kernel
def closure8(eligible, seeds):
    """uint8 (H, W): the eligible cells 8-connected, through eligible cells, to a seed."""
    H, W = eligible.shape
    out = np.zeros((H, W), np.uint8)
    stack = np.empty(H * W, np.int64)
    top = 0
    for y in range(H):
        for x in range(W):
            if seeds[y, x] != 0 and eligible[y, x] != 0 and out[y, x] == 0:
                out[y, x] = 1
                stack[top] = y * W + x
                top += 1
    while top > 0:
        top -= 1
        c = stack[top]
        y = c // W
        x = c - y * W
        for dy in range(-1, 2):
            for dx in range(-1, 2):
                ny = y + dy
                nx = x + dx
                if 0 <= ny < H and 0 <= nx < W and eligible[ny, nx] != 0 and out[ny, nx] == 0:
                    out[ny, nx] = 1
                    stack[top] = ny * W + nx
                    top += 1
    return out


def moss_eligible(world) -> np.ndarray:
    """bool: the cells ``simulation.growth`` would turn to moss if moss touched them."""
    mat = world.mat
    air = (mat == M.AIR) & (world.water == 0) & (world.oil == 0) & (world.lava == 0)
    surface = dilate4((mat == M.ROCK) | (mat == M.DIRT))
    damp = dilate(world.water > 0, 1)
    return air & surface & damp


def saturate_moss(world, strata, key: int, cave: np.ndarray) -> int:
    """Seed moss on eligible cells and grow it to saturation.  Returns the moss cells made."""
    per = strata.moss_seeds_per_10k
    if per <= 0:
        return 0
    H, W = world.height, world.width
    # Seeds in the cave, but the closure over every eligible cell: moss reaches diagonally
    # through a gap between two rock corners into a pocket the cave does not 4-connect to.
    eligible = moss_eligible(world)
    ys, xs = np.nonzero(eligible & cave)
    if len(ys) == 0:
        return 0
    want = max(1, H * W * per // 10000)
    rank = white_noise(H, W, key, 41)[ys, xs].astype(np.int64)
    pick = np.lexsort((np.arange(len(ys)), rank))[:want]
    seeds = np.zeros((H, W), np.uint8)
    seeds[ys[pick], xs[pick]] = 1
    grown = closure8(eligible.astype(np.uint8), seeds)
    for marker in (world.start, world.exit):
        if marker is not None and grown[marker[1], marker[0]]:
            # Leave the marker's whole component bare: the marker stays open air.
            mx, my = marker
            only = np.zeros((H, W), np.uint8)
            only[my, mx] = 1
            grown[closure8(eligible.astype(np.uint8), only) != 0] = 0
    world.mat[grown != 0] = M.MOSS
    return int(grown.sum())
