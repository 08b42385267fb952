"""The water automaton (SPEC section 5): one readable source for both engines.

``water_tick`` is plain Python written in the subset numba compiles.  ``simulation.engine``
compiles it with ``jitconfig.kernel`` for ``--engine numba`` and calls its ``.py_func`` for
``--engine python``, so the two engines cannot drift apart.  Integer arithmetic only; values are
read with ``int(...)`` so numpy scalar types never change the arithmetic between the engines.

The rule is written inline in the loop on purpose: in numba 0.68 a per-cell helper that takes
arrays ran 8-10x slower than the same code inline (reference counting of array arguments);
helpers that take only scalars (the hash) cost nothing.

Visit order: rows from the bottom up; within a row, left-to-right or right-to-left, alternating
with (row + tick) parity.  ``mark`` holds a per-call row stamp: a cell whose stamp equals the
current row's is *nocalc* -- it received water during this tick and is not processed again.
Only the row being processed can hold nocalc cells that are still to be visited (water moves down
into already-processed rows or sideways), so one row of marks is enough.

Rulesets (``rules`` argument):
- ``RULES_CLASSIC`` (0): the article's rules as written, with its two flaws.
- ``RULES_LEVEL`` (1, the default "level"): the same falling rules; sideways moves only go
  down a gradient of at least 2 units, plus a plateau transfer that levels 1-unit steps.

Why the default ruleset always comes to rest (written down so it stays true): every move it makes
strictly decreases the pair (potential energy, sum of squared levels) in lexicographic order.
Falling and pouring lower water by a row.  A sideways move of one unit from level v to a
neighbour at level n <= v-2 changes the sum of squares by 2(n - v + 1) < 0.  The plateau transfer
moves one unit from level v, across a run of cells at level v-1, to a cell at level <= v-2:
again 2(n - v + 1) < 0.  The pair is a bounded integer, so moves stop: the world comes to rest.
At rest no neighbours differ by 2 or more on a supported surface and no 1-unit step leads down to
a lower cell across a plateau, i.e. every connected surface is level to within one unit.

Returned value: the number of cells whose state (water or flags) differs after the tick from
before it -- exact, computed from a snapshot of each row taken just before the row can change.
"""

from __future__ import annotations

from inprofundis_tui.simulation.hashjit import hash5
from inprofundis_tui.simulation.jitconfig import kernel

RULES_CLASSIC = 0
RULES_LEVEL = 1

RULESET_NAMES = {"classic": RULES_CLASSIC, "level": RULES_LEVEL}
DEFAULT_RULES = "level"

CAP = 8
HAS_DIR = 1
DIR_RIGHT = 2
PURPOSE_TIE = 1


def water_tick(mat, water, flags, solid, seed, tick, rules, mark, snap_w, snap_f):
    """Advance the water of one world by one tick, in place.  Returns the changed-cell count.

    mat, water, flags: uint8 (H, W).  solid: uint8 per material id (1 blocks liquid).
    mark: int64 (W,) scratch.  snap_w, snap_f: uint8 (3, W) scratch (row snapshots).
    """
    H = water.shape[0]
    W = water.shape[1]
    classic = rules == RULES_CLASSIC
    changed = 0
    for i in range(W):
        mark[i] = 0
    stamp = 0
    # The snapshot slot of row y is y % 3: rows y-1, y and y+1 are live at once.
    for x in range(W):
        snap_w[(H - 1) % 3, x] = water[H - 1, x]
        snap_f[(H - 1) % 3, x] = flags[H - 1, x]
    for y in range(H - 1, -1, -1):
        stamp += 1
        if y > 0:
            # Row y-1 cannot have changed yet: processing rows >= y only writes rows >= y.
            t = (y - 1) % 3
            for x in range(W):
                snap_w[t, x] = water[y - 1, x]
                snap_f[t, x] = flags[y - 1, x]
        has_below = y + 1 < H
        rtl = ((y + tick) & 1) == 1
        for i in range(W):
            x = W - 1 - i if rtl else i
            v = int(water[y, x])
            if v == 0:
                continue
            if mark[x] == stamp:
                continue  # nocalc: received water this tick
            f = int(flags[y, x])

            # -- steps 1 and 2: fall whole into an empty cell below, or pour what fits.
            if has_below and solid[mat[y + 1, x]] == 0:
                b = int(water[y + 1, x])
                if b < CAP:
                    room = CAP - b
                    if v <= room:
                        water[y + 1, x] = b + v
                        if b == 0:
                            flags[y + 1, x] = f  # a falling body keeps its flow direction
                        water[y, x] = 0
                        flags[y, x] = 0  # an empty cell carries no flags
                        continue
                    water[y + 1, x] = CAP
                    v -= room
                    water[y, x] = v

            # -- step 3: below is solid or full: look left and right (open cells only).
            lo = x > 0 and solid[mat[y, x - 1]] == 0
            ro = x + 1 < W and solid[mat[y, x + 1]] == 0
            lv = int(water[y, x - 1]) if lo else 99
            rv = int(water[y, x + 1]) if ro else 99
            # Threshold for a side to take one more unit: classic takes any lower side
            # (rounded halves, hence restless single units); level needs a 2-unit gradient.
            need = 1 if classic else 2
            if v - lv < need and v - rv < need:
                if classic or v < 2:
                    continue
                # -- level only: plateau transfer across a 1-unit step (see module doc).
                hl = -1
                if lv == v - 1:
                    k = x - 2
                    while k >= 0:
                        if solid[mat[y, k]] != 0:
                            break
                        wk = int(water[y, k])
                        if wk <= v - 2:
                            hl = k
                            break
                        if wk != v - 1:
                            break
                        if has_below and solid[mat[y + 1, k]] == 0 and water[y + 1, k] < CAP:
                            break  # the run must be a supported surface
                        k -= 1
                hr = -1
                if rv == v - 1:
                    k = x + 2
                    while k < W:
                        if solid[mat[y, k]] != 0:
                            break
                        wk = int(water[y, k])
                        if wk <= v - 2:
                            hr = k
                            break
                        if wk != v - 1:
                            break
                        if has_below and solid[mat[y + 1, k]] == 0 and water[y + 1, k] < CAP:
                            break
                        k += 1
                if hl < 0 and hr < 0:
                    continue
                if hl >= 0 and hr >= 0:
                    if (f & HAS_DIR) != 0:
                        go_right = (f & DIR_RIGHT) != 0
                    else:
                        go_right = (hash5(seed, tick, x, y, PURPOSE_TIE) & 1) == 1
                else:
                    go_right = hr >= 0
                h = hr if go_right else hl
                dflag = HAS_DIR | DIR_RIGHT if go_right else HAS_DIR
                water[y, x] = v - 1
                flags[y, x] = dflag
                water[y, h] = water[y, h] + 1
                flags[y, h] = dflag
                mark[h] = stamp
                continue

            # Give one unit at a time to the lower side that can take it (ties: the flow flag,
            # else the hash), so "spread to make the three levels as equal as they can" and
            # "move half the difference, rounded" are the same loop.
            pref_known = False
            pref_right = False
            gl = 0
            gr = 0
            while True:
                cl = v - lv >= need
                cr = v - rv >= need
                if cl and cr:
                    if lv < rv:
                        cr = False
                    elif rv < lv:
                        cl = False
                    else:
                        if not pref_known:
                            if (f & HAS_DIR) != 0:
                                pref_right = (f & DIR_RIGHT) != 0
                            else:
                                pref_right = (hash5(seed, tick, x, y, PURPOSE_TIE) & 1) == 1
                            pref_known = True
                        if pref_right:
                            cl = False
                        else:
                            cr = False
                if cl:
                    lv += 1
                    gl += 1
                    v -= 1
                elif cr:
                    rv += 1
                    gr += 1
                    v -= 1
                else:
                    break
            water[y, x] = v
            if gl > 0:
                water[y, x - 1] = lv
                flags[y, x - 1] = HAS_DIR
                mark[x - 1] = stamp
            if gr > 0:
                water[y, x + 1] = rv
                flags[y, x + 1] = HAS_DIR | DIR_RIGHT
                mark[x + 1] = stamp
            if v == 0:
                flags[y, x] = 0
            elif gl > 0 and gr == 0:
                flags[y, x] = HAS_DIR
            elif gr > 0 and gl == 0:
                flags[y, x] = HAS_DIR | DIR_RIGHT
            # (both sides: a fork keeps the cell's own flag)

        # Row y+1 is final now (only rows y and y+1 were written): count what changed there.
        if has_below:
            t = (y + 1) % 3
            for x in range(W):
                if water[y + 1, x] != snap_w[t, x] or flags[y + 1, x] != snap_f[t, x]:
                    changed += 1
    for x in range(W):
        if water[0, x] != snap_w[0, x] or flags[0, x] != snap_f[0, x]:
            changed += 1
    return changed


water_tick_jit = kernel(water_tick)


def water_ticks(mat, water, flags, solid, seed, tick0, n, rules, mark, snap_w, snap_f, out_changed):
    """Run ``n`` ticks starting at tick ``tick0``; out_changed[i] gets tick i's changed count."""
    for i in range(n):
        out_changed[i] = water_tick_jit(
            mat, water, flags, solid, seed, tick0 + i, rules, mark, snap_w, snap_f
        )
    return n


water_ticks_jit = kernel(water_ticks)
