"""Where the player starts ('@') and where the exit ('>') is.

Both stand on dry floor: an open cell of the main cave, rock below, open air above, and no water
there once the warm-up has moved the water into its basins (the caller passes that settled
water).  The start is high up (the top third, if it has such a floor), the exit is far away
along the cave: among the floors at least ``FAR_SHARE`` percent of the farthest walking
distance, a hashed pick.  The walk is a breadth-first search through open cells, so a found exit
is reachable from the start by construction.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.generation.noise import white_noise
from inprofundis_tui.generation.regions import bfs_distance

FAR_SHARE = 75  # percent of the farthest distance an exit must reach


def standing_cells(open_: np.ndarray, main: np.ndarray, settled_water: np.ndarray) -> np.ndarray:
    """bool (H, W): dry floor cells of the main cave with headroom."""
    ok = main & (settled_water == 0)
    ok[-1, :] = False
    ok[0, :] = False
    ok[:-1] &= open_[1:] == 0  # rock below
    ok[1:] &= (open_[:-1] != 0) & (settled_water[:-1] == 0)  # dry open air above
    return ok


def _pick(mask: np.ndarray, rank: np.ndarray) -> tuple[int, int] | None:
    """The cell of ``mask`` with the lowest ``rank`` (ties: scan order), as (x, y)."""
    ys, xs = np.nonzero(mask)
    if len(ys) == 0:
        return None
    i = int(np.argmin(rank[ys, xs]))
    return int(xs[i]), int(ys[i])


def place_markers(open_, main, settled_water, key, min_distance):
    """Return ``(start, exit, distance)`` or None when this cave has no good pair."""
    H, W = open_.shape
    stand = standing_cells(open_, main, settled_water)
    if not stand.any():
        return None
    rank = white_noise(H, W, key, 11)
    top = stand.copy()
    top[H // 3 :] = False
    start = _pick(top if top.any() else stand, rank)
    dist = bfs_distance(open_, start[0], start[1])
    reach = stand & (dist > 0)
    if not reach.any():
        return None
    far = int(dist[reach].max())
    if far < min_distance:
        return None
    exit_ = _pick(reach & (dist.astype(np.int64) * 100 >= far * FAR_SHARE), rank)
    return start, exit_, int(dist[exit_[1], exit_[0]])
