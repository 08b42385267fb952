"""Where the player starts ('@') and the floors the exit ('>') is chosen among.

Both stand on dry floor: a *passable* cell of the main cave (open, holding no liquid and no
gas once the warm-up has moved the water into its basins: the caller passes that mask, see
``generation.drypath``) with a solid cell below and a passable one above.  The start is high
up (the top third, if it has such a floor), a hashed pick; the *far floors* are those at least
``FAR_SHARE`` percent of the farthest dry walking distance (breadth-first through passable
cells).  ``generation.ladders.place_exit`` picks the exit among them, the one the game's walker
reaches most cheaply."""

from __future__ import annotations

import numpy as np

from inprofundis_tui.generation.noise import white_noise
from inprofundis_tui.generation.regions import bfs_distance

FAR_SHARE = 75  # percent of the farthest distance an exit must reach


def standing_cells(passable: np.ndarray, solid: np.ndarray, main: np.ndarray) -> np.ndarray:
    """bool (H, W): dry floor cells of the main cave with headroom."""
    ok = main & (passable != 0)
    ok[-1, :] = False
    ok[0, :] = False
    ok[:-1] &= solid[1:]  # something solid below
    ok[1:] &= passable[:-1] != 0  # dry open air above
    return ok


def _pick(mask: np.ndarray, rank: np.ndarray) -> tuple[int, int] | None:
    """The cell of ``mask`` with the lowest ``rank`` (ties: scan order), as (x, y)."""
    ys, xs = np.nonzero(mask)
    if len(ys) == 0:
        return None
    i = int(np.argmin(rank[ys, xs]))
    return int(xs[i]), int(ys[i])


def place_start(passable, solid, main, key):
    """``(start, stand, rank)``: the start (None when this cave has no floor to stand on), the
    standing cells and the hashed rank that breaks ties between them."""
    H, W = passable.shape
    passable = passable.astype(np.uint8)
    stand = standing_cells(passable, solid, main)
    if not stand.any():
        return None, stand, None
    rank = white_noise(H, W, key, 11)
    top = stand.copy()
    top[H // 3 :] = False
    return _pick(top if top.any() else stand, rank), stand, rank


def far_floor(passable, stand, start, min_distance):
    """``(far, dist)``: the standing cells at least FAR_SHARE percent of the farthest dry walking
    distance from ``start`` (None when even the farthest is nearer than ``min_distance``)."""
    dist = bfs_distance(passable.astype(np.uint8), start[0], start[1])
    reach = stand & (dist > 0)
    if not reach.any():
        return None, dist
    far = int(dist[reach].max())
    if far < min_distance:
        return None, dist
    return reach & (dist.astype(np.int64) * 100 >= far * FAR_SHARE), dist
