"""Hand-shaped features carved into a smoothed cave: shafts and ledges.

Cellular automata make rounded chambers; a side-view cave also wants vertical *shafts* (water
drains down them as waterfalls during the warm-up) and *ledges* (shelves sticking out of a
chamber wall, some with a lip that holds a little pool).  Each feature is placed only where it
cannot cut the cave apart (the conditions are checked beside the code), and every choice comes
from the counter hash of (key, feature number, purpose).

Grids here are uint8 ``open_`` arrays (1 open, 0 rock), full resolution, edited in place.
"""

from __future__ import annotations

from inprofundis_tui.core.hashjit import hash4
from inprofundis_tui.core.jitconfig import kernel

P_X, P_Y, P_LEN, P_SIDE, P_LIP, P_WIDTH = 1, 2, 3, 4, 5, 6


@kernel
def carve_shafts(open_, key, count, max_rock):
    """Try ``count`` shafts: from a chamber floor, dig straight down through at most
    ``max_rock`` rows of rock into the open space below.  Returns how many were dug.

    A shaft only ever joins two open cells through rock, so it adds connections and never
    removes one.  Width 1 or 2 (hash), so some are chutes a player can fall through.
    """
    H, W = open_.shape
    dug = 0
    for i in range(count):
        x = 1 + hash4(key, i, P_X, 0) % (W - 3)
        y = 1 + hash4(key, i, P_Y, 0) % (H - 3)
        # Walk down to the floor of whatever open space (x, y) is in.
        if open_[y, x] == 0:
            continue
        while y + 1 < H - 1 and open_[y + 1, x] != 0:
            y += 1
        width = 1 + (hash4(key, i, P_WIDTH, 0) & 1)
        if x + width >= W - 1:
            continue
        # Rock thickness below, for every column of the shaft.
        bottom = -1
        ok = True
        for dx in range(width):
            if open_[y, x + dx] == 0:
                ok = False
                break
            yy = y + 1
            while yy < H - 1 and open_[yy, x + dx] == 0:
                yy += 1
            if yy >= H - 1 or yy - y - 1 > max_rock or yy - y - 1 == 0:
                ok = False
                break
            if yy > bottom:
                bottom = yy
        if not ok:
            continue
        for dx in range(width):
            yy = y + 1
            while yy < H - 1 and open_[yy, x + dx] == 0:
                open_[yy, x + dx] = 1
                yy += 1
        dug += 1
    return dug


@kernel
def add_ledges(open_, key, count, min_gap, lip_percent):
    """Try ``count`` ledges: a one-row rock shelf from a chamber wall, a fifth to two fifths of the
    way across (at most 16 cells).  Returns how many were added.

    Placed only where the rows above and below are open all along the shelf and one cell past
    its tip, so the open cells around it stay connected through those rows; a lip (one rock
    cell on the tip, making a little basin) also needs the row above that open.
    """
    H, W = open_.shape
    added = 0
    for i in range(count):
        x = 1 + hash4(key, i, P_X, 1) % (W - 2)
        y = 3 + hash4(key, i, P_Y, 1) % max(H - 6, 1)
        if y + 1 >= H - 1 or open_[y, x] == 0:
            continue
        xl = x
        while xl - 1 >= 0 and open_[y, xl - 1] != 0:
            xl -= 1
        xr = x
        while xr + 1 < W and open_[y, xr + 1] != 0:
            xr += 1
        gap = xr - xl + 1
        if gap < min_gap:
            continue
        # A fifth to two fifths of the way across, and never a long girder: 3..16 cells.
        length = min(gap * (20 + hash4(key, i, P_LEN, 1) % 21) // 100,
                     3 + hash4(key, i, P_LEN, 2) % 14)
        if length < 3:
            continue
        from_left = (hash4(key, i, P_SIDE, 1) & 1) == 0
        lip = (hash4(key, i, P_LIP, 1) % 100) < lip_percent
        if from_left:
            a = xl
            b = xl + length - 1
            tip = b
            c0 = xl
            c1 = b + 1
        else:
            a = xr - length + 1
            b = xr
            tip = a
            c0 = a - 1
            c1 = xr
        ok = True
        top_row = y - 2 if lip else y - 1
        for yy in range(top_row, y + 2):
            if yy == y:
                continue
            for xx in range(c0, c1 + 1):
                if open_[yy, xx] == 0:
                    ok = False
                    break
            if not ok:
                break
        if not ok:
            continue
        for xx in range(a, b + 1):
            open_[y, xx] = 0
        if lip:
            open_[y - 1, tip] = 0
        added += 1
    return added
