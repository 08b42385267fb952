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

import numpy as np

from inprofundis_tui.simulation.hashjit import hash5
from inprofundis_tui.simulation.jitconfig import kernel, rebind

RULES_CLASSIC = 0
RULES_LEVEL = 1

RULESET_NAMES = {"classic": RULES_CLASSIC, "level": RULES_LEVEL}
DEFAULT_RULES = "level"
RULES = RULES_LEVEL  # replaced per specialisation by rebind (see the end of this module)

CAP = 8
HAS_DIR = 1
DIR_RIGHT = 2
PURPOSE_TIE = 1
FULL8 = np.uint64(0x0808080808080808)  # eight full cells read as one little-endian word


def water_tick(mat, water, flags, solid, seed, tick, mark, snap_w, snap_f, rowstate, tc):
    """Advance the water of one world by one tick, in place.  Returns the changed-cell count.

    mat, water, flags: uint8 (H, W).  solid: uint8 per material id (1 blocks liquid).
    mark: int64 (W,) scratch.  snap_w, snap_f: uint8 (3, W) scratch (row snapshots).
    rowstate: int64 (5, H + 1) sleep bookkeeping, see ``water_ticks``; all zeros = all awake.
    tc: this tick's number within the current ``water_ticks`` call (1, 2, ...).
    """
    H = water.shape[0]
    W = water.shape[1]
    classic = RULES == RULES_CLASSIC  # a compile-time constant in each specialisation
    nwords = W >> 3
    changed = 0
    # Row sleeping (exact): row y's rule reads only rows y and y+1.  If the last time row y was
    # processed it wrote nothing, and neither row has been written since (write counters), then
    # processing it again would write nothing either -- whether a cell moves never depends on
    # the tick, only which way it goes -- so the row is skipped.
    quiet = rowstate[0]
    wcount = rowstate[1]
    seen_self = rowstate[2]
    seen_below = rowstate[3]
    snapped = rowstate[4]  # == tc: the row's snapshot for this tick is taken
    for i in range(W):
        mark[i] = 0
    stamp = 0
    for y in range(H - 1, -1, -1):
        stamp += 1
        has_below = y + 1 < H
        if (
            quiet[y] == 1
            and wcount[y] == seen_self[y]
            and wcount[y + 1] == seen_below[y]
        ):
            # Asleep.  Row y+1 is final now: count it if anything wrote it this tick.
            if has_below and snapped[y + 1] == tc:
                t = (y + 1) % 3
                for x in range(W):
                    if water[y + 1, x] != snap_w[t, x] or flags[y + 1, x] != snap_f[t, x]:
                        changed += 1
            continue
        # Awake: snapshot rows y and y+1 (the rows this row may write) unless already taken.
        # The snapshot slot of row r is r % 3.
        if snapped[y] != tc:
            t = y % 3
            for x in range(W):
                snap_w[t, x] = water[y, x]
                snap_f[t, x] = flags[y, x]
            snapped[y] = tc
        if has_below and snapped[y + 1] != tc:
            t = (y + 1) % 3
            for x in range(W):
                snap_w[t, x] = water[y + 1, x]
                snap_f[t, x] = flags[y + 1, x]
            snapped[y + 1] = tc
        w_self = 0  # writes to row y / row y+1 by this row's processing
        w_below = 0
        has_below = y + 1 < H
        # Row views: 1-D indexing in the hot loop (the row below aliases row y on the last
        # row, where has_below guards every use).
        yb = y + 1 if has_below else y
        wr = water[y]
        fr = flags[y]
        mr = mat[y]
        wb = water[yb]
        fb = flags[yb]
        mb = mat[yb]
        if ((y + tick) & 1) == 1:
            x0 = W - 1
            dx = -1
            phase = 7
        else:
            x0 = 0
            dx = 1
            phase = 0
        wr64 = water[y, : nwords * 8].view(np.uint64)
        wb64 = water[yb, : nwords * 8].view(np.uint64)
        i = -1
        while i < W - 1:
            i += 1
            x = x0 + dx * i
            # Word skip: at the first cell of an aligned 8-cell word (in scan order) skip the
            # whole word when it cannot change -- all empty, or all full over a full row below
            # with full-or-solid neighbours.  Pure speed-up: those cells would do nothing.
            if (x & 7) == phase and (x >> 3) < nwords:
                wv = wr64[x >> 3]
                if wv == 0:
                    i += 7
                    continue
                if wv == FULL8 and (not has_below or wb64[x >> 3] == FULL8):
                    xl = x - 1 if dx == 1 else x - 8  # the word's outside neighbours
                    xr = xl + 9
                    okl = xl < 0 or solid[mr[xl]] != 0 or wr[xl] == CAP
                    okr = xr >= W or solid[mr[xr]] != 0 or wr[xr] == CAP
                    if okl and okr:
                        i += 7
                        continue
            v = int(wr[x])
            if v == 0:
                continue
            if mark[x] == stamp:
                continue  # nocalc: received water this tick
            f = int(fr[x])

            # -- steps 1 and 2: fall whole into an empty cell below, or pour what fits.
            if has_below and solid[mb[x]] == 0:
                b = int(wb[x])
                if b < CAP:
                    room = CAP - b
                    w_below += 1
                    w_self += 1
                    if v <= room:
                        wb[x] = b + v
                        if b == 0:
                            fb[x] = f  # a falling body keeps its flow direction
                        wr[x] = 0
                        fr[x] = 0  # an empty cell carries no flags
                        continue
                    wb[x] = CAP
                    v -= room
                    wr[x] = v

            # -- step 3: below is solid or full: look left and right (open cells only).
            lo = x > 0 and solid[mr[x - 1]] == 0
            ro = x + 1 < W and solid[mr[x + 1]] == 0
            lv = int(wr[x - 1]) if lo else 99
            rv = int(wr[x + 1]) if ro else 99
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
                        if solid[mr[k]] != 0:
                            break
                        wk = int(wr[k])
                        if wk <= v - 2:
                            hl = k
                            break
                        if wk != v - 1:
                            break
                        if has_below and solid[mb[k]] == 0 and wb[k] < CAP:
                            break  # the run must be a supported surface
                        k -= 1
                hr = -1
                if rv == v - 1:
                    k = x + 2
                    while k < W:
                        if solid[mr[k]] != 0:
                            break
                        wk = int(wr[k])
                        if wk <= v - 2:
                            hr = k
                            break
                        if wk != v - 1:
                            break
                        if has_below and solid[mb[k]] == 0 and wb[k] < CAP:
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
                w_self += 1
                wr[x] = v - 1
                fr[x] = dflag
                wr[h] = wr[h] + 1
                fr[h] = dflag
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
            w_self += 1
            wr[x] = v
            if gl > 0:
                wr[x - 1] = lv
                fr[x - 1] = HAS_DIR
                mark[x - 1] = stamp
            if gr > 0:
                wr[x + 1] = rv
                fr[x + 1] = HAS_DIR | DIR_RIGHT
                mark[x + 1] = stamp
            if v == 0:
                fr[x] = 0
            elif gl > 0 and gr == 0:
                fr[x] = HAS_DIR
            elif gr > 0 and gl == 0:
                fr[x] = HAS_DIR | DIR_RIGHT
            # (both sides: a fork keeps the cell's own flag)

        # Bookkeeping for sleep: remember whether this row wrote anything.
        if w_self > 0:
            wcount[y] += 1
        if w_below > 0:
            wcount[y + 1] += 1
        quiet[y] = 1 if (w_self == 0 and w_below == 0) else 0
        seen_self[y] = wcount[y]
        seen_below[y] = wcount[y + 1]
        # Row y+1 is final now (only rows y and y+1 were written): count what changed there.
        if has_below:
            t = (y + 1) % 3
            for x in range(W):
                if water[y + 1, x] != snap_w[t, x] or flags[y + 1, x] != snap_f[t, x]:
                    changed += 1
    if snapped[0] == tc:
        for x in range(W):
            if water[0, x] != snap_w[0, x] or flags[0, x] != snap_f[0, x]:
                changed += 1
    return changed


# One source, one compiled loop per ruleset (RULES is folded into a constant).
water_tick_classic = kernel(rebind(water_tick, "water_tick_classic", RULES=RULES_CLASSIC))
water_tick_level = kernel(rebind(water_tick, "water_tick_level", RULES=RULES_LEVEL))


def water_ticks(mat, water, flags, solid, seed, tick0, rules, mark, snap_w, snap_f, rowstate,
                out_changed):
    """Run ``len(out_changed)`` ticks from tick ``tick0``; out_changed[i] gets tick i's count.

    The sleep bookkeeping starts from all-awake on every call (``rowstate`` is cleared), so
    edits made to the world between calls (painting, quick settling) need no notification.
    """
    for j in range(rowstate.shape[1]):
        for k in range(rowstate.shape[0]):
            rowstate[k, j] = 0
    for i in range(out_changed.shape[0]):
        if rules == RULES_CLASSIC:
            c = water_tick_classic(
                mat, water, flags, solid, seed, tick0 + i, mark, snap_w, snap_f, rowstate, i + 1
            )
        else:
            c = water_tick_level(
                mat, water, flags, solid, seed, tick0 + i, mark, snap_w, snap_f, rowstate, i + 1
            )
        out_changed[i] = c
    return out_changed.shape[0]


water_ticks_jit = kernel(water_ticks)


def python_tick(rules):
    """The ``python`` engine's tick for a ruleset: the same source, no JIT anywhere."""
    from inprofundis_tui.core import hashing

    return rebind(water_tick, f"water_tick_py{rules}", RULES=rules, hash5=hashing.hash5)
