"""The walker: where the explorer can go on foot, without digging and without swimming.

This is the movement model shared by generation (which guarantees a walk from the start to the
exit) and the game's travel planner (``game/travel.py``).  Generation may not import the game,
so the model lives here and its constants in ``generation.movement``, which
``game/explorer.py`` imports.

A walker *position* is an open cell the player can stay in: standing (solid below) or clinging
(open below, holding on).  The moves are a SUBSET of ``Game._move`` and ``Game._gravity``
(explorer RULES_VERSION 4, whose moves are version 3's): every move allowed here is one the
game makes, with the same result, in one action, without harm.  Written out (``open`` = not
solid; outside the world is rock; a *wall beside* (x, y) is a solid cell left or right of it;
*can hold* at (x, y) is a wall beside it or a solid cell diagonally below it):

- up: into the open cell above when there is a wall beside this cell or beside that one; the
  player clings there (it can hold: the wall beside it, or the one beside the old cell, which
  is now diagonally below).
- down: into the open cell below; with a wall beside it the player climbs down and clings,
  else it lets go and falls to the floor.
- left / right into an open cell: when the drop below it is deeper than ``SAFE_FALL`` and the
  player can hold there, it hangs on to the edge; else it falls to the floor.
- left / right into a solid cell: climbs the one-cell step when the cells above the player and
  above the step are open (the player is always standing or clinging, as the game requires).

A fall is allowed only when it lasts at most ``MAX_FALL`` cells (SAFE_FALL or less, so no harm
on landing, and short enough to be over within the action's turn, see MAX_FALL) and every cell
it passes through, and every position, is *safe*: open, no fire or lava in it or beside it, no
liquid deep enough to swim in it or beside, above or below it (the game lets a swimmer float:
its moves differ), less gas than chokes, and what the caller's mask allows (generation: no
fluid at all in the cell; travel: what the player knows).  Longer falls, mid-fall grabs,
swimming and digging are real game moves the walker leaves out: it is conservative.

The searches are numba kernels (``jitconfig.kernel``); the plan search returns parents so the
planner turns them into actions.
"""

from __future__ import annotations

import numba
import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.generation.movement import (  # noqa: F401 (re-exported)
    GAS_CHOKE, HEAD_WET, SAFE_FALL, SWIM_LEVEL, TICKS_PER_TURN)
from inprofundis_tui.core.jitconfig import JIT_OPTIONS, kernel

# Water over the head deep enough to stop breathing is deep enough to swim in, so keeping
# SWIM_LEVEL out of every neighbour keeps HEAD_WET out of the cell above too.
assert HEAD_WET >= SWIM_LEVEL

#: Scalar helpers inlined into the searches (numba IR inlining).  Measured on a 1024x512 cave:
#: a numba call to a helper taking arrays costs ~30 ns; inlining the move rules made the
#: repair search (``generation.ladders``) 3x faster (0.16 s -> 0.056 s a search).
inline = numba.njit(inline="always", **JIT_OPTIONS)

#: The longest fall the walker takes.  Not SAFE_FALL itself: the game counts a fall until the
#: first gravity pull that finds floor, and a fall of TICKS_PER_TURN cells lands on the turn's
#: last pull, so its count is still running when the next action moves the player: a
#: following fall adds to it (measured: 4 cells down, then a step off a 1-cell ledge, hurt as a
#: fall of 5).  A fall of at most TICKS_PER_TURN - 1 cells is over, and counted, within its turn.
MAX_FALL = min(SAFE_FALL, TICKS_PER_TURN - 1)

LEFT, RIGHT, UP, DOWN = 0, 1, 2, 3
#: Action names of the moves, as ``Game.act`` spells them (index = move id).
ACTIONS = ("left", "right", "up", "down")


# ---------------------------------------------------------------------- the rules, per cell
#: Bits of ``cell_flags``: what one cell is to the walker.
OPEN, SAFE, WALL, HOLD, DEEP = 1, 2, 4, 8, 16


@kernel
def cell_flags(open_, safe):
    """``(flags, land)`` for the walker, from open_ (uint8, 1: not solid) and safe (uint8, 1: a
    walker may be there; only open cells count).  flags uint8 (H, W): OPEN; SAFE; WALL: a solid
    cell left or right (a wall to climb); HOLD: WALL or a solid cell diagonally below (something
    to hang on to); DEEP: more than SAFE_FALL open cells straight below.  land int32 (H, W):
    the row where a player let go in this open cell comes to stand, -1 when the fall lasts more
    than MAX_FALL cells or passes an unsafe cell (this one included).  Outside the world is
    rock.  (One pass with the rules written inline: numba calls to helpers taking arrays cost
    ~30 ns each, measured, so the searches read these flags instead.)"""
    H, W = open_.shape
    flags = np.zeros((H, W), np.uint8)
    land = np.full((H, W), -1, np.int32)
    for x in range(W):
        below_open = False  # (x, y + 1) is open (outside: rock)
        below_land = -1
        below_bad = True
        run = 0  # open cells straight below (capped)
        for y in range(H - 1, -1, -1):
            o = open_[y, x] != 0
            if not o:
                below_open = False
                run = 0
                continue
            f = OPEN
            ok = safe[y, x] != 0
            if ok:
                f |= SAFE
            left = x > 0 and open_[y, x - 1] != 0
            right = x + 1 < W and open_[y, x + 1] != 0
            if not left or not right:
                f |= WALL | HOLD
            elif y + 1 >= H or open_[y + 1, x - 1] == 0 or open_[y + 1, x + 1] == 0:
                f |= HOLD
            if run > SAFE_FALL:
                f |= DEEP
            flags[y, x] = f
            if below_open:
                to = below_land
                bad = (not ok) or below_bad
            else:
                to = y
                bad = not ok
            if not bad and to - y <= MAX_FALL:
                land[y, x] = to
            below_land = to
            below_bad = bad
            below_open = True
            run = run + 1 if run <= SAFE_FALL else run
    return flags, land


@inline
def walk_move(flags, land, x, y, a):
    """Where move ``a`` (LEFT, RIGHT, UP, DOWN) takes a walker at position (x, y), as a flat
    index y * W + x; -1 when the walker may not make it (``cell_flags`` read inline)."""
    H, W = flags.shape
    if a == UP:
        if y < 1:
            return -1
        t = flags[y - 1, x]
        if t & SAFE and (t & WALL or flags[y, x] & WALL):
            return (y - 1) * W + x
        return -1
    if a == DOWN:
        if y + 1 >= H:
            return -1
        t = flags[y + 1, x]
        if not t & SAFE:
            return -1
        if t & WALL:
            return (y + 1) * W + x  # climbing down, clinging
        ly = land[y + 1, x]
        return ly * W + x if ly >= 0 else -1
    tx = x - 1 if a == LEFT else x + 1
    if tx < 0 or tx >= W:
        return -1
    t = flags[y, tx]
    if t & OPEN:
        if not t & SAFE:
            return -1
        if t & DEEP and t & HOLD:
            return y * W + tx  # over a deep edge, holding on
        ly = land[y, tx]
        return ly * W + tx if ly >= 0 else -1
    # A one-cell step: up past the cell above, onto the cell above the step.
    if y >= 1 and flags[y - 1, x] & SAFE and flags[y - 1, tx] & SAFE:
        return (y - 1) * W + tx
    return -1


# ---------------------------------------------------------------------- searches
@kernel
def _search(flags, land, sx, sy, goal, max_nodes):
    H, W = flags.shape
    N = H * W
    dist = np.full(N, -1, np.int32)
    parent = np.full(N, -1, np.int32)
    action = np.full(N, -1, np.int8)
    found = -1
    if not (0 <= sx < W and 0 <= sy < H):
        return dist.reshape(H, W), parent, action, found
    queue = np.empty(N, np.int32)
    head = 0
    tail = 0
    s = sy * W + sx
    dist[s] = 0
    queue[tail] = s
    tail += 1
    while head < tail:
        p = queue[head]
        head += 1
        y = p // W
        x = p - y * W
        if p != s and goal[y, x] != 0:
            found = p
            break
        if max_nodes > 0 and tail >= max_nodes:
            continue
        d = dist[p] + 1
        for a in range(4):
            q = walk_move(flags, land, x, y, a)
            if q >= 0 and dist[q] < 0:
                dist[q] = d
                parent[q] = p
                action[q] = a
                queue[tail] = q
                tail += 1
    return dist.reshape(H, W), parent, action, found


def walk_search(open_, safe, sx, sy, goal, max_nodes=0):
    """Breadth-first search over walker positions from (sx, sy).

    Returns ``(dist, parent, action, found)``: dist int32 (H, W) moves from the start (-1:
    not reached); parent int32 (H*W,) the position each was reached from; action int8 (H*W,)
    the move that reached it; found: the flat index of the first position other than the start
    with ``goal[y, x] != 0`` (the search stops there), or -1.  At most ``max_nodes`` positions
    are reached (0: no limit)."""
    flags, land = cell_flags(np.asarray(open_, np.uint8), np.asarray(safe, np.uint8))
    return _search(flags, land, int(sx), int(sy), np.asarray(goal, np.uint8), int(max_nodes))


def open_mask(world) -> np.ndarray:
    """uint8 (H, W): 1 where the cell is not solid."""
    return (M.SOLID[world.mat] == 0).astype(np.uint8)


def hazard_free(world, open_=None) -> np.ndarray:
    """bool (H, W): open cells a walker may pass: no fire or lava in or beside the cell, less
    than SWIM_LEVEL liquid in it and in each 4-neighbour (no swimming), less than GAS_CHOKE gas
    in it.  ``open_`` overrides which cells count as open (the travel planner opens the
    player's own cell)."""
    mat = world.mat
    if open_ is None:
        open_ = open_mask(world)
    hot = (world.fluid(M.LAVA) > 0) | (mat == M.FIRE)
    wet = world.liquid_total() >= SWIM_LEVEL
    bad = grow4(hot) | grow4(wet)
    return (open_ != 0) & ~bad & (world.gas_total() < GAS_CHOKE)


def dry_safe(world, open_=None) -> np.ndarray:
    """uint8 (H, W): generation's walker cells: ``hazard_free`` and holding no fluid at all
    (the dry path of ``generation.drypath``).  Stricter than what travel allows, so a walk
    generation guarantees is one travel finds."""
    from inprofundis_tui.generation.drypath import passable

    return (hazard_free(world, open_) & (passable(world) != 0)).astype(np.uint8)


def grow4(mask: np.ndarray) -> np.ndarray:
    out = mask.copy()
    out[1:] |= mask[:-1]
    out[:-1] |= mask[1:]
    out[:, 1:] |= mask[:, :-1]
    out[:, :-1] |= mask[:, 1:]
    return out


def walk_route(world, open_=None, safe=None):
    """One shortest walk from ``world.start`` to ``world.exit``: [(action, (x, y)), ...]
    (None: there is none; [] when the start is the exit)."""
    if world.start is None or world.exit is None:
        return None
    if open_ is None:
        open_ = open_mask(world)
    if safe is None:
        safe = dry_safe(world, open_)
    goal = np.zeros(open_.shape, np.uint8)
    ex, ey = world.exit
    goal[ey, ex] = 1
    sx, sy = world.start
    if (sx, sy) == (ex, ey):
        return []
    _dist, parent, action, found = walk_search(open_, safe, sx, sy, goal, 0)
    return unwind(parent, action, found, open_.shape[1])


def unwind(parent, action, found, width):
    """The plan [(action name, (x, y)), ...] that reaches flat index ``found`` (None if -1)."""
    if found < 0:
        return None
    plan = []
    p = int(found)
    while int(parent[p]) >= 0:
        plan.append((ACTIONS[int(action[p])], (p % width, p // width)))
        p = int(parent[p])
    return plan[::-1]


def move_cells(start, action, end) -> list[tuple[int, int]]:
    """Every cell the player occupies during one move from ``start`` to ``end`` (falls and the
    step's cell above the player included)."""
    x, y = start
    ex, ey = end
    if action in ("left", "right") and ey < y:  # a step: up, then across
        return [(x, y - 1), (ex, ey)]
    if action in ("left", "right"):
        return [(ex, yy) for yy in range(y, ey + 1)]
    if action == "down":
        return [(x, yy) for yy in range(y + 1, ey + 1)]
    return [(ex, ey)]


def route_cells(world, route=None, open_=None) -> np.ndarray | None:
    """bool (H, W): the cells a shortest walk from the start to the exit passes (None: no walk)."""
    if open_ is None:
        open_ = open_mask(world)
    if route is None:
        route = walk_route(world, open_)
    if route is None:
        return None
    out = np.zeros(open_.shape, bool)
    pos = world.start
    out[pos[1], pos[0]] = True
    for action, to in route:
        for cx, cy in move_cells(pos, action, to):
            out[cy, cx] = True
        pos = to
    return out


def has_walk(world) -> bool:
    """The exit can be reached from the start by the walker, on dry ground."""
    return walk_route(world) is not None
