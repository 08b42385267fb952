"""Pressure (the ``pressure`` ruleset, the default): connected water levels out as if pushed.

The article's automaton has no pressure: water only falls and spreads sideways, so the second
leg of a U-tube never rises above the pipe.  ``pressure_pass`` fixes that with one pass per tick
over the *bodies* of the world: a body is a 4-connected component of full cells (8 units), built
from the rows' runs of full cells with a union-find (the same row-run idea as the fast settle's
segment graph, ``generation/segments.py``, but over water instead of open space, rebuilt from the
water array each pass so nothing has to be kept in sync).  For each body:

- its *sources* are the cells whose top unit the body's weight can push: a partly filled cell
  resting on one of the body's full cells (surface ``S = base + level``), or a full cell of the
  body with rock, the border or an empty open cell above it (``S = base + 8``);
- its *targets* are the open, not-full cells touching the body from above or from the side
  (``T = base + level``; an empty cell above counts with level 0);
- ``base`` is the height of the cell's floor in units: ``8 * (H - 1 - y)``.

If the highest source stands at least 2 units over the lowest target, up to ``units`` units
(``(S - T) // 2`` at most, so the source never ends below the target) move from that source to
that target: the deepest open cell the body touches is filled from its highest point, which is
what pressure does in an incompressible liquid.  A body with an open, not-full cell directly
under one of its full cells is falling or draining: it is left to the ordinary rules (no
pressure in free fall; a slab dropping through air is not pushed sideways at its foot).

Choices (kept stable): one move per body per pass; ties go to the first candidate in the scan
(rows top-down, x increasing, the body's lowest run index), so the pass depends only on the
water and the rock -- never on the tick, the flags or the hash.  The moved water keeps the
target's flags (an empty target has none); a source left empty loses its flags.

Why the ruleset still comes to rest (extends the argument in ``water.py``).  The ordinary
``level`` moves strictly decrease (potential energy, sum of squared levels) in lexicographic
order, except a transfer into an unsupported cell, which is followed by a strict move.  A
pressure move of m units from a cell at (row ys, level ls) to one at (row yt, level lt) requires
``T + m <= S - m``: every unit lands strictly lower than it left.  The target row cannot be
above the source row (that would need ``lt + m + 8 <= ls - m`` with ``ls <= 8``); if it is
below, the potential energy drops by ``m * (yt - ys)``; if it is the same row, the sum of
squares changes by ``2m(lt - ls + m) < 0``.  So pressure moves are strict moves too; the
pair is a bounded integer; no state repeats; the world comes to rest.  At rest, every body has
no open cell under it that is not full (the ordinary rules would pour into it), and its highest
source is within one unit of its lowest target; since every partly filled cell resting on the
body is both, **every surface of a body is level to within one unit**, across any number of rows
and legs (a U-tube, communicating vessels of any widths, a reservoir and the basin it drains into
once they connect).  Pipes do not siphon: a crest of full cells under rock is a source
(``S = base + 8``), so a crest higher than the surfaces drains until the body splits.

Mass is exact (units are moved, never made), levels stay in 0..8 (``m <= ls`` and
``m <= 8 - lt``) and water never enters rock (targets are open cells).

Sleeping stays exact: every cell the pass writes bumps its (row, segment) write counter and its
row counter in ``segstate`` (what the ordinary kernel's sleep tests read).  The pass itself is
skipped exactly: it reads only the water and the rock, so when nothing was written since a pass
that moved nothing (the sum of the row counters is unchanged), it would move nothing again.
Body by body as well: a body none of whose runs' cells, nor the cells above, below and beside
them, lies in a (row, segment) written since the previous pass (``seg_seen``) is the very same
body around the very same cells, so it keeps that pass's verdict, which was "no move" (a move
writes inside those segments); its sources and targets are not searched.  Between calls ``water.pressure_state`` keeps a *quiet certificate*: the water of the last pass
that moved nothing (when nothing was written after it), with the rock it saw.  A call whose
world still equals it, word for word, skips its first pass too, so a world at rest pays two
memory compares per call and no pass at all.  The same kept copy of the rock carries the open
mask the pass reads (recomputed whenever the rock differs), so the pass never looks up a
material per cell.

Changed count: the pass logs each cell's state before its first write (``plog``) and after the
pass; once the ordinary tick is done, ``changed_correction`` turns the ordinary kernel's count
(which started from the post-pressure state) into the exact count from the tick's start.

Other liquids: with oil or lava present the liquids pass runs ``simulation/pressure_liquids.py``
instead, the same per-body pass once per liquid with every head weighed by density (on a
water-only world it moves exactly what this pass moves).
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.simulation.hashjit import trailing_zeros
from inprofundis_tui.simulation.jitconfig import kernel, rebind

CAP = 8
SEG = 64  # must equal water.SEG (the sleep segment width)
LOW_BITS = 0x0101010101010101
FULL8 = 0x0808080808080808
NO_TARGET = 1 << 40
#: Units one move may carry at most (a cell's worth), and passes run every tick: the defaults.
UNITS = 8
EVERY = 1
#: Rows of ``runs``: y, x0, x1, union-find parent.  ``best``: S, source pos, T, target pos,
#: state (bit 0 dirty, bit 1 falling: only state 1, dirty and resting, is searched and moved).
RUN_ROWS = 4
BEST_ROWS = 5


def pressure_pass(opn, water, flags, segstate, runs, best, plog, pmark, units, seg_seen):
    """One pressure pass, in place.  Returns the number of logged (written) cells, or -1 when
    ``runs`` is too small (nothing has been written then: grow it and call again).

    opn: uint8 (H, W), 1 where the cell is open (``open_mask``).
    runs: int64 (RUN_ROWS, cap); best: int64 (BEST_ROWS, cap); plog: int64 (5, >= 2 cap):
    rows y, x, old water, old flags, post-pass (water | flags << 8) of each written cell.
    pmark: uint8 (H, W) all zero (cells logged this pass; cleared by ``changed_correction``).
    seg_seen: int64 (H, nseg): each (row, segment) write counter when the previous pass read
    it (-1: no previous pass); updated here.
    """
    H = water.shape[0]
    W = water.shape[1]
    cap = runs.shape[1]
    nwords = W >> 3
    ntail = W - nwords * 8
    nkw = nwords + (1 if ntail > 0 else 0)  # words of a row, the last maybe partial
    ry = runs[0]
    rx0 = runs[1]
    rx1 = runs[2]
    parent = runs[3]
    bs = best[0]
    bsp = best[1]
    bt = best[2]
    btp = best[3]
    state = best[4]  # bit 0: a cell it reads was written since the previous pass; bit 1: falling
    wcount = segstate[1]
    rcnt = segstate[5]
    nseg = wcount.shape[1]
    # -- 1. One sweep over the rows, top-down.  Runs of full cells, found a word (8 cells) at a
    # time: bit 0 of byte i of ``fm`` says cell 8k+i is full (levels are <= 8, so that is bit 3
    # of the byte).  Each run is joined to the runs of the row above that it overlaps (both
    # rows' runs are in x order), and right away gets its state: *dirty* when a cell it reads
    # (its own row and the rows above and below, one cell wider) lies in a (row, segment)
    # written since the previous pass, *falling* when an open cell under it is not full.  A
    # body none of whose runs is dirty is the very same body around the very same cells, so
    # the previous pass's verdict stands -- and that was "no move" (a move writes inside those
    # segments).  A body with a falling run is left to the ordinary rules.  (One sweep with the
    # row below at hand: separate passes over the runs made a row view per run's row again.)
    nr = 0
    prev_lo = 0
    prev_hi = 0
    wd = water[0]  # the row below (y + 1), made once per row
    od = opn[0]
    wd64 = water[0, : nwords * 8].view(np.int64)
    od64 = opn[0, : nwords * 8].view(np.int64)
    wr = wd
    wr64 = wd64
    rowstart = np.empty(H + 1, np.int64)  # the runs of row y: rowstart[y] .. rowstart[y + 1]
    for y in range(H):
        cur_lo = nr
        rowstart[y] = nr
        wu = wr  # the row above (row 0: itself, unused)
        wu64 = wr64
        wr = wd  # this row is the previous row's "below"
        wr64 = wd64
        if y + 1 < H:
            wd = water[y + 1]
            od = opn[y + 1]
            wd64 = water[y + 1, : nwords * 8].view(np.int64)
            od64 = opn[y + 1, : nwords * 8].view(np.int64)
        acc = 0
        for k in range(nwords):  # a row with no full cell at all (the common case) is skipped
            acc |= wr64[k]
        for x in range(nwords * 8, W):
            acc |= int(wr[x])
        if (acc >> 3) & LOW_BITS == 0:  # no byte with bit 3 set: no level-8 cell
            prev_lo = nr
            prev_hi = nr
            continue
        start = -1
        skip = 0  # the full-bits of a word that changes nothing: none outside a run, all in one
        for k in range(nkw):
            if k < nwords:
                wv = wr64[k]
            else:  # the row's last, partial word, read cell by cell
                wv = 0
                for i in range(ntail):
                    wv |= int(wr[8 * k + i]) << (8 * i)
            fm = (wv >> 3) & LOW_BITS
            if fm == skip:  # (one test a word: most words hold no full cell)
                continue
            i = 0  # bit position of the scan inside the word (a multiple of 8)
            while True:
                if start < 0:
                    rest = fm >> i
                    if rest == 0:
                        break
                    i += trailing_zeros(rest)
                    start = 8 * k + (i >> 3)
                    skip = LOW_BITS
                else:
                    rest = ((~fm) & LOW_BITS) >> i
                    if rest == 0:
                        break
                    i += trailing_zeros(rest)
                    if nr >= cap:
                        return -1
                    ry[nr] = y
                    rx0[nr] = start
                    rx1[nr] = 8 * k + (i >> 3) - 1
                    parent[nr] = nr
                    nr += 1
                    start = -1
                    skip = 0
        if start >= 0:
            if nr >= cap:
                return -1
            ry[nr] = y
            rx0[nr] = start
            rx1[nr] = W - 1
            parent[nr] = nr
            nr += 1
        # Union with the overlapping runs of the row above (the lower index becomes the root).
        a = prev_lo
        b = cur_lo
        while a < prev_hi and b < nr:
            if rx0[a] <= rx1[b] and rx0[b] <= rx1[a]:
                ra = a  # find with path halving, inline (array-taking helpers are slow)
                while parent[ra] != ra:
                    parent[ra] = parent[parent[ra]]
                    ra = parent[ra]
                rb = b
                while parent[rb] != rb:
                    parent[rb] = parent[parent[rb]]
                    rb = parent[rb]
                if ra < rb:
                    parent[rb] = ra
                elif rb < ra:
                    parent[ra] = rb
            if rx1[a] < rx1[b]:
                a += 1
            else:
                b += 1
        # Each new run's state.  A falling run with no full cell above or below it is a body
        # of its own (its row's run is maximal) that cannot move: it is dropped here (the runs
        # of this row are kept packed; their parents are themselves or in earlier rows).  In
        # a wet cave most full cells are such falling drops.
        ylo = y - 1 if y > 0 else 0
        yhi = y + 2 if y + 2 <= H else H
        nk = cur_lo
        for r in range(cur_lo, nr):
            x0 = rx0[r]
            x1 = rx1[r]
            fall = 0
            near = 0  # full cells right above or below the run
            for k in range(x0 >> 3, (x1 >> 3) + 1):
                lo = x0 if x0 > 8 * k else 8 * k
                hi = x1 if x1 < 8 * k + 7 else 8 * k + 7
                rm = (LOW_BITS >> (8 * (7 - hi + lo))) << (8 * (lo - 8 * k))
                if y + 1 < H:
                    if k < nwords:
                        wv = wd64[k]
                        ov = od64[k]
                    else:
                        wv = 0
                        ov = 0
                        for i in range(ntail):
                            wv |= int(wd[8 * k + i]) << (8 * i)
                            ov |= int(od[8 * k + i]) << (8 * i)
                    fall |= (~(wv >> 3)) & rm & ov  # a run cell over an open cell not full
                    near |= (wv >> 3) & rm
                if y > 0:
                    if k < nwords:
                        uv = wu64[k]
                    else:
                        uv = 0
                        for i in range(ntail):
                            uv |= int(wu[8 * k + i]) << (8 * i)
                    near |= (uv >> 3) & rm
            if fall != 0 and near == 0:
                continue
            st = 2 if fall != 0 else 0
            if st == 0:  # (a falling body is left alone whether dirty or not)
                g0 = (x0 - 1 if x0 > 0 else 0) // SEG
                g1 = (x1 + 1 if x1 + 1 < W else W - 1) // SEG
                for yy in range(ylo, yhi):
                    for g in range(g0, g1 + 1):
                        if wcount[yy, g] != seg_seen[yy, g]:
                            st = 1
                    if st != 0:
                        break
            ry[nk] = y
            rx0[nk] = x0
            rx1[nk] = x1
            parent[nk] = nk if parent[r] == r else parent[r]
            state[nk] = st
            nk += 1
        nr = nk
        prev_lo = cur_lo
        prev_hi = nr
    rowstart[H] = nr
    if nr == 0:
        return 0
    # What this pass read (a pass that ran out of room above is redone from the same counts).
    for y in range(H):
        for g in range(nseg):
            seg_seen[y, g] = wcount[y, g]
    # -- 2. Roots (a parent always has a lower index, so one hop after the earlier runs are
    # resolved) and each body's state: dirty if any run is, falling if any run is.
    for r in range(nr):
        root = parent[parent[r]]
        parent[r] = root
        state[root] |= state[r]
    # -- 3. Each resting dirty body's sources and targets (first in scan order wins ties), row
    # by row: the row views are made once per row (a view assigned inside the loop over runs
    # cost reference-count calls on every run).
    for y in range(H):
        r_lo = rowstart[y]
        r_hi = rowstart[y + 1]
        need = False
        for r in range(r_lo, r_hi):
            if state[parent[r]] == 1:
                need = True
                break
        if not need:
            continue
        ya = y - 1 if y > 0 else 0  # the row above (unused on row 0)
        wa = water[ya]
        oa = opn[ya]
        wa64 = water[ya, : nwords * 8].view(np.int64)
        oa64 = opn[ya, : nwords * 8].view(np.int64)
        base = CAP * (H - 1 - y)
        for r in range(r_lo, r_hi):
            root = parent[r]
            if state[root] != 1:
                continue
            if root == r:
                bs[r] = -1
                bt[r] = NO_TARGET
            x0 = rx0[r]
            x1 = rx1[r]
            s_best = bs[root]
            s_pos = bsp[root]
            t_best = bt[root]
            t_pos = btp[root]
            if y == 0:
                if base + CAP > s_best:
                    s_best = base + CAP
                    s_pos = x0
            else:
                for k in range(x0 >> 3, (x1 >> 3) + 1):
                    if k < nwords:
                        wv = wa64[k]
                        ov = oa64[k]
                    else:
                        wv = 0
                        ov = 0
                        for i in range(ntail):
                            wv |= int(wa[8 * k + i]) << (8 * i)
                            ov |= int(oa[8 * k + i]) << (8 * i)
                    lo = x0 if x0 > 8 * k else 8 * k
                    hi = x1 if x1 < 8 * k + 7 else 8 * k + 7
                    rm = (LOW_BITS >> (8 * (7 - hi + lo))) << (8 * (lo - 8 * k))
                    cand = rm & ~(wv >> 3)  # under a cell that is not full
                    if cand == 0:
                        continue  # the body's interior
                    nz = wv | (wv >> 1)
                    nz = (nz | (nz >> 2)) & LOW_BITS  # the cell above holds water
                    empty = cand & ~nz
                    if empty != 0:
                        # A full cell under rock, the border or an empty cell: its top is a
                        # source.
                        if base + CAP > s_best:
                            s_best = base + CAP
                            s_pos = y * W + 8 * k + (trailing_zeros(empty) >> 3)
                        eo = empty & ov  # an empty *open* cell above is a target
                        if eo != 0 and base + CAP < t_best:
                            t_best = base + CAP
                            t_pos = (y - 1) * W + 8 * k + (trailing_zeros(eo) >> 3)
                    part = cand & nz
                    while part != 0:  # partly filled cells resting on the body
                        bpos = trailing_zeros(part)
                        part &= part - 1
                        xa = 8 * k + (bpos >> 3)
                        sv = base + CAP + int(wa[xa])
                        if sv > s_best:
                            s_best = sv
                            s_pos = (y - 1) * W + xa
                        if sv < t_best:
                            t_best = sv
                            t_pos = (y - 1) * W + xa
            if x0 > 0 and opn[y, x0 - 1] != 0 and base + int(water[y, x0 - 1]) < t_best:
                t_best = base + int(water[y, x0 - 1])
                t_pos = y * W + x0 - 1
            if x1 + 1 < W and opn[y, x1 + 1] != 0 and base + int(water[y, x1 + 1]) < t_best:
                t_best = base + int(water[y, x1 + 1])
                t_pos = y * W + x1 + 1
            bs[root] = s_best
            bsp[root] = s_pos
            bt[root] = t_best
            btp[root] = t_pos
    # -- 4. One move per resting dirty body, its amount re-read from the current levels (a cell
    # may belong to two bodies' candidates), so every unit lands strictly lower than it left.
    nlog = 0
    for r in range(nr):
        if parent[r] != r or state[r] != 1 or bs[r] - bt[r] < 2:
            continue
        sy = bsp[r] // W
        sx = bsp[r] - sy * W
        ty = btp[r] // W
        tx = btp[r] - ty * W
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
            continue
        for c in range(2):
            cy = sy if c == 0 else ty
            cx = sx if c == 0 else tx
            if pmark[cy, cx] == 0:
                pmark[cy, cx] = 1
                plog[0, nlog] = cy
                plog[1, nlog] = cx
                plog[2, nlog] = water[cy, cx]
                plog[3, nlog] = flags[cy, cx]
                nlog += 1
            wcount[cy, cx // SEG] += 1
            rcnt[cy, 0] += 1
        water[sy, sx] = ls - m
        if ls == m:
            flags[sy, sx] = 0  # an empty cell carries no flags
        water[ty, tx] = lt + m
    for i in range(nlog):
        plog[4, i] = int(water[plog[0, i], plog[1, i]]) | (int(flags[plog[0, i], plog[1, i]]) << 8)
    return nlog


pressure_pass_jit = kernel(pressure_pass)


def changed_correction(water, flags, plog, pmark, nlog):
    """The ordinary tick counted changes from the post-pass state; make the count exact from the
    tick's start for the cells the pass wrote, and clear their ``pmark``.  Returns the delta."""
    delta = 0
    for i in range(nlog):
        y = plog[0, i]
        x = plog[1, i]
        w = int(water[y, x])
        f = int(flags[y, x])
        if w != plog[2, i] or f != plog[3, i]:
            delta += 1
        if (w | (f << 8)) != plog[4, i]:
            delta -= 1
        pmark[y, x] = 0
    return delta


changed_correction_jit = kernel(changed_correction)


def total_writes(segstate):
    """Sum of the row write counters: unchanged means nothing at all was written."""
    rcnt = segstate[5]
    t = 0
    for y in range(rcnt.shape[0]):
        t += rcnt[y, 0]
    return t


total_writes_jit = kernel(total_writes)


def same_bytes(a, b):
    """Two uint8 (H, W) arrays are equal (compared a word at a time)."""
    H = a.shape[0]
    W = a.shape[1]
    nwords = W >> 3
    for y in range(H):
        a64 = a[y, : nwords * 8].view(np.int64)
        b64 = b[y, : nwords * 8].view(np.int64)
        for k in range(nwords):
            if a64[k] != b64[k]:
                return False
        for x in range(nwords * 8, W):
            if a[y, x] != b[y, x]:
                return False
    return True


same_bytes_jit = kernel(same_bytes)


def open_mask(mat, solid, opn):
    """opn[y, x] = 1 where the cell's material lets liquid in."""
    H = mat.shape[0]
    W = mat.shape[1]
    for y in range(H):
        for x in range(W):
            opn[y, x] = 1 if solid[mat[y, x]] == 0 else 0


open_mask_jit = kernel(open_mask)


def pass_fresh(opn, water, flags, segstate, plog, pmark):
    """One pressure pass with fresh scratch (every body counted as written, runs grown until
    they fit): what a tick that keeps nothing between ticks runs.  ``plog`` (5, >= 2) and
    ``pmark`` (H, W, all zero) receive the log; returns (written cells, the log array used)."""
    H = water.shape[0]
    cap = H * water.shape[1] // 32 + 64
    nlog = -1
    while nlog < 0:
        runs = np.empty((RUN_ROWS, cap), np.int64)
        best = np.empty((BEST_ROWS, cap), np.int64)
        if plog.shape[1] < 2 * cap:
            plog = np.empty((5, 2 * cap), np.int64)
        seg_seen = np.full((H, segstate.shape[2]), -1, np.int64)
        nlog = pressure_pass(opn, water, flags, segstate, runs, best, plog, pmark, UNITS,
                             seg_seen)
        cap *= 2
    return nlog, plog


pass_fresh_jit = kernel(rebind(pass_fresh, "pass_fresh_jit", pressure_pass=pressure_pass_jit))
