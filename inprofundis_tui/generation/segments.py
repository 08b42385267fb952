"""Row segments of open space: the units the fast settle reasons in.

A *segment* is a maximal horizontal run of open cells in one row, bounded by solid cells or the
world's edge.  Under the default water rules every water body at rest is made of whole segments:
a segment is either empty, full (8 units in every cell), or a surface whose cells differ by at
most one unit.  Segments touch only vertically, so the open space becomes a graph with *below*
links (the segments of row y+1 under a segment's open cells) and *above* links (row y-1).

Segment ids grow with the row and, within a row, with x: id order is the top-down scan order.
Links are stored in CSR form (``start[s]..start[s+1]`` indexes ``links``), in increasing x.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core.jitconfig import kernel


@kernel
def find_segments(mat, solid):
    """Label every open cell with its segment id (-1 in solid cells).

    Returns ``(seg_id, seg_y, seg_x0, seg_x1)``; x0..x1 is inclusive.
    """
    H, W = mat.shape
    n = 0
    for y in range(H):
        prev = False
        for x in range(W):
            o = solid[mat[y, x]] == 0
            if o and not prev:
                n += 1
            prev = o
    seg_id = np.full((H, W), -1, np.int32)
    seg_y = np.empty(n, np.int32)
    seg_x0 = np.empty(n, np.int32)
    seg_x1 = np.empty(n, np.int32)
    k = -1
    for y in range(H):
        prev = False
        for x in range(W):
            o = solid[mat[y, x]] == 0
            if o:
                if not prev:
                    k += 1
                    seg_y[k] = y
                    seg_x0[k] = x
                seg_x1[k] = x
                seg_id[y, x] = k
            prev = o
    return seg_id, seg_y, seg_x0, seg_x1


@kernel
def link_segments(seg_id, seg_y, seg_x0, seg_x1, dy):
    """CSR lists of the distinct segments in row y+dy under/over each segment's cells.

    ``dy`` is +1 for below links, -1 for above links.  Returns ``(start, links)``.
    """
    H = seg_id.shape[0]
    n = seg_y.shape[0]
    start = np.zeros(n + 1, np.int64)
    for s in range(n):
        y2 = seg_y[s] + dy
        c = 0
        if 0 <= y2 < H:
            last = -1
            for x in range(seg_x0[s], seg_x1[s] + 1):
                t = seg_id[y2, x]
                if t >= 0 and t != last:
                    c += 1
                    last = t
        start[s + 1] = start[s] + c
    links = np.empty(start[n], np.int32)
    for s in range(n):
        y2 = seg_y[s] + dy
        i = start[s]
        if 0 <= y2 < H:
            last = -1
            for x in range(seg_x0[s], seg_x1[s] + 1):
                t = seg_id[y2, x]
                if t >= 0 and t != last:
                    links[i] = t
                    i += 1
                    last = t
    return start, links


class Segments:
    """The segment graph of one world's solid layout (recompute when rock changes)."""

    def __init__(self, mat: np.ndarray, solid_table: np.ndarray):
        self.seg_id, self.y, self.x0, self.x1 = find_segments(mat, solid_table)
        self.below_start, self.below = link_segments(self.seg_id, self.y, self.x0, self.x1, 1)
        self.above_start, self.above = link_segments(self.seg_id, self.y, self.x0, self.x1, -1)

    def __len__(self) -> int:
        return int(self.y.shape[0])
