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
closing ~0.32, the checks of pending moves ~0.25, the moves ~0.07 (docs/threads.md).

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

#: Columns of ``runs`` (a row per run, so one run's fields share a cache line): x0, x1, row,
#: union-find parent, the next run of its body (-1: the last).
RUNS = 5
#: Columns of ``body`` (a row per root): bottom row, key (its top row << 32 | that row's
#: leftmost run's x0), state (1 falling, 2 closed, 4 decided), the last run of its list, the
#: chosen source's and target's positions.
BODY = 6
B_BOT, B_KEY, B_STATE, B_TAIL, B_SP, B_TP = range(BODY)
FALLING = 1
CLOSED = 2
DECIDED = 4
#: ``st``: rows >= st[0] taken, runs, pending moves, log entries, the scan's bound.
ST = 5
NO_KEY = 1 << 62
SUB_LEFT = 1 << 20
SUB_RIGHT = (1 << 20) + 1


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


def up_rows(opn, ob, water, flags, segstate, fb, runs, rid, rowstart, rowend, body, pend, plog,
            pmark, lhead, lnext, st, y_stop, units):
    """Take rows st[0] - 1 down to ``y_stop`` (all rows below them taken), decide the bodies
    that close and make every move no longer waiting; after row 0, finish the pass.  Returns
    the lowest row a scan of this tick may run down to (st[4]).

    opn: uint8 (H, W) open mask; ob: int64 (H + 2, nw) its bit rows (``pressure.open_bits``);
    fb: int64 (H + 2, nw) scratch (full bits); runs: int64 (cap >= H * ((W + 1) // 2), RUNS);
    rid: int32 (H, W) scratch (each full cell's run);
    rowstart, rowend: int64 (H,); body: int64 (cap, BODY); pend: int64 (2 cap,); plog: int64
    (5, 2 cap); pmark: uint8 (H, W) all zero at the start (cleared by ``up_correct``);
    lhead: int64 (H,); lnext: int64 (2 cap,); st: int64 (ST,).  (Everything per run is inline:
    a helper taking arrays costs more than the work, see the README's numba notes.)"""
    H = water.shape[0]
    W = water.shape[1]
    nw = fb.shape[1]
    half = pend.shape[0] >> 1
    wcount = segstate[1]
    rcnt = segstate[5]
    y = st[0] - 1
    while y >= y_stop and y >= 0:
        if y > 0:
            pack_rows(water, 3, fb, y - 1, y)  # row y - 1, as the pass found it
        nr = st[1]
        rowstart[y] = nr
        a = rowstart[y + 1] if y + 1 < H else 0  # the first run below that may overlap
        a_end = rowend[y + 1] if y + 1 < H else 0
        start = -1
        for j in range(nw):
            f = fb[y + 1, j]
            if f == 0:
                continue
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
                runs[r, 2] = y
                runs[r, 3] = r
                fall = 0
                for k in range(x0 >> 5, (x1 >> 5) + 1):
                    lo = x0 - 32 * k if x0 > 32 * k else 0
                    hi = x1 - 32 * k if x1 < 32 * k + 31 else 31
                    rm = ((1 << (hi - lo + 1)) - 1) << lo
                    fall |= rm & ob[y + 2, k] & ~fb[y + 2, k]
                body[r, B_BOT] = y
                body[r, B_KEY] = (y << 32) | x0
                body[r, B_STATE] = FALLING if fall != 0 else 0
                body[r, B_TAIL] = r
                runs[r, 4] = -1  # the next run of its body (a list from the root)
                for x in range(x0, x1 + 1):
                    rid[y, x] = r  # (only full cells: read where fb says full)
                # Join the runs below it overlaps (in x order, like this row's).
                while a < a_end and runs[a, 1] < x0:
                    a += 1
                b = a
                while b < a_end and runs[b, 0] <= x1:
                    ra = b
                    while runs[ra, 3] != ra:
                        runs[ra, 3] = runs[runs[ra, 3], 3]
                        ra = runs[ra, 3]
                    rb = r
                    while runs[rb, 3] != rb:
                        runs[rb, 3] = runs[runs[rb, 3], 3]
                        rb = runs[rb, 3]
                    if ra != rb:
                        lo_r = ra if ra < rb else rb
                        hi_r = rb if ra < rb else ra
                        runs[hi_r, 3] = lo_r
                        if body[hi_r, B_BOT] > body[lo_r, B_BOT]:
                            body[lo_r, B_BOT] = body[hi_r, B_BOT]
                        if body[hi_r, B_KEY] < body[lo_r, B_KEY]:
                            body[lo_r, B_KEY] = body[hi_r, B_KEY]
                        body[lo_r, B_STATE] |= body[hi_r, B_STATE]
                        runs[body[lo_r, B_TAIL], 4] = hi_r
                        body[lo_r, B_TAIL] = body[hi_r, B_TAIL]
                    b += 1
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
                while runs[b, 3] != b:
                    runs[b, 3] = runs[runs[b, 3], 3]
                    b = runs[b, 3]
                sb = body[b, B_STATE]
                if sb & CLOSED != 0 or (body[b, B_KEY] >> 32) != yc:
                    continue
                if sb & FALLING != 0:
                    body[b, B_STATE] = sb | CLOSED | DECIDED
                    continue
                # Its sources and targets (pressure_pass step 3), run by run, each candidate
                # with its scan key (the first met in the top-down scan wins a tie).  Its
                # cells still hold what the pass found: a move writing one would be another
                # body's that shares the cell with this one, and that waited while it was open.
                s_best = -1
                s_key = NO_KEY
                s_pos = 0
                t_best = NO_TARGET
                t_key = NO_KEY
                t_pos = 0
                rr = b
                while rr >= 0:
                    x0 = runs[rr, 0]
                    x1 = runs[rr, 1]
                    yr = runs[rr, 2]
                    rr = runs[rr, 4]
                    base = CAP * (H - 1 - yr)
                    kbase = (yr << 42) | (x0 << 21)
                    if yr == 0:
                        if base + CAP > s_best or (base + CAP == s_best and kbase < s_key):
                            s_best = base + CAP
                            s_key = kbase
                            s_pos = x0
                    else:
                        wa = water[yr - 1]
                        oa = opn[yr - 1]
                        for k in range(x0 >> 5, (x1 >> 5) + 1):
                            lo = x0 - 32 * k if x0 > 32 * k else 0
                            hi = x1 - 32 * k if x1 < 32 * k + 31 else 31
                            cand = (((1 << (hi - lo + 1)) - 1) << lo) & ~fb[yr, k]
                            while cand != 0:
                                xa = 32 * k + trailing_zeros(cand)
                                cand &= cand - 1
                                lv = int(wa[xa])
                                kk = kbase | (xa - x0)
                                sv = base + CAP + lv
                                sp_ = ((yr - 1) << 32) | xa
                                if lv == 0:
                                    sp_ = (yr << 32) | xa
                                if sv > s_best or (sv == s_best and kk < s_key):
                                    s_best = sv
                                    s_key = kk
                                    s_pos = sp_
                                if (lv != 0 or oa[xa] != 0) and (
                                        sv < t_best or (sv == t_best and kk < t_key)):
                                    t_best = sv
                                    t_key = kk
                                    t_pos = ((yr - 1) << 32) | xa
                    if x0 > 0 and opn[yr, x0 - 1] != 0:
                        tv = base + int(water[yr, x0 - 1])
                        kk = kbase | SUB_LEFT
                        if tv < t_best or (tv == t_best and kk < t_key):
                            t_best = tv
                            t_key = kk
                            t_pos = (yr << 32) | (x0 - 1)
                    if x1 + 1 < W and opn[yr, x1 + 1] != 0:
                        tv = base + int(water[yr, x1 + 1])
                        kk = kbase | SUB_RIGHT
                        if tv < t_best or (tv == t_best and kk < t_key):
                            t_best = tv
                            t_key = kk
                            t_pos = (yr << 32) | (x1 + 1)
                body[b, B_SP] = s_pos
                body[b, B_TP] = t_pos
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
        # Make each move that waits for nothing, in key order (one that waited for a move made
        # in this loop sees it made): pressure_pass step 4's order wherever two moves share a
        # cell.  A move waits while a body that may write its source or target cell (a run
        # under the cell or beside it) is open, or closed, before it and not yet decided.
        kept = 0
        for q in range(npend):
            b = pend[q]
            kb = body[b, B_KEY]
            wait = False
            for c2 in range(2):
                c = body[b, B_SP] if c2 == 0 else body[b, B_TP]
                cy = c >> 32
                cx = c & M32
                if (fb[cy + 1, cx >> 5] >> (cx & 31)) & 1:
                    continue  # a full cell: its own body's only
                for k3 in range(3):
                    ny = cy + 1 if k3 == 0 else cy
                    nx = cx if k3 == 0 else (cx - 1 if k3 == 1 else cx + 1)
                    if ny >= H or nx < 0 or nx >= W:
                        continue
                    if ((fb[ny + 1, nx >> 5] >> (nx & 31)) & 1) == 0:
                        continue
                    ra = rid[ny, nx]  # the run of row ny holding column nx
                    while runs[ra, 3] != ra:
                        runs[ra, 3] = runs[runs[ra, 3], 3]
                        ra = runs[ra, 3]
                    if ra == b:
                        continue
                    sa = body[ra, B_STATE]
                    if sa & CLOSED == 0 or (sa & DECIDED == 0 and body[ra, B_KEY] < kb):
                        wait = True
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
            sx = sp & M32
            ty = tp >> 32
            tx = tp & M32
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
        st[2] = kept
        # The scan's bound: below every open body, waiting move and row still to be read.
        low = y + 1
        if y == 0:
            low = 0
        else:
            for r in range(rowstart[y], rowend[y]):
                b = r
                while runs[b, 3] != b:
                    b = runs[b, 3]
                bb = body[b, B_BOT] + 1
                if bb > low:
                    low = bb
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
        nw = (width + 31) >> 5
        self.cap = cap
        self.fb = np.zeros((height + 2, nw), np.int64)
        self.runs = np.zeros((cap, RUNS), np.int64)
        self.rid = np.zeros((height, width), np.int32)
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
up_rows_jit = kernel(rebind(up_rows, "up_rows_jit", pack_rows=pack_rows_jit))
up_correct_jit = kernel(up_correct)
