"""Ladders and planks: make the exit reachable on foot when the cave alone does not allow it.

Cellular caves are full of drops too deep to fall safely, open chambers with nothing to climb
and ledges cut off by lakes, so the walker of ``generation.walkable`` often cannot reach a far
exit even though a dry path leads there.  ``repair`` adds wood (solid, like the wooden bridges
of ``generation.solids``) until it can:

- a *rung*: a wood cell beside an open cell of the way, so the walker climbs up or down there
  (``walkable``: a wall beside the cell);
- a *plank*: a wood cell under an open cell of the way, so the walker steps onto it instead
  of falling.

The cheapest way is a Dijkstra search over walker positions where every walker move costs 1
and a move that needs one new rung or plank costs ``1 + BLOCK_COST``, so the way follows the
cave wherever it can and adds wood only where it must.  Wood goes only into air cells that
hold no fluid now nor once the water has settled (nothing can then flow or fall because of it:
a solid that appears in a dry air cell only takes room away), never on the start or the exit or
the cell above either.  The search does not see the wood it adds, so a new block may change
another move of the same way; the result is always checked with the real walker, and the search
runs again on the changed cave, at most ``ROUNDS`` times.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.jitconfig import kernel
from inprofundis_tui.generation import walkable as wk

inline = wk.inline

#: Extra cost of a move that needs a new wood cell (in walker moves).
BLOCK_COST = 12
#: Searches (each followed by the real walker's check) before an attempt gives up.
ROUNDS = 4
#: What a repaired move adds (kind % 8), a wood cell placed relative to the cell moved into:
#: nothing, a rung left or right of it, a plank under it, a rung left or right of the cell
#: below it (beside the cell climbed up from).
FIX_NONE, FIX_LEFT, FIX_RIGHT, FIX_PLANK, FIX_LOW_LEFT, FIX_LOW_RIGHT = 0, 1, 2, 3, 4, 5
FIX_OFFSETS = {FIX_LEFT: (-1, 0), FIX_RIGHT: (1, 0), FIX_PLANK: (0, 1),
               FIX_LOW_LEFT: (-1, 1), FIX_LOW_RIGHT: (1, 1)}
UNREACHED = (1 << 31) - 1  # int32: a way costs far less (at most 13 a move)
#: Searches within one round that move blocks off the way's own cells.
CONFLICT_TRIES = 8


@inline
def _free(free, x, y):
    H, W = free.shape
    return 0 <= x < W and 0 <= y < H and free[y, x] != 0


@inline
def _rung(free, x, y):
    """A rung beside (x, y): -1 (left) or 1 (right), the side by the column's parity first (so
    one column's rungs stay on one side); 0 when neither side is free."""
    first = -1 if (x & 1) == 0 else 1
    if _free(free, x + first, y):
        return first
    if _free(free, x - first, y):
        return -first
    return 0


@inline
def _repaired(flags, free, x, y, a):
    """``(q, fix)``: the move ``a`` the walker may not make from (x, y), made possible by one
    new block (q: the flat index it reaches, -1 if no block helps)."""
    H, W = flags.shape
    if a == wk.UP:
        if y < 1 or not flags[y - 1, x] & wk.SAFE:
            return -1, FIX_NONE
        side = _rung(free, x, y - 1)
        if side != 0:
            return (y - 1) * W + x, FIX_LEFT if side < 0 else FIX_RIGHT
        side = _rung(free, x, y)  # beside the cell climbed from: a wall there counts too
        if side != 0:
            return (y - 1) * W + x, FIX_LOW_LEFT if side < 0 else FIX_LOW_RIGHT
        return -1, FIX_NONE
    if a == wk.DOWN:
        if y + 1 >= H or not flags[y + 1, x] & wk.SAFE:
            return -1, FIX_NONE
        side = _rung(free, x, y + 1)
        if side != 0:
            return (y + 1) * W + x, FIX_LEFT if side < 0 else FIX_RIGHT
        if _free(free, x, y + 2):  # a plank to land on at once
            return (y + 1) * W + x, FIX_PLANK
        return -1, FIX_NONE
    dx = -1 if a == wk.LEFT else 1
    nx = x + dx
    if nx < 0 or nx >= W or not flags[y, nx] & wk.SAFE:
        return -1, FIX_NONE
    if _free(free, nx, y + 1):
        return y * W + nx, FIX_PLANK
    if flags[y, nx] & wk.DEEP and _free(free, nx + dx, y):  # a rung to hang on to
        return y * W + nx, FIX_LEFT if dx < 0 else FIX_RIGHT
    return -1, FIX_NONE


@kernel
def _repair_search(flags, land, free, sx, sy, goal, prio, block_cost):
    """Cheapest way from (sx, sy) to a cell of ``goal`` when moves may add one block each.

    Dijkstra with a bucket queue (every move costs 1 or 1 + block_cost).  The goal reached is
    the cheapest one, ties broken by the lowest ``prio``; the search stops once no cheaper
    or equal one can come.  Returns ``(dist, parent, kind, found)``: dist int32 (H*W,) the cost
    of each position settled (UNREACHED: not), parent int32 (H*W,), kind int8 (H*W,) = action
    * 8 + fix of the move that reached it, found: the flat index of the goal (-1: none)."""
    H, W = flags.shape
    N = H * W
    dist = np.full(N, UNREACHED, np.int32)
    parent = np.full(N, -1, np.int32)
    kind = np.full(N, -1, np.int8)
    done = np.zeros(N, np.uint8)
    nb = block_cost + 2  # pending costs lie in [cur, cur + 1 + block_cost]
    head = np.full(nb, -1, np.int32)
    cap = 4 * N + 1  # one entry per improvement: at most one per move into a position
    node = np.empty(cap, np.int32)
    nxt = np.empty(cap, np.int32)
    s = sy * W + sx
    dist[s] = 0
    node[0] = s
    nxt[0] = -1
    head[0] = 0
    ne = 1
    pending = 1
    cur = 0
    found = -1
    while pending > 0:
        b = cur % nb
        e = head[b]
        if e < 0:
            cur += 1
            if found >= 0:
                break  # every goal left costs more
            continue
        head[b] = nxt[e]
        pending -= 1
        p = node[e]
        if done[p] != 0 or dist[p] != cur:
            continue
        done[p] = 1
        y = p // W
        x = p - y * W
        if p != s and goal[y, x] != 0:
            if found < 0 or prio[y, x] < prio[found // W, found % W]:
                found = p
            continue
        for a in range(4):
            q = wk.walk_move(flags, land, x, y, a)
            fix = FIX_NONE
            if q < 0:
                q, fix = _repaired(flags, free, x, y, a)
                if q < 0:
                    continue
            nd = cur + 1 + (block_cost if fix != FIX_NONE else 0)
            if done[q] == 0 and nd < dist[q] and ne < cap:
                dist[q] = nd
                parent[q] = p
                kind[q] = a * 8 + fix
                node[ne] = q
                nxt[ne] = head[nd % nb]
                head[nd % nb] = ne
                ne += 1
                pending += 1
    return dist, parent, kind, found


def repair_search(open_, safe, free, sx, sy, goal, prio, block_cost=BLOCK_COST):
    """Cheapest way from (sx, sy) to a cell of ``goal`` when moves may add one block each
    (``_repair_search``; open_, safe and free: uint8 (H, W) masks)."""
    flags, land = wk.cell_flags(np.asarray(open_, np.uint8), np.asarray(safe, np.uint8))
    return _repair_search(flags, land, np.asarray(free, np.uint8), int(sx), int(sy),
                          np.asarray(goal, np.uint8), np.asarray(prio), int(block_cost))


def free_cells(world, settled) -> np.ndarray:
    """uint8 (H, W): where wood may go: air in both, no fluid once the water has settled, no
    fluid but water now (the unsettled water of such a cell is moved aside, see
    ``_move_water_out``), not a marker nor the cell above one."""
    ok = (world.mat == M.AIR) & (settled.mat == M.AIR)
    ok &= (settled.liquid_total() == 0) & (settled.gas_total() == 0)
    ok &= (world.liquid_total() == world.water) & (world.gas_total() == 0)
    for pos in (world.start, world.exit):
        if pos is not None:
            x, y = pos
            ok[y, x] = False
            if y > 0:
                ok[y - 1, x] = False
    return ok.astype(np.uint8)


def _move_water_out(world, x, y, solid, liquid) -> None:
    """Move the (unsettled) water of (x, y) into the nearest open cells with room, so the wood
    put there holds none and every unit is kept.  The settled layout was computed before the
    wood: the wood sits where that layout is dry, so it stays at rest (the warm-up checks).
    ``solid`` and ``liquid``: the world's, kept up to date here."""
    from collections import deque

    left = int(world.water[y, x])
    solid[y, x] = True
    if not left:
        return
    H, W = world.height, world.width
    seen = {(x, y)}
    queue = deque([(x, y)])
    while queue and left:
        cx, cy = queue.popleft()
        for nx, ny in ((cx, cy - 1), (cx - 1, cy), (cx + 1, cy), (cx, cy + 1)):
            if 0 <= nx < W and 0 <= ny < H and (nx, ny) not in seen and not solid[ny, nx]:
                seen.add((nx, ny))
                queue.append((nx, ny))
                give = min(M.CAPACITY - int(liquid[ny, nx]), left)
                if give > 0:
                    world.water[ny, nx] += give
                    liquid[ny, nx] += give
                    left -= give
    if left:
        raise AssertionError("no room for the water of a wood cell")  # a cave is mostly air
    world.water[y, x] = 0
    liquid[y, x] = 0


def _unwind(parent, kind, target, width):
    """The way to ``target``: [(from, action, fix, to), ...] in walking order."""
    out = []
    p = target[1] * width + target[0]
    while int(parent[p]) >= 0:
        q = int(parent[p])
        k = int(kind[p])
        out.append(((q % width, q // width), k // 8, k % 8, (p % width, p // width)))
        p = q
    return out[::-1]


def _block(fix, to):
    dx, dy = FIX_OFFSETS[fix]
    return to[0] + dx, to[1] + dy


def _options(a, frm, to, flags):
    """Every fix that makes move ``a`` from ``frm`` to ``to`` (which needed one) possible."""
    if a == wk.UP:
        return (FIX_LEFT, FIX_RIGHT, FIX_LOW_LEFT, FIX_LOW_RIGHT)
    if a == wk.DOWN:
        return (FIX_LEFT, FIX_RIGHT, FIX_PLANK)
    if flags[to[1], to[0]] & wk.DEEP:
        return (FIX_PLANK, FIX_LEFT if to[0] < frm[0] else FIX_RIGHT)
    return (FIX_PLANK,)


def _way_blocks(open_, safe, free, start, target, first=None):
    """The blocks of the cheapest way to ``target``, none on a cell the way itself passes (a
    plank under a cell it then climbs down through, a rung where it then walks).  A block that
    would be is moved to another fix of the same move (the other side, a plank for a rung);
    when there is none, its cell is taken out of ``free`` and the search runs again.
    ``first``: the (parent, kind) of a search already made.  Returns the blocks, or None when
    there is no such way."""
    W = open_.shape[1]
    flags, _land = wk.cell_flags(np.asarray(open_, np.uint8), np.asarray(safe, np.uint8))
    for _try in range(CONFLICT_TRIES):
        if first is None:
            goal = np.zeros(open_.shape, np.uint8)
            goal[target[1], target[0]] = 1
            _dist, parent, kind, found = repair_search(open_, safe, free, start[0], start[1],
                                                       goal, goal, BLOCK_COST)
            if found < 0:
                return None
        else:
            parent, kind = first
            first = None
        way = _unwind(parent, kind, target, W)
        used = {start}
        for frm, a, fix, to in way:
            used.update(wk.move_cells(frm, wk.ACTIONS[a], to) if fix == FIX_NONE else [to])
        blocks = []
        clash = []
        for frm, a, fix, to in way:
            if fix == FIX_NONE:
                continue
            b = _block(fix, to)
            if b in used:
                for alt in _options(a, frm, to, flags):
                    c = _block(alt, to)
                    if c not in used and _free(free, c[0], c[1]):
                        b = c
                        break
                else:
                    clash.append(b)
            blocks.append(b)
        if not clash:
            return blocks
        for bx, by in clash:
            free[by, bx] = 0
    return None


def _place(world, settled, blocks, free) -> int:
    placed = 0
    solid = M.SOLID[world.mat] != 0
    liquid = world.liquid_total().astype(np.int64)
    for bx, by in blocks:
        if free[by, bx]:
            world.mat[by, bx] = M.WOOD
            _move_water_out(world, bx, by, solid, liquid)
            settled.mat[by, bx] = M.WOOD
            free[by, bx] = 0
            placed += 1
    return placed


def place_exit(world, settled, far: np.ndarray, rank: np.ndarray):
    """Choose the exit among the ``far`` floor cells and make it reachable on foot.

    The exit is the far cell the cheapest way reaches (moves + BLOCK_COST per new block; ties
    by the lowest ``rank``); wood is added along that way, then checked and repaired as
    ``repair`` does.  ``world`` and ``settled``: the same cave, its water unsettled and settled;
    both get the wood and the markers.  Returns the number of wood cells added, or None (no far cell
    can be reached even with wood, or the repair failed: reject the attempt)."""
    sx, sy = world.start
    open_ = wk.open_mask(settled)
    safe = wk.dry_safe(settled, open_)
    world.exit = None
    free = free_cells(world, settled)
    _dist, parent, kind, found = repair_search(open_, safe, free, sx, sy,
                                               far.astype(np.uint8), rank, BLOCK_COST)
    if found < 0:
        return None
    W = open_.shape[1]
    found = int(found)  # a plain int whether or not the search ran compiled
    ex, ey = found % W, found // W
    world.exit = settled.exit = (ex, ey)
    settled.start = world.start
    free[ey, ex] = 0
    if ey > 0:
        free[ey - 1, ex] = 0
    blocks = _way_blocks(open_, safe, free, (sx, sy), (ex, ey), (parent, kind))
    if blocks is None:
        return None
    added = _place(world, settled, blocks, free)
    more = repair(world, settled)
    return None if more is None else added + more


def repair(world, settled) -> int | None:
    """Add wood to ``world`` and ``settled`` (the same cave, its water unsettled and settled)
    until the walker reaches ``world.exit`` from ``world.start`` on ``settled``.  Returns the
    number of wood cells added, or None when it could not (the attempt should be rejected)."""
    sx, sy = world.start
    tx, ty = world.exit
    settled.start, settled.exit = world.start, world.exit
    added = 0
    for _round in range(ROUNDS + 1):
        open_ = wk.open_mask(settled)
        safe = wk.dry_safe(settled, open_)
        if wk.walk_route(settled, open_, safe) is not None:
            return added
        if _round == ROUNDS:
            break
        free = free_cells(world, settled)
        blocks = _way_blocks(open_, safe, free, (sx, sy), (tx, ty))
        if blocks is None:
            return None
        placed = _place(world, settled, blocks, free)
        if placed == 0:
            return None
        added += placed
    return None
