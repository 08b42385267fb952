"""Passable cells and the 4-connected dry path from the start to the exit.

A cell is *passable* when it is open (air or moss: not solid, not fire) and holds no liquid and
no gas.  The far floors the exit is chosen among are measured along passable cells; the walk
the generator guarantees (``generation.walkable``: the game's moves on foot) keeps to passable
cells too, and is stricter: a 4-connected dry path need not be one a player can walk under
gravity."""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.generation.regions import bfs_distance


def passable(world) -> np.ndarray:
    """uint8 (H, W): 1 where a walker may stand (open, no fluid at all)."""
    mat = world.mat
    ok = (M.SOLID[mat] == 0) & (mat != M.FIRE)
    ok &= world.liquid_total() == 0
    ok &= world.gas_total() == 0
    return ok.astype(np.uint8)


def dry_distance(world) -> np.ndarray:
    """int32 (H, W): walking steps from the start through passable cells (-1: unreachable)."""
    x, y = world.start
    return bfs_distance(passable(world), x, y)


def has_dry_path(world) -> bool:
    if world.start is None or world.exit is None:
        return False
    ex, ey = world.exit
    return int(dry_distance(world)[ey, ex]) >= 0


def path_cells(world) -> np.ndarray | None:
    """bool (H, W): one shortest dry path from the start to the exit (None: there is none).

    Walked back from the exit, always to the first neighbour (up, right, down, left) one step
    nearer, so the path is a function of the world alone."""
    dist = dry_distance(world)
    x, y = world.exit
    d = int(dist[y, x])
    if d < 0:
        return None
    H, W = dist.shape
    out = np.zeros((H, W), bool)
    out[y, x] = True
    while d > 0:
        for dx, dy in ((0, -1), (1, 0), (0, 1), (-1, 0)):
            nx, ny = x + dx, y + dy
            if 0 <= nx < W and 0 <= ny < H and int(dist[ny, nx]) == d - 1:
                x, y, d = nx, ny, d - 1
                break
        out[y, x] = True
    return out
