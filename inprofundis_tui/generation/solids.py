"""Content placed before the warm-up, each AT REST BY CONSTRUCTION: sealed pockets of gas,
oil and lava, wood roots in the walls, wooden bridges, sand piles and boulders.

These passes run on the draft after the water passes, and they know where the water will rest
(``draft.settled``, the fast-settled water), so "dry" below means dry both now (no water blob
in the cell) and once the water has found its basins.  Why each placement is at rest:

- *Sealed pockets* (regions no tunnel reaches, ``draft.labels != draft.main``): oil and lava
  fill a pocket whole (a full closed vessel cannot move); gas fills it from the top, whole
  rows, about two thirds of its cells: every gas cell's cell above is rock or full gas and its
  row-neighbours are rock or full gas, so the gas has nowhere to rise or spread.  A pocket is
  surrounded by rock, so lava in one touches no water and no fuel (fire.py reads 4-neighbours).
- *Wood* replaces rock within two cells of the cave (roots and veins in the walls): solid like
  the rock it replaces, so nothing moves; never next to a lava pocket (lava ignites fuel).
- *Bridges*: a plank of wood across a pit, spanning a whole open run of a row (both ends rest
  on rock); kept only if the cave stays one network (the rows over and under it still meet).
- *Sand piles* on flat, dry rock floor: columns 1, 2, .., k, .., 2, 1 high, so neighbouring
  columns differ by one and the outer columns stand next to floor at their own base: no grain
  has an open cell beside it AND below that, which is what makes sand slide (granular.py).
- *Boulders* on dry rock (a ledge when there is one): a boulder only rolls off a boulder, and
  a boulder is never placed on or next to another one's top.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.hashing import hash4
from inprofundis_tui.core.jitconfig import kernel
from inprofundis_tui.generation.noise import blur_noise, white_noise

#: Most bridges one cave gets (2x this many are tried).
MAX_BRIDGES = 8
GAS_FILL_PERMILLE = 667  # a gas pocket is filled from the top to about this share of its cells


def dilate(mask: np.ndarray, r: int) -> np.ndarray:
    """bool: cells within Chebyshev distance ``r`` of a True cell (clipped at the edges)."""
    out = mask.copy()
    for _ in range(r):
        grown = out.copy()
        grown[1:] |= out[:-1]
        grown[:-1] |= out[1:]
        out = grown
        grown = out.copy()
        grown[:, 1:] |= out[:, :-1]
        grown[:, :-1] |= out[:, 1:]
        out = grown
    return out


def dilate4(mask: np.ndarray) -> np.ndarray:
    """bool: the cell or one of its 4-neighbours is True."""
    out = mask.copy()
    out[1:] |= mask[:-1]
    out[:-1] |= mask[1:]
    out[:, 1:] |= mask[:, :-1]
    out[:, :-1] |= mask[:, 1:]
    return out


@kernel
def reaches(mat, solid, x0, y0, x1, y1):
    """True when (x1, y1) can be reached from (x0, y0) through 4-connected open cells
    (breadth-first, stopping as soon as it arrives: cheap when a way round is near)."""
    H, W = mat.shape
    seen = np.zeros(H * W, np.uint8)
    queue = np.empty(H * W, np.int64)
    head = 0
    tail = 0
    start = y0 * W + x0
    goal = y1 * W + x1
    seen[start] = 1
    queue[tail] = start
    tail += 1
    while head < tail:
        c = queue[head]
        head += 1
        if c == goal:
            return True
        y = c // W
        x = c - y * W
        for k in range(4):
            ny = y + (k == 2) - (k == 0)
            nx = x + (k == 1) - (k == 3)
            if ny < 0 or ny >= H or nx < 0 or nx >= W:
                continue
            n = ny * W + nx
            if seen[n] == 0 and solid[mat[ny, nx]] == 0:
                seen[n] = 1
                queue[tail] = n
                tail += 1
    return False


def _dry_air(d) -> np.ndarray:
    return (d.mat == M.AIR) & (d.water == 0) & (d.settled == 0) & (d.labels == d.main)


# --------------------------------------------------------------------------- sealed pockets
def sealed_pocket_fluids(d, key: int) -> None:
    """Sealed pockets without water: some hold cave gas (top rows), oil or lava (full)."""
    s = d.strata
    if s.gas_pocket_percent + s.oil_pocket_percent + s.lava_pocket_percent == 0:
        return
    inside = (d.labels >= 0) & (d.labels != d.main)
    ys, xs = np.nonzero(inside)
    if len(ys) == 0:
        return
    ls = d.labels[ys, xs]
    order = np.lexsort((xs, ys, ls))  # by region, then row, then column
    ys, xs, ls = ys[order], xs[order], ls[order]
    cuts = np.flatnonzero(np.diff(ls)) + 1
    starts = np.concatenate(([0], cuts))
    ends = np.concatenate((cuts, [len(ls)]))
    g, o, lv = s.gas_pocket_percent, s.oil_pocket_percent, s.lava_pocket_percent
    for a, b in zip(starts.tolist(), ends.tolist()):
        r = int(ls[a])
        py, px = ys[a:b], xs[a:b]
        if d.water[py, px].any():
            continue
        u = hash4(key, r, 1, 0) % 100
        if u < g:
            # Whole rows from the top until about two thirds of the cells hold gas.
            want = max(1, (b - a) * GAS_FILL_PERMILLE // 1000)
            rows = py
            last = int(rows[min(want, b - a) - 1])
            take = rows <= last
            d.gas[py[take], px[take]] = M.CAPACITY
        elif u < g + o:
            d.oil[py, px] = M.CAPACITY
        elif u < g + o + lv:
            d.lava[py, px] = M.CAPACITY


# --------------------------------------------------------------------------- wood
def wood_roots(d, key: int) -> None:
    """Turn a share of the rock near the cave into wood, in small noise blobs (roots)."""
    permille = d.strata.wood_permille
    if permille <= 0:
        return
    H, W = d.height, d.width
    cave = d.labels == d.main
    cand = (d.mat == M.ROCK) & dilate(cave, 2)
    cand[0, :] = cand[-1, :] = False
    cand[:, 0] = cand[:, -1] = False
    cand &= ~dilate4(d.lava > 0)  # lava ignites fuel it touches
    n = int(cand.sum())
    k = n * permille // 1000
    if k <= 0:
        return
    noise = blur_noise(H, W, key, 1, 2, 3, passes=1)
    vals = noise[cand]
    threshold = np.partition(vals, n - k)[n - k]
    d.mat[cand & (noise >= threshold)] = M.WOOD


# --------------------------------------------------------------------------- bridges
def bridges(d, key: int) -> None:
    """A few planks of wood across pits: a whole row segment (open run between two rock
    walls, 4..24 cells) with dry air over it and a pit at least two rows deep under it."""
    from inprofundis_tui.generation.segments import Segments

    s = d.strata
    H, W = d.height, d.width
    want = min(MAX_BRIDGES, s.bridges * (1 + H * W // 200000))
    if want <= 0:
        return
    dry = _dry_air(d)
    seg = Segments(d.mat, M.SOLID)
    if len(seg) == 0:
        return
    ys = seg.y.astype(np.int64)
    x0 = seg.x0.astype(np.int64)
    x1 = seg.x1.astype(np.int64)
    length = x1 - x0 + 1
    inner = (ys >= 1) & (ys + 2 < H)
    cs = np.zeros((H, W + 1), np.int64)
    np.cumsum(dry, axis=1, out=cs[:, 1:])

    def full(dy):
        yy = np.clip(ys + dy, 0, H - 1)
        return cs[yy, x1 + 1] - cs[yy, x0] == length

    ok = inner & (length >= 4) & (length <= 24) & full(0) & full(-1) & full(1) & full(2)
    cand = np.flatnonzero(ok)
    if len(cand) == 0:
        return
    rank = white_noise(H, W, key, 3)[ys[cand], x0[cand]].astype(np.int64)
    made = 0
    for c in cand[np.lexsort((cand, rank))][: 2 * MAX_BRIDGES].tolist():
        if made >= want:
            break
        y, xl, xr = int(ys[c]), int(x0[c]), int(x1[c])
        if not dry[y - 1:y + 3, xl:xr + 1].all():
            continue  # a bridge placed just before took its room
        d.mat[y, xl:xr + 1] = M.WOOD
        # The plank only cut the links between the open row over it and the open row under
        # it (each connected along itself): the cave stays one network iff they still meet.
        if reaches(d.mat, M.SOLID, xl, y - 1, xl, y + 1):
            made += 1
            dry[y, xl:xr + 1] = False
        else:
            d.mat[y, xl:xr + 1] = M.AIR  # it would cut the cave apart
    if made:
        d.labels[d.mat == M.WOOD] = -1


# --------------------------------------------------------------------------- sand, boulders
def _firm(m) -> bool:
    return m == M.ROCK or m == M.WOOD


def _floors(d, dry) -> np.ndarray:
    """bool: dry open cells standing on rock or wood."""
    f = dry.copy()
    f[-1] = False
    f[:-1] &= (d.mat[1:] == M.ROCK) | (d.mat[1:] == M.WOOD)
    return f


def _ranked(mask: np.ndarray, key: int, purpose: int, first: np.ndarray | None = None):
    """The cells of ``mask`` as (x, y) lists in a hashed order (``first`` cells before the
    rest)."""
    ys, xs = np.nonzero(mask)
    rank = white_noise(mask.shape[0], mask.shape[1], key, purpose)[ys, xs].astype(np.int64)
    if first is not None:
        rank += np.where(first[ys, xs], 0, 1 << 16)
    order = np.lexsort((np.arange(len(ys)), rank))
    return xs[order].tolist(), ys[order].tolist()


def sand_piles(d, key: int) -> None:
    """Piles of sand on dry flat floor, columns 1..k..1 high (at rest: see module doc)."""
    H, W = d.height, d.width
    tries = H * W * d.strata.sand_piles_per_10k // 10000
    if tries <= 0:
        return
    dry = _dry_air(d)
    xs, ys = _ranked(_floors(d, dry), key, 1)
    for i, (x, yf) in enumerate(zip(xs[:tries], ys[:tries])):
        if not dry[yf, x]:
            continue
        k = 1 + hash4(key, i, 3, 0) % 4
        while k >= 1 and not _pile_fits(d, dry, x, yf, k):
            k -= 1  # the biggest pile up to the drawn size that fits here
        if k < 1:
            continue
        for c in range(x - k + 1, x + k):
            h = k - abs(c - x)
            d.mat[yf - h + 1:yf + 1, c] = M.SAND
            dry[yf - h + 1:yf + 1, c] = False


def _pile_fits(d, dry, x, yf, k) -> bool:
    """Flat rock floor under columns x-k..x+k, and room over the pile (one free cell on top)."""
    W = d.width
    if x - k < 1 or x + k > W - 2 or yf - k < 1:
        return False
    for c in range(x - k, x + k + 1):
        h = k - abs(c - x)  # 0 for the margin columns
        if not _firm(d.mat[yf + 1, c]) or not dry[yf - h:yf + 1, c].all():
            return False
    return True


def boulders(d, key: int) -> None:
    """Boulders on dry rock, on ledges (a shelf with open space under it) first, then plain
    floors; never on or beside another boulder."""
    H, W = d.height, d.width
    tries = H * W * d.strata.boulders_per_10k // 10000
    if tries <= 0:
        return
    dry = _dry_air(d)
    spot = _floors(d, dry)
    spot[1:] &= dry[:-1]  # headroom
    spot[0] = False
    spot[:-1] &= d.mat[1:] == M.ROCK
    ledge = np.zeros_like(spot)
    ledge[:-2] = d.mat[2:] == M.AIR
    xs, ys = _ranked(spot, key, 2, first=ledge)
    for x, yf in zip(xs[:tries], ys[:tries]):
        if not dry[yf, x] or (d.mat[yf - 1:yf + 2, x - 1:x + 2] == M.BOULDER).any():
            continue
        d.mat[yf, x] = M.BOULDER
        dry[yf, x] = False


#: Run in order after the water passes (each with its own hash stream).
SOLID_PASSES = (sealed_pocket_fluids, wood_roots, bridges, sand_piles, boulders)
