"""Fast settle ("QuickWater"): move every body of water straight to where it comes to rest.

Terraria settles a new world's liquids with many quick passes of its liquid update; here the end
state is computed directly, on the segment graph of ``generation.segments``:

1. All water is lifted out of the world as *pour items*: the water of neighbouring cells of a
   row that go to the same segment first (the one below where they hang over open space, their
   own where they sit on rock), with the x of their centre of mass.  Items are poured back one
   by one, bottom row first, so water that started low is in place before water from above lands
   on it.
2. A pour *descends*: while the segment it is in has a *hole* (an open cell below that is not
   full), it moves to the non-full segment below nearest to where it arrived, and falls on.
3. It lands in a segment with no hole.  That segment belongs to a *lake* (found with a
   union-find) or starts a new one.  A lake is its current *surface*: the segments of one row
   connected to it through full water below.  Water added to a lake spreads over its whole
   surface; when the surface is full it becomes solid water and the lake rises one row: the new
   surface is every segment above the old one.  That is what pressure would do (a U-tube's legs
   fill together), and it is also at rest under today's pressure-free rules.
4. If a new surface holds a segment with a hole, the lake *spills*: it keeps its surface row
   empty and sends all further water to the hole nearest to where that water arrived, to
   descend again as in step 2.  A lake below fills, rises, and on reaching the spill segment
   the two lakes merge into one.
5. Write back: full segments get 8 units per cell; each lake's surface gets its units spread as
   evenly as whole units allow (every cell L or L+1), first cells first.

Why the result is at rest under the "level" rules and the default "pressure" rules, whatever
the flags or the tick: every water cell with open space below sits on a full cell (no fall, no
pour), and every row of open cells connected to water holds levels within one unit of each
other, bounded by solid cells (no sideways move needs a 2-unit gradient, no plateau transfer
finds a cell two units lower).  Pressure moves nothing either: a body's full rows lie under its
lake's surface row, whose cells hold L or L+1, so no source stands two units over a target (a
full cell under rock below the surface row is no higher than the surface row's floor).
``tests/test_settle.py`` checks this on random worlds.

Mass: units are moved, never created: the kernel returns any units it could not place
(``leftover``, expected 0) and the caller keeps the original water if it is not 0.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.jitconfig import kernel
from inprofundis_tui.generation.segments import Segments

CAP = 8

LAKE_OPEN = 0
LAKE_SPILLING = 1
LAKE_SEALED = 2  # the surface has nothing above it: the lake fills its whole cavity



def gap_to(x, lo, hi):
    """Distance from column x to the span [lo, hi] and the span's column nearest to x.
    Scalars only, so calling it from a kernel's loop costs nothing."""
    if x < lo:
        return lo - x, lo
    if x > hi:
        return x - hi, hi
    return 0, x


gap_to = kernel(gap_to)

@kernel
def collect_sources(water, seg_id):
    """The world's water as pour items (units, first segment, arrival x), bottom row first.

    Water over an open cell falls straight into the segment below at its own x; water over rock
    spreads along its own segment.  Neighbouring cells of one row with the same first segment
    form one item (its x: their centre of mass, in integers), so a wide sheet of water over two
    basins still sends each part to the basin under it.
    """
    H, W = water.shape
    n = 0
    for y in range(H):
        for x in range(W):
            if water[y, x] != 0:
                n += 1
    units = np.empty(n, np.int64)
    first = np.empty(n, np.int32)
    arrive = np.empty(n, np.int32)
    k = -1
    for y in range(H - 1, -1, -1):
        cur = -1
        prev_x = -2
        moment = 0
        for x in range(W):
            v = np.int64(water[y, x])
            if v == 0:
                continue
            t = seg_id[y, x]
            if y + 1 < H and seg_id[y + 1, x] >= 0:
                t = seg_id[y + 1, x]
            if t != cur or x != prev_x + 1:
                if k >= 0 and cur >= 0:
                    arrive[k] = moment // units[k]
                k += 1
                units[k] = 0
                first[k] = t
                moment = 0
                cur = t
            units[k] += v
            moment += v * x
            prev_x = x
        if k >= 0 and cur >= 0:
            arrive[k] = moment // units[k]
    m = k + 1
    return units[:m].copy(), first[:m].copy(), arrive[:m].copy()


@kernel
def pour_sources(seg_y, seg_x0, seg_x1, below_start, below, above_start, above, src_units,
                 src_seg, src_x):
    """Pour every source item into the segment graph, in order.

    Returns ``(full, parent, head, nxt, lake_units, lake_state, leftover, anomalies)``:
    ``full[s]`` marks full segments; lake roots (``parent[k] == k``) with state LAKE_OPEN carry
    ``lake_units[k]`` units on the surface list starting at ``head[k]`` (linked by ``nxt``).
    ``anomalies`` counts internal surprises (a merge across rows); tests expect 0.
    """
    n = seg_y.shape[0]
    full = np.zeros(n, np.uint8)
    owner = np.full(n, -1, np.int32)
    holes = np.empty(n, np.int32)
    for s in range(n):
        holes[s] = below_start[s + 1] - below_start[s]
    nxt = np.full(n, -1, np.int32)
    stamp = np.zeros(n, np.int32)
    parent = np.empty(n, np.int32)
    head = np.full(n, -1, np.int32)
    tail = np.full(n, -1, np.int32)
    cells = np.zeros(n, np.int64)
    lake_units = np.zeros(n, np.int64)
    lake_state = np.zeros(n, np.uint8)
    n_lakes = 0
    stamp_now = 0
    leftover = 0
    anomalies = 0

    # Items come bottom row first: lower water is in place before higher water lands on it.
    for item in range(src_units.shape[0]):
        V = src_units[item]
        s = src_seg[item]
        x = int(src_x[item])
        while V > 0:
            # -- descend through holes to a segment that can hold water (or one a lake owns).
            while owner[s] < 0 and holes[s] > 0:
                best = -1
                best_d = 1 << 30
                best_x = x
                for i in range(below_start[s], below_start[s + 1]):
                    b = below[i]
                    if full[b] != 0:
                        continue
                    lo = max(seg_x0[s], seg_x0[b])
                    hi = min(seg_x1[s], seg_x1[b])
                    d, bx = gap_to(x, lo, hi)
                    if d < best_d:  # ties: the leftmost hole (links are in x order)
                        best = b
                        best_d = d
                        best_x = bx
                s = best
                x = best_x
            if owner[s] >= 0:
                k = owner[s]
                while parent[k] != k:
                    parent[k] = parent[parent[k]]
                    k = parent[k]
            else:
                k = n_lakes
                n_lakes += 1
                parent[k] = k
                head[k] = s
                tail[k] = s
                nxt[s] = -1
                owner[s] = k
                cells[k] = seg_x1[s] - seg_x0[s] + 1
                lake_units[k] = 0
                lake_state[k] = LAKE_OPEN
            # -- add V units to lake k, rising row by row.
            while V > 0:
                if lake_state[k] == LAKE_SEALED:
                    leftover += V
                    V = 0
                    break
                if lake_state[k] == LAKE_SPILLING:
                    # Over the brim: the water runs along the surface row to the hole nearest
                    # to where it arrived, and falls on from there.  (Splitting it between all
                    # holes was tried: barely closer to what ticks do, and many times slower.)
                    best = -1
                    best_d = 1 << 30
                    best_x = x
                    u = head[k]
                    while u >= 0:
                        if holes[u] > 0:
                            for i in range(below_start[u], below_start[u + 1]):
                                b = below[i]
                                if full[b] != 0:
                                    continue
                                lo = max(seg_x0[u], seg_x0[b])
                                hi = min(seg_x1[u], seg_x1[b])
                                d, bx = gap_to(x, lo, hi)
                                if d < best_d:
                                    best = b
                                    best_d = d
                                    best_x = bx
                        u = nxt[u]
                    s = best
                    x = best_x
                    break  # back to the descent, from the hole
                free = CAP * cells[k] - lake_units[k]
                if V < free:
                    lake_units[k] += V
                    V = 0
                    break
                V -= free
                # The surface is full: it turns to solid water and the lake rises a row.
                t = head[k]
                row = seg_y[t]
                while t >= 0:
                    full[t] = 1
                    for i in range(above_start[t], above_start[t + 1]):
                        holes[above[i]] -= 1
                    t = nxt[t]
                stamp_now += 1
                new_head = -1
                new_tail = -1
                new_cells = 0
                new_units = 0
                t = head[k]
                while t >= 0:
                    t_next = nxt[t]
                    for i in range(above_start[t], above_start[t + 1]):
                        a = above[i]
                        if stamp[a] == stamp_now:
                            continue
                        stamp[a] = stamp_now
                        o = owner[a]
                        if o < 0:
                            owner[a] = k
                            nxt[a] = -1
                            if new_tail >= 0:
                                nxt[new_tail] = a
                            else:
                                new_head = a
                            new_tail = a
                            new_cells += seg_x1[a] - seg_x0[a] + 1
                            continue
                        r = o
                        while parent[r] != r:
                            parent[r] = parent[parent[r]]
                            r = parent[r]
                        if r == k:
                            continue
                        # Another lake's surface on the row above: merge it into this one.
                        u = head[r]
                        while u >= 0:
                            u_next = nxt[u]
                            if seg_y[u] != row - 1:
                                anomalies += 1
                            stamp[u] = stamp_now
                            nxt[u] = -1
                            if new_tail >= 0:
                                nxt[new_tail] = u
                            else:
                                new_head = u
                            new_tail = u
                            new_cells += seg_x1[u] - seg_x0[u] + 1
                            u = u_next
                        new_units += lake_units[r]
                        lake_units[r] = 0
                        head[r] = -1
                        parent[r] = k
                    t = t_next
                head[k] = new_head
                tail[k] = new_tail
                cells[k] = new_cells
                lake_units[k] = new_units
                if new_head < 0:
                    lake_state[k] = LAKE_SEALED
                else:
                    lake_state[k] = LAKE_OPEN
                    u = new_head
                    while u >= 0:
                        if holes[u] > 0:
                            lake_state[k] = LAKE_SPILLING
                            break
                        u = nxt[u]
                    if lake_state[k] == LAKE_SPILLING and new_units > 0:
                        # Cannot happen (a spilling surface never receives water), but never
                        # lose units: route them down the hole with the rest.
                        anomalies += 1
                        V += new_units
                        lake_units[k] = 0
    return full, parent, head, nxt, lake_units, lake_state, leftover, anomalies


@kernel
def write_water(water, flags, seg_y, seg_x0, seg_x1, full, parent, head, nxt, lake_units, lake_state):
    """Write the poured state into ``water`` (and clear ``flags``, which rest does not need)."""
    H, W = water.shape
    for y in range(H):
        for x in range(W):
            water[y, x] = 0
            flags[y, x] = 0
    n = seg_y.shape[0]
    for s in range(n):
        if full[s] != 0:
            y = seg_y[s]
            for x in range(seg_x0[s], seg_x1[s] + 1):
                water[y, x] = CAP
    for k in range(n):
        if parent[k] != k or lake_state[k] != LAKE_OPEN or lake_units[k] == 0 or head[k] < 0:
            continue
        n_cells = 0
        t = head[k]
        while t >= 0:
            n_cells += seg_x1[t] - seg_x0[t] + 1
            t = nxt[t]
        level = lake_units[k] // n_cells
        extra = lake_units[k] - level * n_cells  # this many cells get level + 1
        t = head[k]
        while t >= 0:
            y = seg_y[t]
            for x in range(seg_x0[t], seg_x1[t] + 1):
                if extra > 0:
                    water[y, x] = level + 1
                    extra -= 1
                else:
                    water[y, x] = level
            t = nxt[t]


def quick_settle(world, segments: Segments | None = None) -> dict:
    """Move the world's water in place to where it rests.  Returns diagnostics.

    The keys: ``segments``, ``leftover`` (units that found no place; the water is then left
    untouched) and ``anomalies`` (internal surprises, expected 0).
    """
    solid = M.SOLID
    seg = segments if segments is not None else Segments(world.mat, solid)
    n = len(seg)
    if n == 0 or not world.water.any():
        return {"segments": n, "leftover": 0, "anomalies": 0}
    units, first, arrive = collect_sources(world.water, seg.seg_id)
    full, parent, head, nxt, lake_units, lake_state, leftover, anomalies = pour_sources(
        seg.y, seg.x0, seg.x1, seg.below_start, seg.below, seg.above_start, seg.above, units,
        first, arrive
    )
    if leftover == 0:
        write_water(world.water, world.flags, seg.y, seg.x0, seg.x1, full, parent, head, nxt,
                    lake_units, lake_state)
    return {"segments": n, "leftover": int(leftover), "anomalies": int(anomalies)}
