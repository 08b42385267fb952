"""Limited sight: which cells the explorer sees from its cell (rays through open cells).

The article: limited visibility hides that only part of the world is updated.  A cell is seen
when a straight ray from the player reaches it before any solid cell (the solid cell that
stops the ray is seen too: walls are visible).  Plain Python over a small window (radius
``r``): about 8r rays of r steps.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M


def light_radius(depth: int) -> int:
    """Deeper caves are darker: 10 cells at depth 1, one less per two depths, at least 5."""
    return max(5, 10 - (depth - 1) // 2)


def visible_cells(world, x: int, y: int, r: int) -> np.ndarray:
    """bool (H, W): cells seen from (x, y) within radius r."""
    H, W = world.height, world.width
    seen = np.zeros((H, W), bool)
    solid = M.SOLID[world.mat].astype(bool)
    seen[y, x] = True
    r2 = r * r + r
    edge = []
    for i in range(-r, r + 1):
        edge += [(i, -r), (i, r), (-r, i), (r, i)]
    for ex, ey in edge:
        steps = max(abs(ex), abs(ey))
        for s in range(1, steps + 1):
            dx = round(ex * s / steps)
            dy = round(ey * s / steps)
            if dx * dx + dy * dy > r2:
                break
            cx, cy = x + dx, y + dy
            if not (0 <= cx < W and 0 <= cy < H):
                break
            seen[cy, cx] = True
            if solid[cy, cx]:
                break
    return seen
