"""The pressure pass built bottom-up, a few rows at a time: what lets ticks overlap under the
default rules (issue 9; ``simulation/wavefront.py``).

``pressure.pressure_pass`` reads the whole world before it moves anything, so under the
``pressure`` rules tick t + 1 could not start anywhere before tick t had finished everywhere.
This module computes the very same pass (same moves, same amounts, same order wherever order
matters, same counters and log) row by row from the bottom, as the rows of tick t become final:

- ``up_rows`` takes the rows ``[y_stop, done)`` bottom-up: each row's runs of full cells, their
  falling test and their unions with the runs of the row below (a body keeps its bottom row,
  its *key* -- its first run in the top-down scan, ``y << 32 | x0`` of its top row's leftmost
  run --, whether it falls, and the list of its runs);
- a body is *closed* once the row above its top has been taken and joined none of it; then it
  is decided: a falling body has no move; a resting one gets its highest source and lowest
  target, searched over its runs as ``pressure_pass``'s step 3 searches them, and a pending
  move if they stand 2 units apart or more.  Its cells still hold what the pass found: a move
  writing one would be another body's that shares the cell, and that one waited while this
  was open (next point);
- a pending move is made as soon as no body that may also write its source or target cell
  and comes before it in ``pressure_pass``'s move order (the keys, increasing) is open, or
  closed and undecided.  A cell not full can be a candidate only of the bodies with a run under
  it or beside it (rows c.y and c.y + 1, all taken by then); a full source cell belongs to its
  own body only.  So two moves that share a cell are made in key order, as ``pressure_pass``
  makes them, and the others commute (each reads and writes its two cells only, and adds to
  the write counters);
- after row 0 every body is closed and every move made.

Equal to ``pressure_pass`` (``tests/test_pressure_up.py`` compares water, flags, counters and
the log on random worlds).  Ties: a candidate's *scan key* orders it as ``pressure_pass``'s
step 3 meets it (rows top-down, runs left to right, a run's cells above it left to right, then
its left and its right neighbour); the first met wins, as there.  ``pressure_pass`` skips the
bodies nothing was written near since its previous pass (their verdict was "no move"); this
pass decides every body, which gives the same moves: such a body's highest source stands less
than 2 units over its lowest target (a body with ``S - T >= 2`` always moves at least a unit).

What the caller may do meanwhile (the wavefront's bounds).  Taking row y reads rows y - 1, y,
y + 1 of the world as the pass found it (``fb``, the full bits, are packed once per row from
the world before any move can reach that row) and moves write cells of closed bodies only, in
rows >= y.  ``up_rows`` returns the lowest row a scan of the same tick may now run down to:
every row below all open bodies, pending moves and rows still to be read (``low``; 0 once the
pass is done).  Rows the scan has run are never read or written by the pass again.

Cost (22 Dec, wet 4-5 cave 1024x512, 47 states, one process): 1.25 ms a pass against
``pressure_pass``'s 0.59.  Knock-outs: the runs, unions and run map ~0.48 ms, the searches at
closing ~0.32, the checks of pending moves ~0.25, the moves ~0.07 (docs/threads.md).  Second
round (``python tests/ab_pressure_up.py --ref bdc3c09 --band 16 --reps 5``, 22 Dec 16:03 UTC,
machine idle but slow that minute; whole passes cut in 16-row calls as the wavefront cuts them,
results identical): wet cave 2.123 -> 1.745 ms (x1.22), flood 2.363 -> 1.982 (x1.19).  What
changed: each run searches its own candidates when its row is taken (cells in rows y - 1 and
y, still as the pass found them), unless the body it joined falls already (x1.16 on the flood
by itself), and a body keeps the best of its runs, merged at each union
-- no list of runs walked at closing; value and scan key are one number, so a tie needs no
second comparison; a run that joins a body below never gets a body row of its own (its fields
stay in registers); a waiting move first re-tests the body it waited for last; the pending
check skips the neighbour that is its own run's cell; the rows' words with a full cell are
visited from a mask; the scan's bound comes from the joins, not a second walk over the row;
a full neighbour's run is found by halving its row's runs (x order), not from a run map (2 MB
less written a pass: x1.05 on both scenes by itself).
The pending moves moved out of the row loop into ``make_moves`` (once a row) made no difference
either way (1.13x against 1.11x inline), within the +-8% two compiled copies of one source show.

The changed count: each cell's state before its first write and after its last is logged with
``pressure_pass``'s log layout, and each row's logged cells are chained (``lhead``, ``lnext``)
so that ``up_correct`` makes ``changed_correction``'s count for a band of rows once the scan is
done with them.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core.hashjit import trailing_zeros
from inprofundis_tui.core.jitconfig import kernel, rebind
from inprofundis_tui.simulation.pressure import (
    CAP,
    M32,
    NO_TARGET,
    SEG,
    pack_rows,
    pack_rows_jit,
)

#: Columns of ``runs`` (a row per run, so one run's fields share a cache line): x0, x1,
#: union-find parent.
RUNS = 3
#: Columns of ``body`` (a row per root): bottom row, key (its top row << 32 | that row's
#: leftmost run's x0), state (1 falling, 2 closed, 4 decided), its highest source so far
#: (value and scan key in one number, see ``up_rows``) and that cell's position, its lowest
#: target likewise, and for a pending move the run of the body that made it wait last (-1:
#: none yet).
BODY = 8
B_BOT, B_KEY, B_STATE, B_SC, B_SP, B_TC, B_TP, B_WAIT = range(BODY)
FALLING = 1
CLOSED = 2
DECIDED = 4
#: ``st``: rows >= st[0] taken, runs, pending moves, log entries, the scan's bound.
ST = 5
NO_COMP = 1 << 62
#: A candidate's position is y << 32 | x, and in bits 29-31 which of its neighbours (below,
#: left, right) is a full cell of the run it is a candidate of (the pending check skips it).
XMASK = (1 << 29) - 1
OWN_BELOW = 1 << 29
OWN_LEFT = 1 << 30
OWN_RIGHT = 1 << 31


def up_begin(water, fb, lhead, st):
    """Start a pass: no row taken, no run, no move; the bottom row's full bits packed."""
    H = water.shape[0]
    nw = fb.shape[1]
    for j in range(nw):
        fb[0, j] = 0
        fb[H + 1, j] = 0
    pack_rows(water, 3, fb, H - 1, H)
    for y in range(H):
        lhead[y] = -1
    st[0] = H
    st[1] = 0
    st[2] = 0
    st[3] = 0
    st[4] = H


def up_rows(opn, ob, water, flags, segstate, fb, runs, rowstart, rowend, body, pend, plog, pmark,
            lhead, lnext, st, y_stop, units):
    """Take rows st[0] - 1 down to ``y_stop`` (all rows below them taken), decide the bodies
    that close and make every move no longer waiting; after row 0, finish the pass.  Returns
    the lowest row a scan of this tick may run down to (st[4]).

    opn: uint8 (H, W) open mask; ob: int64 (H + 2, nw) its bit rows (``pressure.open_bits``);
    fb: int64 (H + 2, nw) scratch (full bits); runs: int64 (cap >= H * ((W + 1) // 2), RUNS);
    rowstart, rowend: int64 (H,); body: int64 (cap, BODY); pend: int64 (2 cap,); plog: int64
    (5, 2 cap); pmark: uint8 (H, W) all zero at the start (cleared by ``up_correct``);
    lhead: int64 (H,); lnext: int64 (2 cap,); st: int64 (ST,).  (Everything per run is inline:
    a helper taking arrays costs more than the work, see the README's numba notes.)"""
    H = water.shape[0]
    W = water.shape[1]
    nw = fb.shape[1]
    half = pend.shape[0] >> 1
    # A candidate's scan key: its row (top-down), then 3 x for a cell above a run, 3 x1 + 1 for
    # the run's left neighbour and 3 x1 + 2 for its right one (x1 the run's last cell: the next
    # run starts at x1 + 2 or later).  Value and key in one number (``kk`` keys per unit), so
    # "higher source, or as high and met first" is one comparison (UpScratch checks it fits).
    kw = 3 * W + 3
    kk = H * kw
    y = st[0] - 1
    while y >= y_stop and y >= 0:
        if y > 0:
            pack_rows(water, 3, fb, y - 1, y)  # row y - 1, as the pass found it
        nr = st[1]
        rowstart[y] = nr
        a = rowstart[y + 1] if y + 1 < H else 0  # the first run below that may overlap
        a_end = rowend[y + 1] if y + 1 < H else 0
        lowmax = y  # the lowest bottom row of a body with a run in row y (for the bound)
        start = -1
        # Only the row's words holding a full cell are visited (a mask of them: no branch on
        # each empty word).
        for q in range((nw + 31) >> 5):
            jm = 0
            for j in range(32 * q, min(32 * q + 32, nw)):
                jm |= (1 if fb[y + 1, j] != 0 else 0) << (j - 32 * q)
            while jm != 0:
                j = 32 * q + trailing_zeros(jm)
                jm &= jm - 1
                f = fb[y + 1, j]
                top = (fb[y + 1, j - 1] >> 31) & 1 if j > 0 else 0
                nxt = fb[y + 1, j + 1] & 1 if j + 1 < nw else 0
                stt = f & ~((f << 1) | top) & M32
                en = f & ~((f >> 1) | (nxt << 31)) & M32
                while True:
                    if start < 0:
                        if stt == 0:
                            break
                        start = 32 * j + trailing_zeros(stt)
                        stt &= stt - 1
                        continue
                    if en == 0:
                        break
                    x1 = 32 * j + trailing_zeros(en)
                    en &= en - 1
                    x0 = start
                    start = -1
                    r = nr
                    nr += 1
                    runs[r, 0] = x0
                    runs[r, 1] = x1
                    runs[r, 2] = r
                    if x0 >> 5 == j:  # (the common case: the run lies in this word)
                        rm = ((1 << (x1 - x0 + 1)) - 1) << (x0 - 32 * j)
                        fall = rm & ob[y + 2, j] & ~fb[y + 2, j]
                    else:
                        fall = 0
                        for k in range(x0 >> 5, j + 1):
                            lo = x0 - 32 * k if x0 > 32 * k else 0
                            hi = x1 - 32 * k if x1 < 32 * k + 31 else 31
                            rm = ((1 << (hi - lo + 1)) - 1) << lo
                            fall |= rm & ob[y + 2, k] & ~fb[y + 2, k]
                    key_r = (y << 32) | x0
                    state_r = FALLING if fall != 0 else 0
                    # Join the runs below it overlaps (in x order, like this row's).
                    while a < a_end and runs[a, 1] < x0:
                        a += 1
                    # The run's own fields stay in registers: a run that joins a body below
                    # (most do, in a pool) is merged into that body's row and never gets one.
                    joined = -1  # the root of r's body once r has joined one
                    b = a
                    while b < a_end and runs[b, 0] <= x1:
                        ra = b
                        while runs[ra, 2] != ra:
                            runs[ra, 2] = runs[runs[ra, 2], 2]
                            ra = runs[ra, 2]
                        if joined < 0:  # r's first union: into ra's row (ra < r; bottom >= y + 1)
                            runs[r, 2] = ra
                            joined = ra
                            lowmax = max(lowmax, body[ra, B_BOT])
                            body[ra, B_KEY] = min(body[ra, B_KEY], key_r)
                            body[ra, B_STATE] |= state_r
                            b += 1
                            continue
                        rb = joined
                        while runs[rb, 2] != rb:
                            runs[rb, 2] = runs[runs[rb, 2], 2]
                            rb = runs[rb, 2]
                        if ra != rb:
                            lo_r = ra if ra < rb else rb
                            hi_r = rb if ra < rb else ra
                            runs[hi_r, 2] = lo_r
                            joined = lo_r
                            # The merged body's fields, as selects (which side wins is a coin
                            # toss for the branch predictor).
                            bot = max(body[lo_r, B_BOT], body[hi_r, B_BOT])
                            body[lo_r, B_BOT] = bot
                            body[lo_r, B_KEY] = min(body[lo_r, B_KEY], body[hi_r, B_KEY])
                            body[lo_r, B_STATE] |= body[hi_r, B_STATE]
                            lowmax = max(lowmax, bot)
                            sc_l = body[lo_r, B_SC]
                            sc_h = body[hi_r, B_SC]
                            sp_l = body[lo_r, B_SP]
                            sp_h = body[hi_r, B_SP]
                            body[lo_r, B_SC] = sc_h if sc_h > sc_l else sc_l
                            body[lo_r, B_SP] = sp_h if sc_h > sc_l else sp_l
                            tc_l = body[lo_r, B_TC]
                            tc_h = body[hi_r, B_TC]
                            tp_l = body[lo_r, B_TP]
                            tp_h = body[hi_r, B_TP]
                            body[lo_r, B_TC] = tc_h if tc_h < tc_l else tc_l
                            body[lo_r, B_TP] = tp_h if tc_h < tc_l else tp_l
                        b += 1
                    # The run's highest source and lowest target (pressure_pass step 3), each with
                    # its scan key (the first met in the top-down scan wins a tie), searched now:
                    # the cells it reads (row y - 1 above it, row y beside it) still hold what the
                    # pass found (a move writing one would be a closed body's sharing the cell with
                    # this open one: it waits).  A falling body never moves: the run is not searched
                    # when its body falls so far (the body it joined, or the run itself).
                    s_comp = -1
                    s_pos = 0
                    t_comp = NO_COMP
                    t_pos = 0
                    if (state_r if joined < 0 else body[joined, B_STATE]) & FALLING == 0:
                        base = CAP * (H - 1 - y)
                        kbase = y * kw
                        if y == 0:
                            s_comp = (base + CAP) * kk + (kk - 1 - 3 * x0)
                            s_pos = x0
                        else:
                            for k in range(x0 >> 5, j + 1):
                                lo = x0 - 32 * k if x0 > 32 * k else 0
                                hi = x1 - 32 * k if x1 < 32 * k + 31 else 31
                                cand = (((1 << (hi - lo + 1)) - 1) << lo) & ~fb[y, k]
                                while cand != 0:
                                    xa = 32 * k + trailing_zeros(cand)
                                    cand &= cand - 1
                                    lv = int(water[y - 1, xa])
                                    key = kbase + 3 * xa
                                    sv = (base + CAP + lv) * kk
                                    c = sv + (kk - 1 - key)
                                    if c > s_comp:
                                        s_comp = c
                                        s_pos = (((y - 1) << 32) | xa | OWN_BELOW) if lv != 0 else (
                                            (y << 32) | xa)
                                    c = sv + key
                                    if c < t_comp and (lv != 0 or opn[y - 1, xa] != 0):
                                        t_comp = c
                                        t_pos = ((y - 1) << 32) | xa | OWN_BELOW
                        if x0 > 0 and opn[y, x0 - 1] != 0:
                            c = (base + int(water[y, x0 - 1])) * kk + kbase + 3 * x1 + 1
                            if c < t_comp:
                                t_comp = c
                                t_pos = (y << 32) | (x0 - 1) | OWN_RIGHT
                        if x1 + 1 < W and opn[y, x1 + 1] != 0:
                            c = (base + int(water[y, x1 + 1])) * kk + kbase + 3 * x1 + 2
                            if c < t_comp:
                                t_comp = c
                                t_pos = (y << 32) | (x1 + 1) | OWN_LEFT
                    if joined < 0:  # a body of its own (so far)
                        body[r, B_BOT] = y
                        body[r, B_KEY] = key_r
                        body[r, B_STATE] = state_r
                        body[r, B_SC] = s_comp
                        body[r, B_SP] = s_pos
                        body[r, B_TC] = t_comp
                        body[r, B_TP] = t_pos
                    else:  # its candidates join its body's
                        sc_l = body[joined, B_SC]
                        body[joined, B_SC] = s_comp if s_comp > sc_l else sc_l
                        body[joined, B_SP] = s_pos if s_comp > sc_l else body[joined, B_SP]
                        tc_l = body[joined, B_TC]
                        body[joined, B_TC] = t_comp if t_comp < tc_l else tc_l
                        body[joined, B_TP] = t_pos if t_comp < tc_l else body[joined, B_TP]
        rowend[y] = nr
        st[1] = nr
        st[0] = y
        # Close the bodies whose top row is y + 1 (they joined nothing in row y; after row 0,
        # row 0's too), in key order: row by row upwards, each row's runs left to right (a
        # body is met first at its top row's leftmost run).  Those with a move join the list
        # of moves to make, ahead of the waiting ones (their keys are smaller: higher tops).
        nnew = 0
        for q in range(2):
            yc = (0 if q == 0 else 1) if y == 0 else (y + 1 if q == 0 else -1)
            if yc < 0 or yc >= H:
                continue
            for r in range(rowstart[yc], rowend[yc]):
                b = r
                while runs[b, 2] != b:
                    runs[b, 2] = runs[runs[b, 2], 2]
                    b = runs[b, 2]
                sb = body[b, B_STATE]
                if sb & CLOSED != 0 or (body[b, B_KEY] >> 32) != yc:
                    continue
                if sb & FALLING != 0:
                    body[b, B_STATE] = sb | CLOSED | DECIDED
                    continue
                body[b, B_WAIT] = -1
                s_comp = body[b, B_SC]
                t_comp = body[b, B_TC]
                s_best = s_comp // kk
                t_best = t_comp // kk if t_comp != NO_COMP else NO_TARGET
                if s_best - t_best >= 2:
                    body[b, B_STATE] = sb | CLOSED
                    pend[half + nnew] = b
                    nnew += 1
                else:
                    body[b, B_STATE] = sb | CLOSED | DECIDED
        npend = st[2]
        if nnew > 0:
            for q in range(npend - 1, -1, -1):
                pend[q + nnew] = pend[q]
            for q in range(nnew):
                pend[q] = pend[half + q]
            npend += nnew
        kept = make_moves(water, flags, segstate, fb, runs, rowstart, rowend, body, pend, npend,
                          plog, pmark, lhead, lnext, st, units) if npend > 0 else 0
        st[2] = kept
        # The scan's bound: below every open body (those with a run in row y: their lowest
        # bottom row was kept while joining), waiting move and row still to be read.
        low = lowmax + 1
        if y == 0:
            low = 0
        else:
            for q in range(kept):
                pb = pend[q]
                yy = (body[pb, B_SP] >> 32) + 1
                if yy > low:
                    low = yy
                yy = (body[pb, B_TP] >> 32) + 1
                if yy > low:
                    low = yy
        st[4] = low
        y -= 1
    return st[4]


def make_moves(water, flags, segstate, fb, runs, rowstart, rowend, body, pend, npend, plog,
               pmark, lhead, lnext, st, units):
    """The pending moves ``pend[:npend]`` (key order) that wait for nothing, made; the others
    kept at the front of ``pend`` in order.  Returns how many wait.  (Called once a row; apart
    from the row loop for reading's sake: inline it measured the same.)"""
    H = water.shape[0]
    W = water.shape[1]
    wcount = segstate[1]
    rcnt = segstate[5]
    # Make each move that waits for nothing, in key order (one that waited for a move made
    # in this loop sees it made): pressure_pass step 4's order wherever two moves share a
    # cell.  A move waits while a body that may write its source or target cell (a run
    # under the cell or beside it) is open, or closed, before it and not yet decided.
    kept = 0
    for q in range(npend):
        b = pend[q]
        kb = body[b, B_KEY]
        wb = body[b, B_WAIT]
        if wb >= 0:  # the body it waited for last, first (a long wait is one test a row)
            while runs[wb, 2] != wb:
                runs[wb, 2] = runs[runs[wb, 2], 2]
                wb = runs[wb, 2]
            sa = body[wb, B_STATE]
            if sa & CLOSED == 0 or (sa & DECIDED == 0 and body[wb, B_KEY] < kb):
                pend[kept] = b
                kept += 1
                continue
        wait = False
        for c2 in range(2):
            c = body[b, B_SP] if c2 == 0 else body[b, B_TP]
            cy = c >> 32
            cx = c & XMASK
            if (fb[cy + 1, cx >> 5] >> (cx & 31)) & 1:
                continue  # a full cell: its own body's only
            for k3 in range(3):
                if (c >> (29 + k3)) & 1:
                    continue  # the run it is a candidate of: its own body
                ny = cy + 1 if k3 == 0 else cy
                nx = cx if k3 == 0 else (cx - 1 if k3 == 1 else cx + 1)
                if ny >= H or nx < 0 or nx >= W:
                    continue
                if ((fb[ny + 1, nx >> 5] >> (nx & 31)) & 1) == 0:
                    continue
                lo = rowstart[ny]  # the run of row ny holding column nx (x order: halve)
                hi = rowend[ny] - 1
                while lo < hi:
                    mid = (lo + hi + 1) >> 1
                    if runs[mid, 0] <= nx:
                        lo = mid
                    else:
                        hi = mid - 1
                ra = lo
                while runs[ra, 2] != ra:
                    runs[ra, 2] = runs[runs[ra, 2], 2]
                    ra = runs[ra, 2]
                if ra == b:
                    continue
                sa = body[ra, B_STATE]
                if sa & CLOSED == 0 or (sa & DECIDED == 0 and body[ra, B_KEY] < kb):
                    wait = True
                    body[b, B_WAIT] = ra
                    break
            if wait:
                break
        if wait:
            pend[kept] = b
            kept += 1
            continue
        body[b, B_STATE] |= DECIDED
        # pressure_pass step 4: the amount from the current levels, then the writes.
        sp = body[b, B_SP]
        tp = body[b, B_TP]
        sy = sp >> 32
        sx = sp & XMASK
        ty = tp >> 32
        tx = tp & XMASK
        ls = int(water[sy, sx])
        lt = int(water[ty, tx])
        fs = int(flags[sy, sx])
        m = (CAP * (H - 1 - sy) + ls - CAP * (H - 1 - ty) - lt) // 2
        if m > ls:
            m = ls
        if m > CAP - lt:
            m = CAP - lt
        if m > units:
            m = units
        if m <= 0:
            continue
        water[sy, sx] = ls - m
        if ls == m:
            flags[sy, sx] = 0
        water[ty, tx] = lt + m
        for c2 in range(2):  # the log (state before the first write, after the last)
            cy = sy if c2 == 0 else ty
            cx = sx if c2 == 0 else tx
            wcount[cy, cx // SEG] += 1
            rcnt[cy, 0] += 1
            i = -1
            if pmark[cy, cx] != 0:  # written before in this pass: its entry
                i = lhead[cy]
                while i >= 0 and plog[1, i] != cx:
                    i = lnext[i]
            if i < 0:  # (a mark without an entry only if the pass was misused: log anew)
                pmark[cy, cx] = 1
                i = st[3]
                st[3] = i + 1
                plog[0, i] = cy
                plog[1, i] = cx
                plog[2, i] = (ls if c2 == 0 else lt)
                plog[3, i] = flags[cy, cx] if (c2 == 1 or ls != m) else fs
                lnext[i] = lhead[cy]
                lhead[cy] = i
            plog[4, i] = int(water[cy, cx]) | (int(flags[cy, cx]) << 8)
    return kept


def up_correct(water, flags, plog, pmark, lhead, lnext, y_lo, y_hi):
    """``pressure.changed_correction`` for the logged cells of rows [y_lo, y_hi), once the
    tick's scan is done with them; clears their ``pmark``.  Returns the delta."""
    delta = 0
    for y in range(y_lo, y_hi):
        i = lhead[y]
        while i >= 0:
            x = plog[1, i]
            w = int(water[y, x])
            f = int(flags[y, x])
            if w != plog[2, i] or f != plog[3, i]:
                delta += 1
            if (w | (f << 8)) != plog[4, i]:
                delta -= 1
            pmark[y, x] = 0
            i = lnext[i]
    return delta


def run_cap(height: int, width: int, units: int) -> int:
    """Room for every run of full cells a pass can meet: at most one per full cell, so at most
    ``units // 8`` in a world holding ``units`` of water (water-only worlds keep their mass),
    and at most half a row's cells a row."""
    return min(height * ((width + 1) // 2), units // CAP) + 1


class UpScratch:
    """The arrays of one bottom-up pass (one set per tick in flight), for ``cap`` runs."""

    def __init__(self, height: int, width: int, cap: int):
        if (8 * height + 16) * height * (3 * width + 3) >= 1 << 62 or width > XMASK:
            raise ValueError(f"a {width}x{height} world is too large for the pressure pass's keys")
        nw = (width + 31) >> 5
        self.cap = cap
        self.fb = np.zeros((height + 2, nw), np.int64)
        self.runs = np.zeros((cap, RUNS), np.int64)
        self.rowstart = np.zeros(height, np.int64)
        self.rowend = np.zeros(height, np.int64)
        self.body = np.zeros((cap, BODY), np.int64)
        self.pend = np.zeros(2 * cap, np.int64)
        self.plog = np.zeros((5, 2 * cap), np.int64)
        self.pmark = np.zeros((height, width), np.uint8)
        self.lhead = np.zeros(height, np.int64)
        self.lnext = np.zeros(2 * cap, np.int64)
        self.st = np.zeros(ST, np.int64)

    def fits(self, height: int, width: int, cap: int) -> bool:
        return self.pmark.shape == (height, width) and self.cap >= cap


up_begin_jit = kernel(rebind(up_begin, "up_begin_jit", pack_rows=pack_rows_jit))
make_moves_jit = kernel(make_moves)
up_rows_jit = kernel(rebind(up_rows, "up_rows_jit", pack_rows=pack_rows_jit,
                             make_moves=make_moves_jit))
up_correct_jit = kernel(up_correct)
