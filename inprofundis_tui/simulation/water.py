"""The water automaton (SPEC section 5): one readable source for both engines.

``water_tick`` is plain Python written in the subset numba compiles.  ``simulation.engine``
compiles it with ``jitconfig.kernel`` for ``--engine numba`` and calls its ``.py_func`` for
``--engine python``, so the two engines cannot drift apart.  Integer arithmetic only; values are
read with ``int(...)`` so numpy scalar types never change the arithmetic between the engines.

The rule is written inline in the loop on purpose: in numba 0.68 a per-cell helper that takes
arrays ran 8-10x slower than the same code inline (reference counting of array arguments);
helpers that take only scalars (the hash) cost nothing; a helper called once a row
(``count_row``) costs nothing either.  Measured again here: moving the seven "log the first
write" blocks of an earlier version into one helper compiled with ``inline="always"`` made the
whole tick 3x slower (1.2 -> 3.6 ms on the 1024x512 cave).

Written for the machine code numba makes of it (measured with ``valgrind --tool=callgrind
--branch-sim=yes`` on the wet 4-5 cave, ``bench.scenes.wet_cave``: instructions and
mispredicted branches per tick, each change bit-identical): the hot loop reads flat views of
the grid (fewer arrays whose pointers and sizes spill out of registers), indices masked with
``IDX`` (no negative-index wraparound code), selects instead of branches where a condition is
unpredictable (through table masks where x86's cmov converter would make branches again), one
loop over a segment's set bits, whole-row copies for the changed count, no views a row.
Tried and dropped, measured in-process against the kept code: falling whole words of cells at
a segment's start (exact, but its mask loops cost more than the per-cell falls: 18% slower on
the wet cave); one 2-D word view for the tick instead of row views (2-5% slower).

22 Dec, the segment's overhead (``tests/ab_water.py``: this kernel against another revision's,
in one process on the same states, every array compared, 1024x512, the bench's 47 ticks,
kernel only; ratios of medians, old/new): the segment's cell mask is taken once, before the
sleep tests (their "no water at all" test was a second pass over the words), its bits packed
with three shifts instead of a multiply by GATHER (LLVM vectorizes that loop, and AVX2 has no
64-bit multiply: it was emulated with three); one word view of the grid serves every row when
W is a multiple of 8 (four row views a row otherwise); the sleep planes are read through one
flat view with masked indices; a fall counts its writes once.  Wet 4-5 cave level 1.66 -> 1.54
ms (1.08x; the pressure rules' scan 1.08x), flood 1.04x, water-only cave 1.09x.  Where the wet
cave's time goes (perf sampling and ``valgrind --tool=callgrind --branch-sim=yes`` on its first
ticks, plus inexact knock-outs timed with ``ab_water.py --no-check``): ~12M instructions and
~59k mispredicted branches (callgrind's model) a tick; with the per-cell rule cut out the tick
still took 0.58 of 1.66 ms (rows, ~8000 awake segments of ~9 wet cells each, the bit loop);
the fall test ~0.42 ms; step 3 ~0.62 ms, of which the plateau scan ~0.24 ms (6.2k scans a tick,
1.75 steps each).  The worst mispredicted branches: fall or not (~20% in callgrind's model),
the segment loop's exit (once a segment), step 3's three-way dispatch (nothing 38%, one side
36%, plateau 20% of its visits).  Also tried and dropped that day (exact unless said; the hot
loop is sensitive to any change of its register allocation, so small gains are within the
+-3% the same code shows between runs): a fast path for cells falling whole into an empty open
cell, from a mask built per segment (its loop over candidates mispredicted more than it saved:
0.87x); a skip of pool cells (full, over full, between full cells; the neighbour behind re-read
at its turn: 0.96x); the "nothing moves" exit folded into the branch-free write-back (three
more stores a cell: 0.95x); the fall test from per-segment masks of the water and rock words,
so it needs no loads (0.99x wet, 1.03x flood, 0.96x water-only; on the kept code 0.97x,
0.99x, 0.93x); the material table as a 64-bit register mask instead of a load (0.97-1.02x);
the plateau scan with one branch a step (0.96x); the right-to-left scan over a bit-reversed
mask, one bit count a cell (1.00x); ``llvm.expect`` hints on the rare branches (0.98x).
``inprofundis bench --quick --only engine``, run back to back with main's (22 Dec 10:41),
1024x512: wet 4-5 cave level 1.689 -> 1.542 ms (3.10e8 -> 3.40e8 cell-updates/s), pressure
2.320 -> 2.151 ms (2.26e8 -> 2.44e8); flood level 2.072 -> 1.979 ms; water-only cave level
1.003 -> 0.908 ms.

Visit order: rows from the bottom up; within a row, left-to-right or right-to-left, alternating
with (row + tick) parity.  ``mark`` holds a per-call row stamp: a cell whose stamp equals the
current row's is *nocalc* -- it received water during this tick and is not processed again.
Only the row being processed can hold nocalc cells that are still to be visited (water moves down
into already-processed rows or sideways), so one row of marks is enough.

Rulesets (``rules`` argument):
- ``RULES_CLASSIC`` (0): the article's rules as written, with its two flaws.
- ``RULES_LEVEL`` (1, "level"): the same falling rules; sideways moves only go
  down a gradient of at least 2 units, plus a plateau transfer that levels 1-unit steps (and
  lets a lone unit step into a draining gap).
- ``RULES_PRESSURE`` (2, "pressure", the default): the level rules plus, before each tick's
  scan, one pressure pass (``simulation/pressure.py``) that levels every connected body of
  water, U-tubes and communicating vessels included.  Its termination argument extends the
  one below and is written in that module.

Why the level ruleset always comes to rest (written down so it stays true).  Every move but
one kind strictly decreases the pair (potential energy, sum of squared levels) in lexicographic
order: falling and pouring lower water by a row; a sideways unit from level v to a neighbour at
n <= v-2 changes the sum of squares by 2(n - v + 1) < 0; the plateau transfer moves one unit
from level v across a run of supported cells at v-1 to a hole at n <= v-2: again < 0.  The one
exception is a transfer into an *unsupported* cell at v-1 (sum of squares unchanged), and that
cell then holds water over an open, non-full cell, so its next tick is a fall (strict) unless a
strict move filled the cell below first.  No state can therefore repeat, and the pair is a
bounded integer: the world comes to rest.  At rest, along any row no supported neighbours differ
by 2 or more and no 1-unit step leads down across a plateau to a lower or draining cell, so each
connected surface is level to within one unit, also where it spans two rows (a lone unit beside
a gap over a partly filled cell steps into the gap and falls).

Returned value: the number of cells whose state (water or flags) differs after the tick from
before it -- exact: a row is copied before its first write in a tick and compared with the copy
once it can no longer change.
"""

from __future__ import annotations

import weakref

import numpy as np

from inprofundis_tui.core.hashjit import hash5, leading_zeros, trailing_zeros
from inprofundis_tui.core.jitconfig import kernel, rebind
from inprofundis_tui.simulation.pressure import BEST_ROWS, RUN_ROWS
from inprofundis_tui.simulation.pressure import EVERY as P_EVERY
from inprofundis_tui.simulation.pressure import UNITS as P_UNITS
from inprofundis_tui.simulation.pressure import changed_correction_jit as changed_correction
from inprofundis_tui.simulation.pressure import copy_bytes_jit as copy_bytes
from inprofundis_tui.simulation.pressure import kept_open_bits_jit as kept_open_bits
from inprofundis_tui.simulation.pressure import pressure_pass_jit as pressure_pass
from inprofundis_tui.simulation.pressure import open_bits_jit as open_bits
from inprofundis_tui.simulation.pressure import open_mask_jit as open_mask
from inprofundis_tui.simulation.pressure import pass_fresh_jit as pass_fresh
from inprofundis_tui.simulation.pressure import same_bytes_jit as same_bytes
from inprofundis_tui.simulation.pressure import total_writes_jit as total_writes

RULES_CLASSIC = 0
RULES_LEVEL = 1
RULES_PRESSURE = 2

RULESET_NAMES = {"classic": RULES_CLASSIC, "level": RULES_LEVEL, "pressure": RULES_PRESSURE}
DEFAULT_RULES = "pressure"
RULES = RULES_LEVEL  # replaced per specialisation by rebind (see the end of this module)

CAP = 8
HAS_DIR = 1
DIR_RIGHT = 2
PURPOSE_TIE = 1
SEG = 64  # cells per sleep segment (a multiple of 8, the word-skip width)
FULL8 = 0x0808080808080808  # eight full cells read as one word
LOW_BITS = 0x0101010101010101
#: Room below a cell, by (level below + 256 if that cell is solid): an open cell takes up to
#: CAP - level; a solid empty cell takes nothing (a cell holding water counts as open).  A
#: table read, not a branch: the fall / no-fall test was the loop's worst misprediction.
ROOM = np.array([max(CAP - b, 0) for b in range(256)] + [0]
                + [max(CAP - b, 0) for b in range(1, 256)], np.int64)
#: Masks for "new if c else old" written as old ^ ((old ^ new) & SEL[c]): as a select, LLVM
#: folded the load of old into a cmov, and x86's cmov converter turns every cmov with a memory
#: operand into a branch -- mispredicted here a third of the time.  A mask read from a table
#: is opaque to it.
SEL8 = np.array([0, 0xFF], np.int64)
SEL64 = np.array([0, -1], np.int64)
GATHER = 0x0102040810204080  # (w * GATHER) >> 56: bit 0 of each byte of w, packed into 8 bits
#: Indices are masked with IDX where numba would otherwise emit negative-index wraparound code
#: (no grid has 2**31 cells): a masked index is provably >= 0, so the check folds away.
IDX = 0x7FFFFFFF


def count_row(touch, s, wrow, frow):
    """Cells of a final row whose water or flags differ from the copy saved in slot ``s`` of
    the changed-count log (see ``water_tick``), eight cells a word: the XOR's non-zero bytes."""
    W = wrow.shape[0]
    nwords = W >> 3
    tail0 = nwords * 8
    w64 = wrow[:tail0].view(np.int64)
    f64 = frow[:tail0].view(np.int64)
    sav = touch[2 + s]
    tl = touch[4 + s]
    n = 0
    for k in range(nwords):
        d = int(sav[k] ^ w64[k]) | int(sav[nwords + k] ^ f64[k])
        t = d | (d >> 4)  # fold each byte onto its bit 0 (a sign fill stays in byte 7's top)
        t = t | (t >> 2)
        t = (t | (t >> 1)) & LOW_BITS
        t += t >> 32  # sum the eight bits into the low byte (no overflow)
        t += t >> 16
        t += t >> 8
        n += t & 0xFF
    for c in range(tail0, W):
        if tl[c - tail0] != wrow[c] or sav[2 * nwords + c - tail0] != frow[c]:
            n += 1
    return n


def water_tick(mat, water, flags, solid, seed, tick, mark, touch, tcnt, segstate, tc, y_lo=0,
               y_hi=-1):
    """Advance the water of one world by one tick, in place.  Returns the changed-cell count.

    mat, water, flags: uint8 (H, W).  solid: uint8 per material id (1 blocks liquid).
    mark: int64 (W,) scratch.  touch: int64 (8, W): the changed-count log (touch[0:2] zero at
    the start of a call: stamps; rows 6-7 unused).  tcnt: int64 (2,): unused since the log
    became row copies (kept so every caller's signature stays as it was).
    segstate: int64 (7, H + 1, nseg) sleep bookkeeping (see below); all zeros = all awake.
    mat, water, flags and segstate are read through flat views: C-contiguous, as allocated.
    tc: this tick's number within the current ``water_ticks`` call (1, 2, ...).
    y_lo, y_hi: run only rows y_hi-1 down to y_lo of the tick (a tick in pieces,
    ``simulation/partial.py``; -1: H).  The pieces of a tick are called in order, bottom band
    first, with the same arguments otherwise: everything the scan carries from row to row
    lives in ``mark``, ``touch`` and ``segstate`` or is a function of the row (the nocalc
    stamp is H - y), so any split equals the whole tick.  The count is the piece's share.
    """
    H = water.shape[0]
    W = water.shape[1]
    classic = RULES == RULES_CLASSIC  # a compile-time constant in each specialisation
    nwords = W >> 3
    tail0 = nwords * 8  # the first cell after the row's whole words
    nseg = (W + SEG - 1) // SEG
    changed = 0
    # -- Exact sleeping of settled segments (SEG cells of one row).
    # A cell's rule reads only its own row and the row below: its neighbours, the cell below,
    # and (level rules) the cells a plateau scan passes.  Each segment remembers whether its
    # last processing wrote anything, which segments it read ("reach", rows y and y+1), and the
    # sum of those segments' write counters afterwards.  A quiet segment whose reach has not
    # been written since would write nothing again -- whether a cell moves never depends on the
    # tick, only which way it goes -- so it is skipped, and the result stays bit-identical to a
    # full scan.  The bookkeeping is cleared at the start of every ``water_ticks`` call.
    # segstate's planes: quiet = segstate[0]; wcount = segstate[1] (writes to (row, segment);
    # row H is the implicit floor, never written); seen = segstate[2]; reach_lo, reach_hi =
    # segstate[3], segstate[4]; rcnt = segstate[5] ([r, 0]: writes to row r, a cheap first test
    # before the reach sums); seen_row = segstate[6].  They are read through one flat view
    # (masked indices: no wraparound code; a segment's bookkeeping reads a dozen of them):
    # plane p, row r, segment g at p * PL + r * nseg + g, i.e. quiet[y, g] is
    # ssf[(oy + g) & IDX] with oy = y * nseg, wcount[y, g] is ssf[(WC + oy + g) & IDX],
    # rcnt[y, 0] is ssf[(RC + oy) & IDX], and so on.
    ssf = segstate.reshape(segstate.shape[0] * segstate.shape[1] * segstate.shape[2])
    PL = (H + 1) * nseg
    WC = PL  # wcount
    SN = 2 * PL  # seen
    RL = 3 * PL  # reach_lo
    RH = 4 * PL  # reach_hi
    RC = 5 * PL  # rcnt
    SR = 6 * PL  # seen_row
    # -- Exact changed count: before the first write to a row in a tick, the row's water and
    # flags are saved; when the row is final it is compared with the copy, eight cells a word
    # (``count_row``).  Rows y (being processed) and y+1 (receiving falls) are the only live
    # ones, so two slots (r & 1) suffice.  A row is written only while an awake segment of it
    # or of the row above is processed, so it is saved when the first such segment starts.
    # touch[s, 0]: the stamp (unique per row and tick) of the row saved in slot s; touch[2+s]:
    # its water words [0, nwords), flags words [nwords, 2 nwords), then the tail cells' flags;
    # touch[4+s]: the tail cells' water.  (A log entry per first write to a cell, or a save per
    # segment, cost a fifth of a wet cave's tick; a whole row is a few vector copies.)
    wa = water.reshape(H * W)  # flat views: cell (y, x) is y * W + x
    fa = flags.reshape(H * W)
    ma = mat.reshape(H * W)
    if y_hi < 0:
        y_hi = H
    # Word views: when rows are whole words (W a multiple of 8) one view of the grid serves
    # every row (row y's word k is y * nwords + k); else four row views a row (each view costs
    # reference counting: 4 a row were ~3% of a wet cave's tick).
    flat = (W & 7) == 0
    wr64 = wa[:(H * W) & ~7].view(np.int64)
    fr64 = fa[:(H * W) & ~7].view(np.int64)
    wb64 = wr64
    fb64 = fr64
    if y_hi == H:  # the tick's first piece
        for i in range(W):
            mark[i] = 0
    stamp = H - y_hi  # row y's nocalc stamp is H - y
    for y in range(y_hi - 1, y_lo - 1, -1):
        stamp += 1
        has_below = y + 1 < H
        sy = y & 1
        sb = 1 - sy
        ry = tc * (H + 1) + y + 1
        rb = ry + 1
        oy = (y * nseg) & IDX  # row y's segments in each plane of ssf; row y+1's
        oyb = (oy + nseg) & IDX
        # A row whose segments all pass the first sleep test below is skipped before any row
        # view is made (making views costs; a world at rest is all such rows).
        rowsum = ssf[(RC + oy) & IDX] + ssf[(RC + oyb) & IDX]
        asleep = True
        for g in range(nseg):
            if ssf[(oy + g) & IDX] != 1 or ssf[(SR + oy + g) & IDX] != rowsum:
                asleep = False
                break
        if asleep:
            if has_below and touch[sb, 0] == rb:  # row y+1 is final: count what changed there
                changed += count_row(touch, sb, water[y + 1], flags[y + 1])
            continue
        yb = y + 1 if has_below else y  # word views below alias row y on the last row,
        r0 = (y * W) & IDX  # where has_below guards every use.  Row y and the row below in the
        rb0 = (r0 + W) & IDX  # flat views (fewer arrays in the hot loop: each array's pointer
        # and size spill out of registers); no view is made a row when W is a multiple of 8,
        # four word views a row otherwise (each view costs reference counting: fifteen views a
        # row were 7% of a wet cave's tick).
        ro = (y * nwords) & IDX  # row y's first word in the word views, row y+1's
        rbo = (yb * nwords) & IDX
        if not flat:
            wr64 = water[y, :tail0].view(np.int64)  # int64: levels <= 8 keep words >= 0
            wb64 = water[yb, :tail0].view(np.int64)
            fr64 = flags[y, :tail0].view(np.int64)
            fb64 = flags[yb, :tail0].view(np.int64)
            ro = 0
            rbo = 0
        rtl = ((y + tick) & 1) == 1
        for si in range(nseg):
            g = nseg - 1 - si if rtl else si
            gx0 = g * SEG
            gx1 = gx0 + SEG if gx0 + SEG < W else W
            # Asleep, first test: nothing at all was written in rows y, y+1 since it was quiet.
            q = ssf[(oy + g) & IDX] == 1
            if q and ssf[(RC + oy) & IDX] + ssf[(RC + oyb) & IDX] == ssf[(SR + oy + g) & IDX]:
                continue
            # Cells to visit: those holding water now, one bit each (bit c: cell gx0 + c), in
            # scan order.  That is exactly the cells the full scan would process: a cell's water
            # changes before its turn only by receiving some, which marks it nocalc (and water
            # from a segment scanned earlier arrived before this mask was taken).  One loop over
            # the segment's bits: a loop per 8-cell word mispredicted its exit (and its "empty
            # word?" test) once a word.  cand: the bit, in scan order first, of each whole word
            # all full over a full row below (the word skip below).  Taken before the sleep
            # tests below, which need only its "no water at all" (one pass over the words).
            vm = 0
            cand = 0
            k0 = gx0 >> 3
            for k in range(k0, (gx1 if gx1 < tail0 else tail0) >> 3):
                wv = int(wr64[(ro + k) & IDX])
                # One bit per cell holding water: levels are <= 8, so bits 0-3 of a byte fold
                # into its bit 0 without touching other bytes; three shifts pack the 8 bits
                # into the low byte (not a multiply by GATHER: LLVM vectorizes this loop, and
                # AVX2 has no 64-bit multiply -- it was emulated with three).
                nzw = wv | (wv >> 1)
                nzw = (nzw | (nzw >> 2)) & LOW_BITS
                sh = 8 * (k - k0)
                nzw |= nzw >> 7
                nzw |= nzw >> 14
                nzw |= nzw >> 28
                vm |= (nzw & 0xFF) << sh
                full = (wv == FULL8) & (wb64[(rbo + k) & IDX] == FULL8)  # (last row: row y)
                cand |= int(full) << (sh + (7 if rtl else 0))
            for c in range(gx0 if gx0 > tail0 else tail0, gx1):
                if wa[r0 + c] != 0:
                    vm |= 1 << (c - gx0)
            if vm == 0 and gx1 - gx0 == SEG:
                # A segment holding no water writes nothing: skip it before the reach sums.
                if not q:
                    # Quiet from now on, reading only itself: water arriving is a write
                    # to this segment, which the reach sum sees.
                    ssf[(oy + g) & IDX] = 1
                    ssf[(RL + oy + g) & IDX] = g
                    ssf[(RH + oy + g) & IDX] = g
                    ssf[(SN + oy + g) & IDX] = ssf[(WC + oy + g) & IDX] + ssf[(WC + oyb + g) & IDX]
                    ssf[(SR + oy + g) & IDX] = ssf[(RC + oy) & IDX] + ssf[(RC + oyb) & IDX]
                continue
            if q:
                tot = 0
                for k in range(ssf[(RL + oy + g) & IDX], ssf[(RH + oy + g) & IDX] + 1):
                    tot += ssf[(WC + oy + k) & IDX] + ssf[(WC + oyb + k) & IDX]
                if tot == ssf[(SN + oy + g) & IDX]:
                    continue  # asleep: nothing this segment reads was written since
            writes = 0
            lo_g = g - 1 if g > 0 else 0  # every cell reads its left and right neighbours
            hi_g = g + 1 if g + 1 < nseg else g
            # The segment is awake: its row and the row below may be written from now on.
            if touch[sy, 0] != ry:
                touch[sy, 0] = ry
                for k in range(nwords):
                    touch[2 + sy, k] = wr64[(ro + k) & IDX]
                    touch[2 + sy, nwords + k] = fr64[(ro + k) & IDX]
                for c in range(tail0, W):
                    touch[4 + sy, c - tail0] = wa[r0 + c]
                    touch[2 + sy, 2 * nwords + c - tail0] = fa[r0 + c]
            if has_below and touch[sb, 0] != rb:
                touch[sb, 0] = rb
                for k in range(nwords):
                    touch[2 + sb, k] = wb64[(rbo + k) & IDX]
                    touch[2 + sb, nwords + k] = fb64[(rbo + k) & IDX]
                for c in range(tail0, W):
                    touch[4 + sb, c - tail0] = wa[rb0 + c]
                    touch[2 + sb, 2 * nwords + c - tail0] = fa[rb0 + c]
            wy = 0  # writes to (y, g) and (y + 1, g): added to the counters once, at the end
            nfall = 0  # falls: a write to (y, g) and to (y + 1, g) each
            while vm != 0:
                # The next cell in scan order: the highest set bit right to left, else the
                # lowest (both counts are computed: a select, not a branch, picks one).
                hi_bit = 63 - leading_zeros(vm)
                lo_bit = trailing_zeros(vm)
                bpos = hi_bit if rtl else lo_bit
                vm ^= 1 << bpos
                x = (gx0 + bpos) & IDX
                if (cand >> bpos) & 1 != 0:
                    # Word skip: the scan reaches a word that was all full over a full row
                    # below; if its outside neighbours are full or solid now, none of its cells
                    # can move (they would do nothing: pure speed, and their reads lie inside
                    # the reach).  Skip the whole word.
                    wx0 = gx0 + (bpos & ~7)
                    xl = wx0 - 1
                    xr = wx0 + 8
                    okl = xl < 0 or solid[ma[r0 + xl]] != 0 or wa[r0 + xl] == CAP
                    okr = xr >= W or solid[ma[r0 + xr]] != 0 or wa[r0 + xr] == CAP
                    if okl and okr:
                        vm &= ~(0xFF << (bpos & ~7))
                        continue
                v = int(wa[r0 + x])
                if v == 0:
                    continue
                if mark[x] == stamp:
                    # nocalc: received water this tick.  The segment cannot count as quiet: this
                    # cell was not evaluated, so it must be visited next tick.
                    writes += 1
                    continue
                f = int(fa[r0 + x])

                # -- steps 1 and 2: fall whole into an empty cell below, or pour what fits.
                # The room below is read without branches (a cell holding water is open,
                # so the material decides only for an empty one): one test, "moves down".
                if has_below:
                    b = int(wa[rb0 + x])
                    sbl = int(solid[ma[rb0 + x]] != 0)
                    room = int(ROOM[(b + (sbl << 8)) & 511])
                    dm = v - room
                    m = room + (dm & (dm >> 63))  # min(v, room), branch-free
                    if m > 0:
                        nfall += 1
                        wa[rb0 + x] = b + m
                        # A falling body keeps its flow direction (an empty cell below takes the
                        # flags), written through a table mask (see SEL8).
                        ofb = int(fa[rb0 + x])
                        fa[rb0 + x] = ofb ^ ((ofb ^ f) & int(SEL8[(b == 0) & 1]))
                        v -= m
                        wa[r0 + x] = v
                        if v == 0:
                            fa[r0 + x] = 0  # an empty cell carries no flags
                            continue

                # -- step 3: below is solid or full: look left and right (open cells only).
                # 99: blocked (solid or the border); read without branches.
                xl = (x - 1 if x > 0 else x) & IDX
                xr = (x + 1 if x + 1 < W else x) & IDX
                lv = int(wa[r0 + xl])
                rv = int(wa[r0 + xr])
                lblk = (xl == x) | ((lv == 0) & (solid[ma[r0 + xl]] != 0))
                rblk = (xr == x) | ((rv == 0) & (solid[ma[r0 + xr]] != 0))
                lv = 99 if lblk else lv
                rv = 99 if rblk else rv
                # Threshold for a side to take one more unit: classic takes any lower side
                # (rounded halves, hence restless single units); level needs a 2-unit gradient.
                need = 1 if classic else 2
                dl = v - lv
                dr = v - rv
                dmin = dl if dl < dr else dr  # one comparison each for "both sides lower" and
                dmax = dl if dl > dr else dr  # "a plateau beside": x86 splits a && b in two
                gl = 0                        # branches, each mispredicted
                gr = 0
                if dmin >= need:
                    # Both sides lower: give one unit at a time to the lower side that can take
                    # it (ties: the flow flag, else the hash), so "spread to make the three
                    # levels as equal as they can" and "move half the difference, rounded" are
                    # the same loop.
                    pref_known = False
                    pref_right = False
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
                                        pref_right = (
                                            hash5(seed, tick, x, y, PURPOSE_TIE) & 1
                                        ) == 1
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
                else:
                    if not classic and dmax == 1:  # neither side lower, one at v - 1
                        # -- level only: plateau transfer (module doc).  Scan each side over a
                        # run of supported cells at level v-1 for a "hole": a cell at level
                        # <= v-2, or an unsupported cell at <= v-1 (its water drains away, so
                        # a lone unit beside a gap steps into it and falls).  The scan stops at
                        # rock, at a higher cell, and at a cell that received water this tick
                        # (no unit passes over one: nothing is carried along the scan).
                        hl = -1
                        hr = -1
                        for d in (-1, 1):
                            if (rv if d == 1 else lv) != v - 1:
                                continue
                            hole = -1
                            k = x + d
                            while 0 <= k < W:
                                wk = int(wa[r0 + k])
                                if wk == 0 and solid[ma[r0 + k]] != 0:
                                    break
                                if wk <= v - 2:
                                    hole = k
                                    break
                                if wk != v - 1:
                                    break
                                if mark[k] == stamp:
                                    writes += 1  # decided on this tick's marks: stay awake
                                    break
                                if has_below and wa[rb0 + k] < CAP and solid[ma[rb0 + k]] == 0:
                                    hole = k  # unsupported: drains
                                    break
                                k += d
                            # The scan read up to k: widen the segment's reach to it.
                            kg = (k if 0 <= k < W else k - d) // SEG
                            if d == 1:
                                hr = hole
                                if kg > hi_g:
                                    hi_g = kg
                            else:
                                hl = hole
                                if kg < lo_g:
                                    lo_g = kg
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
                        wy += 1
                        hg = h // SEG
                        if hg == g:
                            wy += 1
                        else:  # a write into another segment of this row
                            ssf[(WC + oy + hg) & IDX] += 1
                            ssf[(RC + oy) & IDX] += 1
                        wa[r0 + x] = v - 1
                        fa[r0 + x] = dflag if v > 1 else 0  # a giver left empty carries no flags
                        wa[r0 + h] = wa[r0 + h] + 1
                        fa[r0 + h] = dflag
                        mark[h] = stamp
                        continue

                    if dmax < need:
                        continue  # neither side lower (and no plateau): nothing moves
                    # One side lower: the loop above has a closed form (fewer unpredictable
                    # branches): each unit narrows the gap by 2, so classic moves ceil(d/2) and
                    # level moves floor(d/2) units.
                    gl = (dl + 2 - need) // 2 if dl >= need else 0
                    gr = (dr + 2 - need) // 2 if dr >= need else 0
                    lv += gl
                    rv += gr
                    v -= gl + gr
                # Write back without branches: a side that takes nothing is rewritten with its
                # own value (xl, xr are x itself at the border), the cell's flag is kept unless
                # exactly one side took (a fork keeps the cell's own flag), an emptied cell has
                # none.
                tl = int(gl > 0)
                tr = int(gr > 0)
                moved = tl | tr
                wy += moved
                wa[r0 + x] = v
                nf = f
                nf = HAS_DIR if tl > tr else nf
                nf = HAS_DIR | DIR_RIGHT if tr > tl else nf
                nf = 0 if v == 0 else nf
                fa[r0 + x] = nf
                wa[r0 + xl] = wa[r0 + xl] + gl
                ofl = int(fa[r0 + xl])
                fa[r0 + xl] = ofl ^ ((ofl ^ HAS_DIR) & int(SEL8[tl]))
                oml = mark[xl]
                mark[xl] = oml ^ ((oml ^ stamp) & SEL64[tl])
                ssf[(WC + oy + xl // SEG) & IDX] += tl
                wa[r0 + xr] = wa[r0 + xr] + gr
                ofr = int(fa[r0 + xr])
                fa[r0 + xr] = ofr ^ ((ofr ^ (HAS_DIR | DIR_RIGHT)) & int(SEL8[tr]))
                omr = mark[xr]
                mark[xr] = omr ^ ((omr ^ stamp) & SEL64[tr])
                ssf[(WC + oy + xr // SEG) & IDX] += tr
                ssf[(RC + oy) & IDX] += tl + tr

            # Segment done: its writes into its own cells counted; remember what it read and
            # whether it wrote.
            wy += nfall
            wyb = nfall
            writes += wy  # every write to the row counts in wy (writes: the visits that stay)
            if wy > 0:
                ssf[(WC + oy + g) & IDX] += wy
                ssf[(RC + oy) & IDX] += wy
            if wyb > 0:
                ssf[(WC + oyb + g) & IDX] += wyb
                ssf[(RC + oyb) & IDX] += wyb
            if writes > 0:
                ssf[(oy + g) & IDX] = 0  # processed again next tick whatever happens
            else:
                ssf[(oy + g) & IDX] = 1
                ssf[(RL + oy + g) & IDX] = lo_g
                ssf[(RH + oy + g) & IDX] = hi_g
                tot = 0
                for q in range(lo_g, hi_g + 1):
                    tot += ssf[(WC + oy + q) & IDX] + ssf[(WC + oyb + q) & IDX]
                ssf[(SN + oy + g) & IDX] = tot
                ssf[(SR + oy + g) & IDX] = ssf[(RC + oy) & IDX] + ssf[(RC + oyb) & IDX]

        # Row y+1 is final now (only rows y and y+1 were written): count what changed there.
        if has_below and touch[sb, 0] == rb:  # (count_row, inline: once a row)
            for k in range(nwords):
                d = (int(touch[2 + sb, k] ^ wb64[(rbo + k) & IDX])
                     | int(touch[2 + sb, nwords + k] ^ fb64[(rbo + k) & IDX]))
                t = d | (d >> 4)
                t = t | (t >> 2)
                t = (t | (t >> 1)) & LOW_BITS
                t += t >> 32
                t += t >> 16
                t += t >> 8
                changed += t & 0xFF
            for c in range(tail0, W):
                if touch[4 + sb, c - tail0] != wa[rb0 + c] or touch[2 + sb, 2 * nwords + c - tail0] != fa[rb0 + c]:
                    changed += 1
    if y_lo == 0 and touch[0, 0] == tc * (H + 1) + 1:  # row 0 (slot 0), if it was written
        changed += count_row(touch, 0, water[0], flags[0])
    return changed


# One source, one compiled loop per ruleset (RULES is folded into a constant).
count_row_jit = kernel(count_row)
_JIT_HELPERS = dict(count_row=count_row_jit)
water_tick_classic = kernel(rebind(water_tick, "water_tick_classic", RULES=RULES_CLASSIC,
                                   **_JIT_HELPERS))
water_tick_level = kernel(rebind(water_tick, "water_tick_level", RULES=RULES_LEVEL,
                                 **_JIT_HELPERS))


def water_ticks_with(mat, water, flags, solid, seed, tick0, rules, mark, touch, tcnt, segstate,
                     out_changed, p_units, p_every, psave, pvalid, awake):
    """``water_ticks`` with the pressure pass's parameters: ``p_units`` units per move at most,
    a pass on every tick whose number is a multiple of ``p_every`` (``simulation/pressure.py``).

    psave: uint8 (4, H, W), pvalid: int64 (2,) or (2 + (H + 2) * ((W + 31) // 32),): kept
    between calls (see ``pressure_state``): psave[1] a copy of ``mat`` and psave[2] its open
    mask (valid when pvalid[1] is 1 and ``mat`` still equals the copy), and in pvalid[2:], when
    it has the room, that mask as bit rows (``pressure.kept_open_bits``, valid with it);
    psave[0] water on which a pass moved nothing, with that rock (valid when pvalid[0] is 1).
    If the world still equals it the first pass is skipped too, so a world at rest pays two
    compares per call, not a pass.  psave[3] is the pass's all-zero
    mark plane (kept, so no call clears H x W bytes).
    awake: 1 clears the sleep bookkeeping (every segment awake), 0 keeps the sleep state of
    the previous call -- exact as long as every write made between calls was reported into
    ``segstate`` (``engine.Simulator.invalidate``).
    """
    if awake != 0:
        segstate[:] = 0
    touch[0:2] = 0  # stamps
    tcnt[:] = 0
    H = water.shape[0]
    W = water.shape[1]
    use_pressure = rules == RULES_PRESSURE
    # The pass's scratch is allocated on its first run (a certified world at rest never runs it).
    cap = 1
    runs = np.empty((RUN_ROWS, cap), np.int64)
    best = np.empty((BEST_ROWS, cap), np.int64)
    plog = np.empty((5, 2 * cap), np.int64)
    obits = kept_open_bits(pvalid, H, W)  # the open mask as bit rows (kept, or made below)
    kept_bits = obits.shape[0] == H + 2
    pmark = psave[3]  # all zero between passes (changed_correction clears what a pass set)
    seg_seen = np.full((H, segstate.shape[2]), -1, np.int64)  # no previous pass: all written
    allocated = False
    quiet_at = -1  # the write total at the last pass that moved nothing (-1: none yet)
    certified = False
    if use_pressure:
        if pvalid[1] == 0 or not same_bytes(psave[1], mat):
            copy_bytes(psave[1], mat)  # new or edited rock: a new open mask, no certificate
            open_mask(mat, solid, psave[2])
            if kept_bits:
                open_bits(psave[2], obits)
            pvalid[1] = 1
            pvalid[0] = 0
        if pvalid[0] == 1 and same_bytes(psave[0], water):
            quiet_at = 0  # nothing written yet this call: the saved quiet pass still holds
            certified = True
            seg_seen[:, :] = 0  # ...and it read these very cells (counters are 0 at the start)
    for i in range(out_changed.shape[0]):
        nlog = 0
        if use_pressure and (tick0 + i) % p_every == 0:
            tw = total_writes(segstate)
            if tw != quiet_at and not allocated:
                allocated = True
                cap = H * W // 32 + 64
                runs = np.empty((RUN_ROWS, cap), np.int64)
                best = np.empty((BEST_ROWS, cap), np.int64)
                plog = np.empty((5, 2 * cap), np.int64)
                if not kept_bits:
                    obits = np.empty((H + 2, (W + 31) >> 5), np.int64)
                    open_bits(psave[2], obits)  # (the rock does not change during the call)
            if tw != quiet_at:  # skipped exactly: nothing it reads was written since
                nlog = pressure_pass(psave[2], obits, water, flags, segstate, runs, best, plog,
                                     pmark, p_units, seg_seen)
                while nlog < 0:  # more runs than room: grow (nothing was written) and redo
                    cap *= 2
                    runs = np.empty((RUN_ROWS, cap), np.int64)
                    best = np.empty((BEST_ROWS, cap), np.int64)
                    plog = np.empty((5, 2 * cap), np.int64)
                    nlog = pressure_pass(psave[2], obits, water, flags, segstate, runs, best,
                                         plog, pmark, p_units, seg_seen)
                if nlog == 0:
                    quiet_at = tw
        if rules == RULES_CLASSIC:
            c = water_tick_classic(
                mat, water, flags, solid, seed, tick0 + i, mark, touch, tcnt, segstate, i + 1
            )
        else:
            c = water_tick_level(
                mat, water, flags, solid, seed, tick0 + i, mark, touch, tcnt, segstate, i + 1
            )
        if nlog > 0:
            c += changed_correction(water, flags, plog, pmark, nlog)
        out_changed[i] = c
    if use_pressure:
        tw = total_writes(segstate)
        if quiet_at == tw:  # the final world is one a pass moved nothing on
            if not (certified and tw == 0):
                copy_bytes(psave[0], water)
            pvalid[0] = 1
        else:
            pvalid[0] = 0
    return out_changed.shape[0]


water_ticks_with_jit = kernel(water_ticks_with)


_PRESSURE_STATE = {}
_NO_SAVE = np.zeros((4, 1, 1), np.uint8)


def pressure_state(segstate, water):
    """The arrays a pressure ruleset keeps between calls, one set per ``segstate`` buffer (one
    per Simulator): the rock, its open mask, the last quiet pass's water, and their validity.  Kept
    here (not in the engine) so the engine's call stays as it is; dropped with the buffer.
    The validity words have room for the open mask's bit rows after them
    (``pressure.kept_open_bits``), made only when the mask is."""
    key = id(segstate)
    ent = _PRESSURE_STATE.get(key)
    if ent is None or ent[0]() is not segstate or ent[1].shape[1:] != water.shape:
        ref = weakref.ref(segstate, lambda _r, key=key: _PRESSURE_STATE.pop(key, None))
        h, w = water.shape
        ent = (ref, np.zeros((4,) + water.shape, np.uint8),
               np.zeros(2 + (h + 2) * ((w + 31) >> 5), np.int64))
        _PRESSURE_STATE[key] = ent
    return ent[1], ent[2]


def make_water_ticks(ticks_with):
    """``water_ticks(mat, water, flags, solid, seed, tick0, rules, mark, touch, tcnt, segstate,
    out_changed)``: run ``len(out_changed)`` ticks from tick ``tick0``; out_changed[i] gets tick
    i's count.  ``awake=1`` (the default) starts the sleep bookkeeping all-awake (``segstate``
    cleared), so edits made between calls need no notification; ``awake=0`` keeps the previous
    call's sleep state (the engine does, and reports every edit: ``Simulator.invalidate``).  The
    ``pressure`` rules run the pressure pass before each tick's ordinary rules with the default
    parameters; its quiet certificate is checked against the world, never trusted."""

    def water_ticks(mat, water, flags, solid, seed, tick0, rules, mark, touch, tcnt, segstate,
                    out_changed, awake=1):
        if rules == RULES_PRESSURE:
            psave, pvalid = pressure_state(segstate, water)
        else:
            psave, pvalid = _NO_SAVE, np.zeros(2, np.int64)
        return ticks_with(mat, water, flags, solid, seed, tick0, rules, mark, touch, tcnt,
                          segstate, out_changed, P_UNITS, P_EVERY, psave, pvalid, awake)

    return water_ticks


water_ticks_jit = make_water_ticks(water_ticks_with_jit)
water_ticks = water_ticks_jit


def python_ticks(with_params=False):
    """The ``python`` engine: ``water_ticks``' own source, calling the same tick source run by
    the interpreter (hash and bit helpers bound to their plain-Python twins) -- no JIT anywhere,
    and the call-level bookkeeping (resets, tick numbers) is the very same code.
    ``with_params``: return ``water_ticks_with`` (explicit pressure parameters) instead."""
    from inprofundis_tui.core import hashing
    from inprofundis_tui.simulation import pressure as P

    def tick(rules):
        return rebind(
            water_tick,
            f"water_tick_py{rules}",
            RULES=rules,
            hash5=hashing.hash5,
            leading_zeros=hashing.leading_zeros64,
            trailing_zeros=hashing.trailing_zeros64,
        )

    with_py = rebind(
        water_ticks_with,
        "water_ticks_with_py",
        water_tick_classic=tick(RULES_CLASSIC),
        water_tick_level=tick(RULES_LEVEL),
        pressure_pass=rebind(P.pressure_pass, "pressure_pass_py",
                             trailing_zeros=hashing.trailing_zeros64),
        changed_correction=P.changed_correction,
        total_writes=P.total_writes,
        same_bytes=P.same_bytes,
        open_mask=P.open_mask,
        open_bits=P.open_bits,
        kept_open_bits=P.kept_open_bits,
        copy_bytes=P.copy_bytes_py,
    )
    if with_params:
        return with_py
    return make_water_ticks(with_py)


def water_tick_pressure(mat, water, flags, solid, seed, tick, mark, touch, tcnt, segstate, tc):
    """One tick of the pressure rules on its own (the tick pipeline's water pass, used when
    other materials are present): the pressure pass, then the level rules.  Other passes may
    change the rock between ticks, so nothing is kept: a fresh open mask, every body counted
    as written.  Returns the tick's exact changed count like ``water_tick``."""
    H = water.shape[0]
    W = water.shape[1]
    opn = np.empty((H, W), np.uint8)
    open_mask(mat, solid, opn)
    pmark = np.zeros((H, W), np.uint8)
    nlog, plog = pass_fresh(opn, water, flags, segstate, np.empty((5, 2), np.int64), pmark)
    c = water_tick_level(mat, water, flags, solid, seed, tick, mark, touch, tcnt, segstate, tc)
    if nlog > 0:
        c += changed_correction(water, flags, plog, pmark, nlog)
    return c


water_tick_pressure_jit = kernel(water_tick_pressure)


def water_tick_pressure_kept(mat, water, flags, solid, seed, tick, mark, touch, tcnt,
                             segstate, tc, psave, pvalid):
    """``water_tick_pressure`` with the quiet certificate of ``pressure_state`` kept across
    ticks and calls (the tick pipeline's water pass): the pass is skipped when the water and
    the rock still equal those of the last pass that moved nothing -- it would move nothing
    again.  Other passes may write anything between ticks (and clear ``segstate``), so only
    this word-by-word compare is trusted, never the write counters."""
    nlog, plog = pressure_pre_kept(mat, water, flags, solid, segstate, psave, pvalid)
    c = water_tick_level(mat, water, flags, solid, seed, tick, mark, touch, tcnt, segstate, tc)
    if nlog > 0:
        c += changed_correction(water, flags, plog, psave[3], nlog)
    return c


def pressure_pre_kept(mat, water, flags, solid, segstate, psave, pvalid):
    """The pressure pass of ``water_tick_pressure_kept`` (skipped on a certified quiet world);
    returns (nlog, plog) for its changed-count correction, which is made after the level
    rules' scan (a tick in pieces runs this with its first piece, the correction with its
    last: ``simulation/partial.py``)."""
    H = water.shape[0]
    W = water.shape[1]
    obits = kept_open_bits(pvalid, H, W)  # (a small array: the pass makes the bits it reads)
    if pvalid[1] == 0 or not same_bytes(psave[1], mat):
        copy_bytes(psave[1], mat)
        open_mask(mat, solid, psave[2])
        if obits.shape[0] == H + 2:
            open_bits(psave[2], obits)
        pvalid[1] = 1
        pvalid[0] = 0
    nlog = 0
    pmark = psave[3]
    cap = 1
    plog = np.empty((5, 2 * cap), np.int64)
    if not (pvalid[0] == 1 and same_bytes(psave[0], water)):
        cap = H * W // 32 + 64
        nlog = -1
        while nlog < 0:
            runs = np.empty((RUN_ROWS, cap), np.int64)
            best = np.empty((BEST_ROWS, cap), np.int64)
            plog = np.empty((5, 2 * cap), np.int64)
            seg_seen = np.full((H, segstate.shape[2]), -1, np.int64)
            nlog = pressure_pass(psave[2], obits, water, flags, segstate, runs, best, plog,
                                 pmark, P_UNITS, seg_seen)
            cap *= 2
        if nlog == 0:
            copy_bytes(psave[0], water)  # a quiet pass saw exactly this water
            pvalid[0] = 1
        else:
            pvalid[0] = 0
    return nlog, plog


pressure_pre_kept_jit = kernel(pressure_pre_kept)
water_tick_pressure_kept_jit = kernel(rebind(water_tick_pressure_kept,
                                             "water_tick_pressure_kept_nb",
                                             pressure_pre_kept=pressure_pre_kept_jit))


def _whole_tick(fn):
    """``fn`` (a one-tick kernel with a row range) over every row, with the pipeline's
    signature.  The row range is passed, not left to its defaults: numba dispatches a call from
    Python that omits optional arguments on a slow path, ~0.18 ms a call (22 Dec, measured on an
    80x24 world: 0.186 ms omitted, 0.012 ms passed), more than a small world's whole tick."""

    def tick(mat, water, flags, solid, seed, tick_, mark, touch, tcnt, segstate, tc):
        return fn(mat, water, flags, solid, seed, tick_, mark, touch, tcnt, segstate, tc, 0, -1)

    return tick


def _kept_pressure_tick(kept):
    """A one-tick function with the pipeline's signature that brings its own kept state."""

    def tick(mat, water, flags, solid, seed, tick_, mark, touch, tcnt, segstate, tc):
        psave, pvalid = pressure_state(segstate, water)
        return kept(mat, water, flags, solid, seed, tick_, mark, touch, tcnt, segstate, tc,
                    psave, pvalid)

    return tick


_PY_TICK = {}
_KEPT_NUMBA = _kept_pressure_tick(water_tick_pressure_kept_jit)
_WHOLE_NUMBA = {RULES_CLASSIC: _whole_tick(water_tick_classic),
                RULES_LEVEL: _whole_tick(water_tick_level)}


def tick_function(rules, engine):
    """The one-tick kernel of ruleset id ``rules`` for ``engine`` (the tick pipeline's water
    pass; ``water_ticks`` is the multi-tick loop of water-only worlds)."""
    if engine == "numba":
        if rules == RULES_PRESSURE:
            return _KEPT_NUMBA
        return _WHOLE_NUMBA[RULES_CLASSIC if rules == RULES_CLASSIC else RULES_LEVEL]
    if rules not in _PY_TICK:
        from inprofundis_tui.core import hashing
        from inprofundis_tui.simulation import pressure as P

        plain = RULES_LEVEL if rules == RULES_PRESSURE else rules
        one = rebind(
            water_tick, f"water_tick_py{plain}", RULES=plain, hash5=hashing.hash5,
            leading_zeros=hashing.leading_zeros64, trailing_zeros=hashing.trailing_zeros64,
        )
        if rules == RULES_PRESSURE:
            one = _kept_pressure_tick(rebind(
                water_tick_pressure_kept, "water_tick_pressure_kept_py", water_tick_level=one,
                pressure_pre_kept=pressure_pre_function("python"),
                changed_correction=P.changed_correction,
            ))
        _PY_TICK[rules] = one
    return _PY_TICK[rules]


_PY_PRE = []


def pressure_pre_function(engine):
    """``pressure_pre_kept`` for ``engine`` (the pipeline's water pass in pieces)."""
    if engine == "numba":
        return pressure_pre_kept_jit
    if not _PY_PRE:
        from inprofundis_tui.core import hashing
        from inprofundis_tui.simulation import pressure as P

        _PY_PRE.append(rebind(
            pressure_pre_kept, "pressure_pre_kept_py",
            pressure_pass=rebind(P.pressure_pass, "pressure_pass_py",
                                 trailing_zeros=hashing.trailing_zeros64),
            open_mask=P.open_mask, same_bytes=P.same_bytes, copy_bytes=P.copy_bytes_py,
            open_bits=P.open_bits, kept_open_bits=P.kept_open_bits,
        ))
    return _PY_PRE[0]


def rows_function(rules, engine):
    """The plain one-tick scan (``water_tick`` with its row range) of ruleset id ``rules`` for
    ``engine``: the pressure rules' scan is the level rules' (their pass runs before it)."""
    plain = RULES_LEVEL if rules == RULES_PRESSURE else rules
    if engine == "numba":
        return water_tick_classic if plain == RULES_CLASSIC else water_tick_level
    return tick_function(plain, engine)
