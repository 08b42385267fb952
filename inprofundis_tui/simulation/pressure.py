"""Pressure (the ``pressure`` ruleset, the default): connected water levels out as if pushed.

The article's automaton has no pressure: water only falls and spreads sideways, so the second
leg of a U-tube never rises above the pipe.  ``pressure_pass`` fixes that with one pass per tick
over the *bodies* of the world: a body is a 4-connected component of full cells (8 units), built
from the rows' runs of full cells with a union-find (the same row-run idea as the fast settle's
segment graph, ``generation/segments.py``, but over water instead of open space, rebuilt from the
water array each pass so nothing has to be kept in sync; the runs come from bit rows: "Speed"
below).  For each body:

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

Speed (issue 8: the pass on flowing wet caves).  The pass reads the grid as *bit rows*, 32 cells
a word (``pack_rows``): the full cells of every row, made once per pass from the water (eight
levels read as one word, their bit 3 gathered by shifts), and the open cells, made once per
call by ``water_ticks_with`` (``open_bits``; the rock does not change during a call).  A row's
runs come from its full bits (a start is a full bit with none on its left, an end likewise on
the right); a run's *falling* test (full bits over open, not full bits) and its *near* test
(full bits above or below) are word operations, and so is the choice of the cells above a run
that can be sources or targets (the not-full bits of the row above): only those cells' levels
are read.  A run inside one word (most runs) skips the word loop; a run with no full cell above
skips the union walk; a lone falling run is dropped without a branch (its slot is reused).
Measured in-process against the previous pass (same process, same states, every pass's result
compared word for word; the fastest of 3 warm calls per tick, averaged over the bench's 47
ticks, 1024x512): wet 4-5 cave 1.15 -> 0.76 ms a pass, flood 1.37 -> 0.69 ms, the water-only
cave 0.64 -> 0.40 ms; in place right after the ordinary tick (cold caches; one harness, a run
for each version) 1.39 -> 0.94 and 1.53 -> 0.71 ms.  Tried and
dropped: two tight loops for a row's run starts and ends, then one loop over the runs (2-10%
slower); branch-free source and target updates in step 3 (no change).  A multiply that gathers
a word's eight bits at once overflows int64, and the compiled code then lost bits (numba's signed
multiply need not wrap) while the plain-Python twin was right: the shifts stay in 0..2**57.

Speed, second round (22 Dec; what mostly costs here is unpredictable branches, not memory).
Step 1 visits only the words of a row that hold a full cell (``nzm``, per-row masks made with
the row-any test: no branch on each empty word); the written segments are bit rows too (``dm``,
32 segments a word: a run's dirty test is one mask; ``seg_seen`` takes the counters while they
are read, and a pass that cannot finish, -1, resets it to -1); positions are ``y << 32 | x``
(no division in the moves); step 3 starts each row at its first run to search.  For the tick
pipeline's one-tick calls (``water.pressure_pre_kept``) the open mask's bit rows are kept with
the mask (``kept_open_bits``: in ``water.pressure_state``'s validity words), not packed again
each tick, and ``same_bytes`` xor-reduces a row before its one test (0.064 -> 0.039 ms for the
1024x512 rock).  Measured with ``python tests/ab_pressure.py --ref main --reps 5 --calls 5``
(one process, the same pre-pass states, results compared bit for bit; 1024x512, 22 Dec 10:12
UTC, machine shared): a pass on the wet 4-5 cave 0.696 -> 0.583 ms (x1.19), the water-only
cave 0.348 -> 0.274 (x1.27), the flood 0.655 -> 0.629 (x1.04); the generated cave's pipeline
pass (sand, boulders, wood: ``pressure_pre_kept``) 0.504 -> 0.336 (x1.50); whole 47-tick calls,
pressure over level: wet 1.41x -> 1.35x, water-only 1.35x -> 1.27x, flood 1.34x -> 1.34x.
Tried and dropped (same harness, against the previous step): the falling, up and near bits of
a word computed once for all its runs (2-3% slower), one turn of the run loop per run instead
of two (2-5% slower), a lone falling run skipped by a branch instead of its slot reused (4-9%
slower), branch-free source and target updates in step 3 (no change), step 3 over a compacted
list of the runs to search (1-3% slower), the new run's root kept through its unions instead
of found (no change).  In ``pressure_liquids.layer_pass`` (``tests/
ab_liquids.py --scene oillava --rules pressure``): the falling test eight cells a word (slower,
0.15 -> 0.20 ms for water), the interior cells skipped in steps 2 and 3 by kept full-bit rows,
a branch-free list of the chunks to read, unions only for runs with a full cell above, the
liquid sums unrolled, positions without division -- none changed its time (1.16-1.18 ms a
tick on the oil and lava cave): its cost is spread over every run (~6,500 water runs of ~2
cells, 10-25 ns each per step), not in the cells a word trick could skip.

Where a pass's time goes (``python tests/measure_pressure_steps.py``: copies of the pass cut
short before each step, 22 Dec 12:35 UTC, machine shared), wet 4-5 cave, 0.569 ms a pass: bit
rows and dirty masks 0.064, runs and unions 0.217, roots 0.022, sources and targets 0.188,
moves 0.078; the water-only cave, 0.265 ms: 0.063, 0.138, 0.001, 0.051, 0.011.  Step 1's
~10,000 runs and step 3's searches are the cost, ~20-40 ns a run, mostly unpredictable branches.

Changed count: the pass logs each cell's state before its first write (``plog``) and after the
pass; once the ordinary tick is done, ``changed_correction`` turns the ordinary kernel's count
(which started from the post-pressure state) into the exact count from the tick's start.

Other liquids: with oil or lava present the liquids pass runs ``simulation/pressure_liquids.py``
instead, the same per-body pass once per liquid with every head weighed by density (on a
water-only world it moves exactly what this pass moves).
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core.hashjit import trailing_zeros
from inprofundis_tui.core.jitconfig import kernel, rebind

CAP = 8
SEG = 64  # must equal water.SEG (the sleep segment width)
SEG_SHIFT = 6
assert 1 << SEG_SHIFT == SEG
LOW_BITS = 0x0101010101010101
LOW7 = 0x00FFFFFFFFFFFFFF  # the low seven bytes of a word
NO_TARGET = 1 << 40
#: Units one move may carry at most (a cell's worth), and passes run every tick: the defaults.
#: (A pass every 2nd-8th tick ran the wet cave 12-22% faster but let a waterfall's mound stand
#: 17-24 units high, against 3: ``tests/measure_pressure_every.py``, docs/threads.md (d).)
UNITS = 8
EVERY = 1
M32 = 0xFFFFFFFF  # a bit row's word holds 32 cells (non-negative int64: no sign, no wrap)
#: Rows of ``runs``: x0, x1, union-find parent (a run's row: ``rowstart``).  ``best``: S, source pos, T, target pos,
#: state (bit 0 dirty, bit 1 falling: only state 1, dirty and resting, is searched and moved).
RUN_ROWS = 3
BEST_ROWS = 5


def pack_rows(src, shift, bits, y0, y1):
    """bits[y + 1, j] = bit i set where (src[y, 32 j + i] >> shift) & 1, rows y0..y1-1 of a
    uint8 (H, W) array whose values are < 2 << shift (levels 0..8 with shift 3: full cells).

    Eight bytes are read as one word and their bit 0s gathered by shifts and masks.  (A
    multiply that gathers them into the top byte was tried first: it overflows int64, and the
    compiled code then lost bits -- numba's signed multiply may not wrap -- while the plain
    Python twin was right; the shifts never leave 0..2**57.)"""
    W = src.shape[1]
    nwords = W >> 3
    nfull = W >> 5
    nw = bits.shape[1]
    for y in range(y0, y1):
        s64 = src[y, : nwords * 8].view(np.int64)
        for j in range(nfull):
            b = 0
            for q in range(4):
                v = (s64[4 * j + q] >> shift) & LOW_BITS  # bit 0 of each byte, gathered:
                v = (v | (v >> 7)) & 0x0003000300030003
                v = (v | (v >> 14)) & 0x0000000F0000000F
                b |= ((v | (v >> 28)) & 0xFF) << (8 * q)
            bits[y + 1, j] = b
        if nfull < nw:
            b = 0
            for x in range(32 * nfull, W):
                b |= ((int(src[y, x]) >> shift) & 1) << (x - 32 * nfull)
            bits[y + 1, nfull] = b


def pressure_pass(opn, obits, water, flags, segstate, runs, best, plog, pmark, units, seg_seen):
    """One pressure pass, in place.  Returns the number of logged (written) cells, or -1 when
    ``runs`` is too small (nothing has been written then: grow it and call again).

    opn: uint8 (H, W), 1 where the cell is open (``open_mask``).
    obits: int64 (H + 2, (W + 31) // 32), the same as bit rows (``open_bits``: a caller that
    runs many passes on the same rock makes them once), or any smaller array: the pass then
    makes the rows it reads itself.
    runs: int64 (RUN_ROWS, cap); best: int64 (BEST_ROWS, cap); plog: int64 (5, >= 2 cap):
    rows y, x, old water, old flags, post-pass (water | flags << 8) of each written cell.
    pmark: uint8 (H, W) all zero (cells logged this pass; cleared by ``changed_correction``).
    seg_seen: int64 (H, nseg): each (row, segment) write counter when the previous pass read
    it (-1: no previous pass); updated here.
    """
    H = water.shape[0]
    W = water.shape[1]
    cap = runs.shape[1]
    nw = (W + 31) >> 5
    rx0 = runs[0]
    rx1 = runs[1]
    parent = runs[2]
    bs = best[0]
    bsp = best[1]
    bt = best[2]
    btp = best[3]
    state = best[4]
    wcount = segstate[1]
    rcnt = segstate[5]
    nseg = wcount.shape[1]
    # -- 0. Bit rows, 32 cells a word: fb[y + 1] the full cells of row y (rows 0 and H + 1 stay
    # empty, so rows -1 and H read as "no full cell"), ob[y + 1] the open cells of row y, made
    # only where row y - 1 holds a full cell (the only rows the falling test reads).  Every
    # later test on full or open cells is a word operation on these (the previous version read
    # the byte arrays eight cells a word around every run, twice).
    fb = np.empty((H + 2, nw), np.int64)
    ob_given = obits.shape[0] == H + 2 and obits.shape[1] == nw
    ob = obits if ob_given else np.empty((H + 2, nw), np.int64)
    for j in range(nw):
        fb[0, j] = 0
        fb[H + 1, j] = 0
        if not ob_given:
            ob[H + 1, j] = 0
    pack_rows(water, 3, fb, 0, H)
    # nzm[y, q] bit i: word 32 q + i of row y holds a full cell (step 1 visits only those).
    nmw = (nw + 31) >> 5
    nzm = np.empty((H, nmw), np.int64)
    rowany = np.empty(H + 1, np.uint8)
    for y in range(H):
        acc = 0
        for q in range(nmw):
            m = 0
            for j in range(32 * q, min(32 * q + 32, nw)):
                m |= (1 if fb[y + 1, j] != 0 else 0) << (j - 32 * q)
            nzm[y, q] = m
            acc |= m
        rowany[y] = 1 if acc != 0 else 0
    for y in range(1, H):
        if rowany[y - 1] != 0 and not ob_given:
            pack_rows(opn, 0, ob, y, y + 1)
    # Dirty segments as bit rows too, 32 segments a word: dm[y + 1] bit g where (row y,
    # segment g) was written since the previous pass (rows 0 and H + 1 stay clean); seg_seen
    # takes the counters now (a pass that cannot finish, -1, forgets them all instead).
    nsw = (nseg + 31) >> 5
    dm = np.empty((H + 2, nsw), np.int64)
    for q in range(nsw):
        dm[0, q] = 0
        dm[H + 1, q] = 0
    for y in range(H):
        for q in range(nsw):
            m = 0
            for g in range(32 * q, min(32 * q + 32, nseg)):
                c = wcount[y, g]
                m |= (1 if c != seg_seen[y, g] else 0) << (g - 32 * q)
                seg_seen[y, g] = c
            dm[y + 1, q] = m
    dg = np.empty(nsw, np.int64)
    # -- 1. One sweep over the rows, top-down.  A row's runs of full cells come from its bit
    # row (starts: a full bit with no full bit on its left, ends likewise on the right).  Each
    # run right away gets its state: *dirty* when a cell it reads (its own row and the rows
    # above and below, one cell wider) lies in a (row, segment) written since the previous pass
    # (``dg``: the segment bits of its three rows), *falling* when an open cell under it is
    # not full -- and is joined to the runs of the row above it overlaps (both rows' runs are
    # in x order).  A body none of whose runs is dirty is the very same body around the very
    # same cells, so the previous pass's verdict stands -- and that was "no move" (a move writes
    # inside those segments).  A body with a falling run is left to the ordinary rules.
    nr = 0
    prev_lo = 0
    prev_hi = 0
    rowstart = np.empty(H + 1, np.int64)
    for y in range(H):
        cur_lo = nr
        rowstart[y] = nr
        if rowany[y] == 0:
            prev_lo = nr
            prev_hi = nr
            continue
        for q in range(nsw):  # the segments written in rows y - 1, y, y + 1
            dg[q] = dm[y, q] | dm[y + 1, q] | dm[y + 2, q]
        a = prev_lo  # the first run of the row above that may still overlap
        start = -1
        # Only the row's words holding a full cell are visited (``nzm``: no branch on each
        # empty word; a run's left neighbour bit is read from the word before).
        for q in range(nmw):
            jm = nzm[y, q]
            while jm != 0:
                j = 32 * q + trailing_zeros(jm)
                jm &= jm - 1
                f = fb[y + 1, j]
                top = (fb[y + 1, j - 1] >> 31) & 1 if j > 0 else 0
                nxt = fb[y + 1, j + 1] & 1 if j + 1 < nw else 0
                st = f & ~((f << 1) | top) & M32
                en = f & ~((f >> 1) | (nxt << 31)) & M32
                while True:
                    if start < 0:
                        if st == 0:
                            break
                        start = 32 * j + trailing_zeros(st)
                        st &= st - 1
                        continue
                    if en == 0:
                        break
                    x1 = 32 * j + trailing_zeros(en)
                    en &= en - 1
                    x0 = start
                    start = -1
                    k0 = x0 >> 5
                    if k0 == j:  # (the common case: the run lies in this word)
                        rm = ((1 << (x1 - x0 + 1)) - 1) << (x0 - 32 * j)
                        fbelow = fb[y + 2, j]
                        fall = rm & ob[y + 2, j] & ~fbelow
                        up = rm & fb[y, j]
                        near = up | (rm & fbelow)
                    else:
                        fall = 0
                        near = 0
                        up = 0
                        for k in range(k0, j + 1):
                            lo = x0 - 32 * k if x0 > 32 * k else 0
                            hi = x1 - 32 * k if x1 < 32 * k + 31 else 31
                            rm = ((1 << (hi - lo + 1)) - 1) << lo
                            fbelow = fb[y + 2, k]
                            fall |= rm & ob[y + 2, k] & ~fbelow
                            up |= rm & fb[y, k]
                            near |= rm & (fb[y, k] | fbelow)
                    if nr >= cap:
                        for yy in range(H):
                            for g in range(nseg):
                                seg_seen[yy, g] = -1
                        return -1
                    g0 = (x0 - 1 if x0 > 0 else 0) >> SEG_SHIFT
                    g1 = (x1 + 1 if x1 + 1 < W else W - 1) >> SEG_SHIFT
                    if g0 >> 5 == g1 >> 5:
                        d = (dg[g0 >> 5] >> (g0 & 31)) & ((2 << (g1 - g0)) - 1)
                    else:
                        d = 0
                        for g in range(g0, g1 + 1):
                            d |= (dg[g >> 5] >> (g & 31)) & 1
                    rx0[nr] = x0
                    rx1[nr] = x1
                    parent[nr] = nr
                    state[nr] = 2 if fall != 0 else (1 if d != 0 else 0)
                    # Union with the overlapping runs of the row above (lower index = root).
                    if up != 0:
                        while rx1[a] < x0:  # (a full cell above is in a kept run: one overlaps)
                            a += 1
                    b = a
                    while up != 0 and b < prev_hi and rx0[b] <= x1:
                        ra = b
                        while parent[ra] != ra:
                            parent[ra] = parent[parent[ra]]
                            ra = parent[ra]
                        rb = nr
                        while parent[rb] != rb:
                            parent[rb] = parent[parent[rb]]
                            rb = parent[rb]
                        if ra < rb:
                            parent[rb] = ra
                        elif rb < ra:
                            parent[ra] = rb
                        b += 1
                    # A falling run alone (no full cell above or below: its row's run is a body of
                    # its own that cannot move) is not kept: its slot is reused.
                    nr += 0 if (fall != 0 and near == 0) else 1
        prev_lo = cur_lo
        prev_hi = nr
    rowstart[H] = nr
    if nr == 0:
        return 0
    # -- 2. Roots (a parent always has a lower index, so one hop after the earlier runs are
    # resolved; the root of a body is its first run) and each body's state: dirty if any run
    # is, falling if any run is.
    for r in range(nr):
        root = parent[parent[r]]
        parent[r] = root
        state[root] |= state[r]
    # -- 3. Each resting dirty body's sources and targets, row by row (first in scan order
    # wins ties: rows top-down, runs in x order, for each run the cells above it in x order,
    # then its left and its right neighbour).  The cells above a run that are not full come
    # from the bit row above; only they are read.  The roots met (each at its own first run,
    # so in index order) are listed for the moves.
    roots = np.empty(nr, np.int64)
    nroots = 0
    for y in range(H):
        r_lo = rowstart[y]
        r_hi = rowstart[y + 1]
        r_need = r_lo  # the row's first run of a body to search (if any)
        while r_need < r_hi and state[parent[r_need]] != 1:
            r_need += 1
        if r_need == r_hi:
            continue
        ya = y - 1 if y > 0 else 0
        wa = water[ya]
        oa = opn[ya]
        base = CAP * (H - 1 - y)
        for r in range(r_need, r_hi):
            root = parent[r]
            if state[root] != 1:
                continue
            if root == r:
                bs[r] = -1
                bt[r] = NO_TARGET
                roots[nroots] = r  # the bodies to move, in root order (rows top-down)
                nroots += 1
            x0 = rx0[r]
            x1 = rx1[r]
            s_best = bs[root]
            s_pos = bsp[root]
            t_best = bt[root]
            t_pos = btp[root]
            if y == 0:
                if base + CAP > s_best:
                    s_best = base + CAP
                    s_pos = x0  # (row 0: y << 32 | x is x)
            else:
                for k in range(x0 >> 5, (x1 >> 5) + 1):
                    lo = x0 - 32 * k if x0 > 32 * k else 0
                    hi = x1 - 32 * k if x1 < 32 * k + 31 else 31
                    cand = (((1 << (hi - lo + 1)) - 1) << lo) & ~fb[y, k]
                    while cand != 0:  # cells above the run that are not full, x increasing
                        xa = 32 * k + trailing_zeros(cand)
                        cand &= cand - 1
                        lv = int(wa[xa])
                        if lv == 0:
                            # A full cell under rock, the border or an empty cell: a source;
                            # an empty open cell above is a target.
                            if base + CAP > s_best:
                                s_best = base + CAP
                                s_pos = (y << 32) | xa
                            if base + CAP < t_best and oa[xa] != 0:
                                t_best = base + CAP
                                t_pos = ((y - 1) << 32) | xa
                        else:
                            sv = base + CAP + lv
                            if sv > s_best:
                                s_best = sv
                                s_pos = ((y - 1) << 32) | xa
                            if sv < t_best:
                                t_best = sv
                                t_pos = ((y - 1) << 32) | xa
            if x0 > 0 and opn[y, x0 - 1] != 0 and base + int(water[y, x0 - 1]) < t_best:
                t_best = base + int(water[y, x0 - 1])
                t_pos = (y << 32) | (x0 - 1)
            if x1 + 1 < W and opn[y, x1 + 1] != 0 and base + int(water[y, x1 + 1]) < t_best:
                t_best = base + int(water[y, x1 + 1])
                t_pos = (y << 32) | (x1 + 1)
            bs[root] = s_best
            bsp[root] = s_pos
            bt[root] = t_best
            btp[root] = t_pos
    # -- 4. One move per resting dirty body, in root order, its amount re-read from the current
    # levels (a cell may belong to two bodies' candidates), so every unit lands strictly lower
    # than it left.
    nlog = 0
    for q in range(nroots):
        r = roots[q]
        if bs[r] - bt[r] < 2:
            continue
        sy = bsp[r] >> 32  # (positions are y << 32 | x: no division)
        sx = bsp[r] & M32
        ty = btp[r] >> 32
        tx = btp[r] & M32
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
            flags[sy, sx] = 0
        water[ty, tx] = lt + m
    for i in range(nlog):
        plog[4, i] = int(water[plog[0, i], plog[1, i]]) | (int(flags[plog[0, i], plog[1, i]]) << 8)
    return nlog


def open_bits(opn, obits):
    """obits (H + 2, (W + 31) // 32) int64: the open mask ``opn`` as bit rows (row y at y + 1;
    rows 0 and H + 1 empty), what ``pressure_pass`` reads."""
    H = opn.shape[0]
    for j in range(obits.shape[1]):
        obits[0, j] = 0
        obits[H + 1, j] = 0
    pack_rows(opn, 0, obits, 0, H)


def kept_open_bits(pvalid, H, W):
    """The open mask's bit rows (``open_bits``' layout) kept in ``pvalid[2:]`` (int64 words
    after the two validity flags of ``water.pressure_state``; valid when pvalid[1] is 1), or a
    (1, 1) array when ``pvalid`` has no room for them (``pressure_pass`` then makes the rows it
    reads).  Kept, the tick pipeline's one-tick passes do not pack the mask again each tick."""
    nw = (W + 31) >> 5
    n = (H + 2) * nw
    if pvalid.shape[0] >= 2 + n:
        return pvalid[2 : 2 + n].reshape((H + 2, nw))
    return np.empty((1, 1), np.int64)


kept_open_bits_jit = kernel(kept_open_bits)
pack_rows_jit = kernel(pack_rows)
open_bits_jit = kernel(rebind(open_bits, "open_bits_jit", pack_rows=pack_rows_jit))
pressure_pass_jit = kernel(rebind(pressure_pass, "pressure_pass_jit", pack_rows=pack_rows_jit))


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
        acc = 0
        for k in range(nwords):  # (no exit inside the row: the loop vectorizes)
            acc |= a64[k] ^ b64[k]
        if acc != 0:
            return False
        for x in range(nwords * 8, W):
            if a[y, x] != b[y, x]:
                return False
    return True


same_bytes_jit = kernel(same_bytes)


def copy_bytes(dst, src):
    """dst[y, x] = src[y, x] for two uint8 (H, W) arrays.  (numba 0.68 compiles the slice
    assignment ``dst[:, :] = src`` into an element-by-element copy ~15x slower than this
    loop: 0.39 against 0.027 ms for 1024x512 here.)  The plain-Python twin is numpy's copy."""
    for y in range(src.shape[0]):
        for x in range(src.shape[1]):
            dst[y, x] = src[y, x]


copy_bytes_jit = kernel(copy_bytes)


def copy_bytes_py(dst, src):
    """``copy_bytes`` for the python engine."""
    dst[:, :] = src


def open_mask(mat, solid, opn):
    """opn[y, x] = 1 where the cell's material lets liquid in.  Eight cells are read as one
    word: eight cells of one material (rock, air: most of a cave) take one look-up."""
    H = mat.shape[0]
    W = mat.shape[1]
    nwords = W >> 3
    for y in range(H):
        m64 = mat[y, : nwords * 8].view(np.int64)
        o64 = opn[y, : nwords * 8].view(np.int64)
        for k in range(nwords):
            v = m64[k]
            if (v >> 8) & LOW7 == v & LOW7:  # every byte equals the next one
                o64[k] = LOW_BITS if solid[v & 0xFF] == 0 else 0
            else:
                for x in range(8 * k, 8 * k + 8):
                    opn[y, x] = 1 if solid[mat[y, x]] == 0 else 0
        for x in range(nwords * 8, W):
            opn[y, x] = 1 if solid[mat[y, x]] == 0 else 0


open_mask_jit = kernel(open_mask)


def open_mask_and_bits(mat, solid):
    """(open mask, its bit rows) of a world's rock: what a pass that keeps nothing between
    calls reads (the bottom-up pass of a threaded call, the A/B and reference tests)."""
    h, w = mat.shape
    opn = np.empty((h, w), np.uint8)
    open_mask_jit(mat, solid, opn)
    ob = np.empty((h + 2, (w + 31) >> 5), np.int64)
    open_bits_jit(opn, ob)
    return opn, ob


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
        nobits = np.empty((1, 1), np.int64)  # (the pass makes the open bits it reads)
        nlog = pressure_pass(opn, nobits, water, flags, segstate, runs, best, plog, pmark, UNITS,
                             seg_seen)
        cap *= 2
    return nlog, plog


pass_fresh_jit = kernel(rebind(pass_fresh, "pass_fresh_jit", pressure_pass=pressure_pass_jit))
