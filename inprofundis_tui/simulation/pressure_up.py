"""The pressure pass built bottom-up, a few rows at a time: what lets ticks overlap under the
default rules (issue 9; ``simulation/wavefront.py``).

``pressure.pressure_pass`` reads the whole world before it moves anything, so under the
``pressure`` rules tick t + 1 could not start anywhere before tick t had finished everywhere.
This module computes the very same pass (same moves, same amounts, same order wherever order
matters, same counters and log) row by row from the bottom, as the rows of tick t become final:

- ``up_rows`` takes the rows ``[y_stop, done)`` bottom-up: each row's runs of full cells, their
  falling test, the sources and targets they offer (the candidates ``pressure_pass``'s step 3
  reads around them) and their unions with the runs of the row below (a body's data is the
  union of its runs': highest source, lowest target, top row, its *key* -- the first run in the
  top-down scan, ``y << 32 | x0`` of its top row's leftmost run -- and whether it falls);
- a body is *closed* once the row above its top has been taken and joined none of it; then
  its source and target are final, and it is decided: no move, or a pending move;
- a pending move is made as soon as no body that may also write its source or target cell
  and comes before it in ``pressure_pass``'s move order (the keys, increasing) is undecided or
  pending.  A cell not full can be a candidate only of the bodies with a run under it or
  beside it (rows c.y and c.y + 1, all taken by then); a full source cell belongs to its own
  body only.  So two moves that share a cell are made in key order, as ``pressure_pass`` makes
  them, and the others commute (each reads and writes its two cells only, and adds to the
  write counters);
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

#: Rows of ``runs``: x0, x1, row, union-find parent.
RUNS = 4
#: Rows of ``body`` (by root): top, bottom, key, state (1 falling, 2 closed, 4 decided),
#: source S, its scan key, its position, target T, its scan key, its position.
BODY = 10
B_TOP, B_BOT, B_KEY, B_STATE, B_S, B_SK, B_SP, B_T, B_TK, B_TP = range(BODY)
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


def _find(parent, r):
    while parent[r] != r:
        parent[r] = parent[parent[r]]
        r = parent[r]
    return r


def _run_at(runs, rowstart, rowend, y, x):
    """The run of row y holding column x (a full cell there), by bisection."""
    lo = rowstart[y]
    hi = rowend[y] - 1
    while lo < hi:
        mid = (lo + hi + 1) >> 1
        if runs[0, mid] <= x:
            lo = mid
        else:
            hi = mid - 1
    return lo


def _blocked(c, runs, rowstart, rowend, body, fb, b, H, W):
    """Whether the move of body b must wait for another body that may write cell c
    (``y << 32 | x``): one with a run under c or beside it, open, or before b and undecided."""
    cy = c >> 32
    cx = c & M32
    if (fb[cy + 1, cx >> 5] >> (cx & 31)) & 1:
        return False  # a full cell: its own body's only
    parent = runs[3]
    for k in range(3):
        ny = cy + 1 if k == 0 else cy
        nx = cx if k == 0 else (cx - 1 if k == 1 else cx + 1)
        if ny >= H or nx < 0 or nx >= W:
            continue
        if ((fb[ny + 1, nx >> 5] >> (nx & 31)) & 1) == 0:
            continue
        a = _find(parent, _run_at(runs, rowstart, rowend, ny, nx))
        if a == b:
            continue
        sa = body[B_STATE, a]
        if sa & CLOSED == 0:
            return True
        if sa & DECIDED == 0 and body[B_KEY, a] < body[B_KEY, b]:
            return True
    return False


def _log(c, water, flags, plog, pmark, lhead, lnext, st):
    """Log cell c before its first write this pass; returns its log index."""
    cy = c >> 32
    cx = c & M32
    if pmark[cy, cx] == 0:
        pmark[cy, cx] = 1
        i = st[3]
        st[3] = i + 1
        plog[0, i] = cy
        plog[1, i] = cx
        plog[2, i] = water[cy, cx]
        plog[3, i] = flags[cy, cx]
        lnext[i] = lhead[cy]
        lhead[cy] = i
        return i
    i = lhead[cy]
    while plog[1, i] != cx:
        i = lnext[i]
    return i


def _move(b, body, water, flags, segstate, plog, pmark, lhead, lnext, st, units, H):
    """``pressure_pass``'s step 4 for body b: the amount from the current levels, then the
    writes, the log (its post-pass state kept up to date) and the write counters."""
    sp = body[B_SP, b]
    tp = body[B_TP, b]
    sy = sp >> 32
    sx = sp & M32
    ty = tp >> 32
    tx = tp & M32
    ls = int(water[sy, sx])
    lt = int(water[ty, tx])
    m = (CAP * (H - 1 - sy) + ls - CAP * (H - 1 - ty) - lt) // 2
    if m > ls:
        m = ls
    if m > CAP - lt:
        m = CAP - lt
    if m > units:
        m = units
    if m <= 0:
        return
    wcount = segstate[1]
    rcnt = segstate[5]
    i_s = _log(sp, water, flags, plog, pmark, lhead, lnext, st)
    i_t = _log(tp, water, flags, plog, pmark, lhead, lnext, st)
    wcount[sy, sx // SEG] += 1
    rcnt[sy, 0] += 1
    wcount[ty, tx // SEG] += 1
    rcnt[ty, 0] += 1
    water[sy, sx] = ls - m
    if ls == m:
        flags[sy, sx] = 0
    water[ty, tx] = lt + m
    plog[4, i_s] = int(water[sy, sx]) | (int(flags[sy, sx]) << 8)
    plog[4, i_t] = int(water[ty, tx]) | (int(flags[ty, tx]) << 8)


def up_rows(opn, ob, water, flags, segstate, fb, runs, rowstart, rowend, body, pend, plog,
            pmark, lhead, lnext, st, y_stop, units):
    """Take rows st[0] - 1 down to ``y_stop`` (all rows below them taken), decide the bodies
    that close and make every move no longer waiting; after row 0, finish the pass.  Returns
    the lowest row a scan of this tick may run down to (st[4]).

    opn: uint8 (H, W) open mask; ob: int64 (H + 2, nw) its bit rows (``pressure.open_bits``);
    fb: int64 (H + 2, nw) scratch (full bits); runs: int64 (RUNS, >= H * ((W + 1) // 2));
    rowstart, rowend: int64 (H,); body: int64 (BODY, runs' cap); pend: int64 (runs' cap,);
    plog: int64 (5, 2 * runs' cap); pmark: uint8 (H, W) all zero at the start (cleared by
    ``up_correct``); lhead: int64 (H,); lnext: int64 (2 * runs' cap,); st: int64 (ST,)."""
    H = water.shape[0]
    W = water.shape[1]
    nw = fb.shape[1]
    rx0 = runs[0]
    rx1 = runs[1]
    ry = runs[2]
    parent = runs[3]
    y = st[0] - 1
    while y >= y_stop and y >= 0:
        if y > 0:
            pack_rows(water, 3, fb, y - 1, y)  # row y - 1, as the pass found it
        base = CAP * (H - 1 - y)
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
                rx0[r] = x0
                rx1[r] = x1
                ry[r] = y
                parent[r] = r
                fall = 0
                for k in range(x0 >> 5, (x1 >> 5) + 1):
                    lo = x0 - 32 * k if x0 > 32 * k else 0
                    hi = x1 - 32 * k if x1 < 32 * k + 31 else 31
                    rm = ((1 << (hi - lo + 1)) - 1) << lo
                    fall |= rm & ob[y + 2, k] & ~fb[y + 2, k]
                body[B_TOP, r] = y
                body[B_BOT, r] = y
                body[B_KEY, r] = (y << 32) | x0
                body[B_STATE, r] = FALLING if fall != 0 else 0
                # The run's candidates (pressure_pass step 3), each with its scan key.
                s_best = -1
                s_key = NO_KEY
                s_pos = 0
                t_best = NO_TARGET
                t_key = NO_KEY
                t_pos = 0
                kbase = (y << 42) | (x0 << 21)
                if y == 0:
                    s_best = base + CAP
                    s_key = kbase
                    s_pos = x0
                else:
                    wa = water[y - 1]
                    oa = opn[y - 1]
                    for k in range(x0 >> 5, (x1 >> 5) + 1):
                        lo = x0 - 32 * k if x0 > 32 * k else 0
                        hi = x1 - 32 * k if x1 < 32 * k + 31 else 31
                        cand = (((1 << (hi - lo + 1)) - 1) << lo) & ~fb[y, k]
                        while cand != 0:
                            xa = 32 * k + trailing_zeros(cand)
                            cand &= cand - 1
                            lv = int(wa[xa])
                            kk = kbase | (xa - x0)
                            if lv == 0:
                                if base + CAP > s_best:
                                    s_best = base + CAP
                                    s_key = kk
                                    s_pos = (y << 32) | xa
                                if base + CAP < t_best and oa[xa] != 0:
                                    t_best = base + CAP
                                    t_key = kk
                                    t_pos = ((y - 1) << 32) | xa
                            else:
                                sv = base + CAP + lv
                                if sv > s_best:
                                    s_best = sv
                                    s_key = kk
                                    s_pos = ((y - 1) << 32) | xa
                                if sv < t_best:
                                    t_best = sv
                                    t_key = kk
                                    t_pos = ((y - 1) << 32) | xa
                if x0 > 0 and opn[y, x0 - 1] != 0 and base + int(water[y, x0 - 1]) < t_best:
                    t_best = base + int(water[y, x0 - 1])
                    t_key = kbase | SUB_LEFT
                    t_pos = (y << 32) | (x0 - 1)
                if x1 + 1 < W and opn[y, x1 + 1] != 0 and base + int(water[y, x1 + 1]) < t_best:
                    t_best = base + int(water[y, x1 + 1])
                    t_key = kbase | SUB_RIGHT
                    t_pos = (y << 32) | (x1 + 1)
                body[B_S, r] = s_best
                body[B_SK, r] = s_key
                body[B_SP, r] = s_pos
                body[B_T, r] = t_best
                body[B_TK, r] = t_key
                body[B_TP, r] = t_pos
                # Join the runs below it overlaps (in x order, like this row's).
                while a < a_end and rx1[a] < x0:
                    a += 1
                b = a
                while b < a_end and rx0[b] <= x1:
                    ra = _find(parent, b)
                    rb = _find(parent, r)
                    if ra != rb:
                        lo_r = ra if ra < rb else rb
                        hi_r = rb if ra < rb else ra
                        parent[hi_r] = lo_r
                        if body[B_TOP, hi_r] < body[B_TOP, lo_r]:
                            body[B_TOP, lo_r] = body[B_TOP, hi_r]
                        if body[B_BOT, hi_r] > body[B_BOT, lo_r]:
                            body[B_BOT, lo_r] = body[B_BOT, hi_r]
                        if body[B_KEY, hi_r] < body[B_KEY, lo_r]:
                            body[B_KEY, lo_r] = body[B_KEY, hi_r]
                        body[B_STATE, lo_r] |= body[B_STATE, hi_r]
                        if body[B_S, hi_r] > body[B_S, lo_r] or (
                                body[B_S, hi_r] == body[B_S, lo_r]
                                and body[B_SK, hi_r] < body[B_SK, lo_r]):
                            body[B_S, lo_r] = body[B_S, hi_r]
                            body[B_SK, lo_r] = body[B_SK, hi_r]
                            body[B_SP, lo_r] = body[B_SP, hi_r]
                        if body[B_T, hi_r] < body[B_T, lo_r] or (
                                body[B_T, hi_r] == body[B_T, lo_r]
                                and body[B_TK, hi_r] < body[B_TK, lo_r]):
                            body[B_T, lo_r] = body[B_T, hi_r]
                            body[B_TK, lo_r] = body[B_TK, hi_r]
                            body[B_TP, lo_r] = body[B_TP, hi_r]
                    b += 1
        rowend[y] = nr
        st[1] = nr
        st[0] = y
        # Bodies whose top is row y + 1 joined nothing in row y: closed, decided or pending.
        if y + 1 < H:
            _close_row(y + 1, runs, rowstart, rowend, body, pend, st)
        if y == 0:
            _close_row(0, runs, rowstart, rowend, body, pend, st)
        _settle_pending(runs, rowstart, rowend, body, pend, fb, water, flags, segstate, plog,
                        pmark, lhead, lnext, st, units, H, W)
        # The scan's bound: below every open body, pending move and row still to be read.
        low = y + 1
        if y == 0:
            low = 0
        else:
            for r in range(rowstart[y], rowend[y]):
                bb = body[B_BOT, _find(parent, r)] + 1
                if bb > low:
                    low = bb
            for q in range(st[2]):
                pb = pend[q]
                yy = (body[B_SP, pb] >> 32) + 1
                if yy > low:
                    low = yy
                yy = (body[B_TP, pb] >> 32) + 1
                if yy > low:
                    low = yy
        st[4] = low
        y -= 1
    return st[4]


def _close_row(yc, runs, rowstart, rowend, body, pend, st):
    """Close the bodies whose top row is yc: a resting body with S - T >= 2 is pending, any
    other is decided (no move)."""
    parent = runs[3]
    for r in range(rowstart[yc], rowend[yc]):
        b = _find(parent, r)
        s = body[B_STATE, b]
        if s & CLOSED != 0 or body[B_TOP, b] != yc:
            continue
        body[B_STATE, b] = s | CLOSED
        if s & FALLING == 0 and body[B_S, b] - body[B_T, b] >= 2:
            pend[st[2]] = b
            st[2] += 1
        else:
            body[B_STATE, b] |= DECIDED


def _settle_pending(runs, rowstart, rowend, body, pend, fb, water, flags, segstate, plog, pmark,
                    lhead, lnext, st, units, H, W):
    """Make every pending move that waits for nothing, in key order (so a move that waited
    for one made in this round sees it made); keep the others pending, in key order."""
    n = st[2]
    for i in range(1, n):  # insertion sort by key (the list is short and mostly sorted)
        v = pend[i]
        kv = body[B_KEY, v]
        j = i - 1
        while j >= 0 and body[B_KEY, pend[j]] > kv:
            pend[j + 1] = pend[j]
            j -= 1
        pend[j + 1] = v
    kept = 0
    for i in range(n):
        b = pend[i]
        if (_blocked(body[B_SP, b], runs, rowstart, rowend, body, fb, b, H, W)
                or _blocked(body[B_TP, b], runs, rowstart, rowend, body, fb, b, H, W)):
            pend[kept] = b
            kept += 1
            continue
        _move(b, body, water, flags, segstate, plog, pmark, lhead, lnext, st, units, H)
        body[B_STATE, b] |= DECIDED
    st[2] = kept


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


class UpScratch:
    """The arrays of one bottom-up pass (one set per tick in flight)."""

    def __init__(self, height: int, width: int):
        nw = (width + 31) >> 5
        cap = height * ((width + 1) // 2) + 1
        self.fb = np.zeros((height + 2, nw), np.int64)
        self.runs = np.zeros((RUNS, cap), np.int64)
        self.rowstart = np.zeros(height, np.int64)
        self.rowend = np.zeros(height, np.int64)
        self.body = np.zeros((BODY, cap), np.int64)
        self.pend = np.zeros(cap, np.int64)
        self.plog = np.zeros((5, 2 * cap), np.int64)
        self.pmark = np.zeros((height, width), np.uint8)
        self.lhead = np.zeros(height, np.int64)
        self.lnext = np.zeros(2 * cap, np.int64)
        self.st = np.zeros(ST, np.int64)

    def fits(self, height: int, width: int) -> bool:
        return self.pmark.shape == (height, width)


_find_jit = kernel(_find)
_run_at_jit = kernel(_run_at)
_blocked_jit = kernel(rebind(_blocked, "_blocked_jit", _find=_find_jit, _run_at=_run_at_jit))
_log_jit = kernel(_log)
_move_jit = kernel(rebind(_move, "_move_jit", _log=_log_jit))
_close_row_jit = kernel(rebind(_close_row, "_close_row_jit", _find=_find_jit))
_settle_pending_jit = kernel(rebind(_settle_pending, "_settle_pending_jit",
                                    _blocked=_blocked_jit, _move=_move_jit))
up_begin_jit = kernel(rebind(up_begin, "up_begin_jit", pack_rows=pack_rows_jit))
up_rows_jit = kernel(rebind(up_rows, "up_rows_jit", pack_rows=pack_rows_jit, _find=_find_jit,
                            _close_row=_close_row_jit, _settle_pending=_settle_pending_jit))
up_correct_jit = kernel(up_correct)
