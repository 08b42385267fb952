"""Limited sight: which cells the explorer sees from its cell (rays through open cells).

The article: limited visibility hides that only part of the world is updated.  A cell is seen
when a straight ray from the player reaches it before any solid cell (the solid cell that
stops the ray is seen too: walls are visible) and it is lit: within the player's own light
(``light_radius``), or next to something that glows (fire, lava) within twice that -- a lava
lake shows across a dark cavern.  Plain Python over a small window: about 16r rays of 2r steps.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M

LAVA_LAYER = 1 + M.LAVA  # cells[0] is mat; fluid layers follow in FLUIDS order


def light_radius(depth: int) -> int:
    """Deeper caves are darker: 10 cells at depth 1, one less per two depths, at least 5."""
    return max(5, 10 - (depth - 1) // 2)


def _glow(world, x0, y0, x1, y1) -> np.ndarray | None:
    """bool window: cells lit by fire or lava in or beside them (None: nothing glows)."""
    mat = world.mat[y0:y1, x0:x1]
    src = (mat == M.FIRE) | (world.cells[LAVA_LAYER, y0:y1, x0:x1] > 0)
    if not src.any():
        return None
    lit = src.copy()
    lit[1:] |= src[:-1]
    lit[:-1] |= src[1:]
    lit[:, 1:] |= src[:, :-1]
    lit[:, :-1] |= src[:, 1:]
    return lit


def visible_cells(world, x: int, y: int, r: int) -> np.ndarray:
    """bool (H, W): cells seen from (x, y) with a light of radius r."""
    H, W = world.height, world.width
    seen = np.zeros((H, W), bool)
    solid = M.SOLID[world.mat].astype(bool)
    seen[y, x] = True
    far = 2 * r
    x0, y0 = max(0, x - far), max(0, y - far)
    glow = _glow(world, x0, y0, min(W, x + far + 1), min(H, y + far + 1))
    reach = far if glow is not None else r
    r2 = r * r + r
    f2 = reach * reach + reach
    edge = []
    for i in range(-reach, reach + 1):
        edge += [(i, -reach), (i, reach), (-reach, i), (reach, i)]
    for ex, ey in edge:
        steps = max(abs(ex), abs(ey))
        for s in range(1, steps + 1):
            dx = round(ex * s / steps)
            dy = round(ey * s / steps)
            d2 = dx * dx + dy * dy
            if d2 > f2:
                break
            cx, cy = x + dx, y + dy
            if not (0 <= cx < W and 0 <= cy < H):
                break
            if d2 <= r2 or glow[cy - y0, cx - x0]:
                seen[cy, cx] = True
            if solid[cy, cx]:
                break
    return seen
