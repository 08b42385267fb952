"""Several liquids in one automaton: water, oil and lava (SPEC sections 5 and 7).

This pass replaces the water kernel (``simulation/water.py``) for every tick of a ``step``
call whose world holds any oil or lava (``passes.Pass.replaces``); a world holding only water
keeps the water kernel's own fast path, untouched.  One readable source for both engines, in
numba's subset: compiled per ruleset with ``jitconfig.kernel`` and run by the interpreter via
``jitconfig.rebind`` for ``--engine python``.  The rule is inline on purpose (a per-cell helper
taking arrays costs 8-10x in numba); values are read with ``int(...)``.

SPEC 5 style, as in the water kernel: one tick visits the grid in place, rows from the bottom
up, each row left-to-right or right-to-left by the parity of (row + tick); a cell that received
liquid this tick is *nocalc* (``mark`` holds the row stamp); each cell carries one flow flag
(flags bits 0-1, shared by the cell's liquids).  Rows sleep (``simulation/rowsleep.py``): a row
that did nothing and none of whose inputs (its rock, liquids and flags, and the row below's)
was written since is skipped, across ticks and calls; a row that declined an exchange because
the cell below received liquid this tick (a decision made on this tick's marks) stays awake.
In a row that runs, only the cells holding liquid are visited: one bit per cell over a 64-cell
segment, taken when the scan reaches the segment, the set bits visited in scan order (the water
kernel's loop; exact: a cell that was empty then and got liquid was marked nocalc, so a full
scan would not process it either).

The model (choices written down so they stay stable):

- **A cell's liquids are a stack**: lava at the bottom, water, oil on top (heaviest first, by
  ``materials.DENSITY``).  The stack order is implicit; a cell stores only the three amounts.
  It helps to read a cell through its three cumulative *surfaces*, S_lava = lava,
  S_water = lava + water, S_top = lava + water + oil (the cell's total, <= 8).
- **Falling** (steps 1 and 2 of SPEC 5): the cell below is open with room: the cell's contents
  pour into it *heaviest first* (its bottom goes first), all of it if it fits.  As in the water
  kernel, a cell that falls whole into an empty cell hands it its flags.
- **Density exchange** with the cell below, when that cell is full: if the heaviest liquid here
  is denser than the lightest liquid there, they swap ``min(both amounts)`` units (whole
  amounts: oil under a full cell of water comes up in one tick, a cell at a time).  The swap is
  the cell's move for the tick.  Nothing rises twice in one tick: the cell that received the
  risen units is marked, and a cell whose cell below received anything this tick (sideways or
  from below: ``mark`` == the previous row's stamp) does not exchange with it.
- **Sideways**, when below is solid or full: the surfaces are treated one at a time, the top
  first, and the first surface that moves (or waits, see viscosity) ends the cell's turn.
  * Top surface: exactly the water kernel's rule with the cell's total for the level and the
    *top (lightest) liquid* of the cell as what moves: classic moves half the difference
    (rounded up) to a lower side or spreads over both; level moves only down a 2-unit gradient
    (rounding down) plus the plateau transfer (one unit across a run of cells at v-1 to a cell at
    <= v-2 or a draining one).  One liquid per turn: the units moved are all of the top liquid
    (a cell of oil over water gives only oil this tick).
  * Interfaces (S_water, then S_lava): the same gradient and plateau rules applied to the
    surface, but a move is a *swap* of one unit pair: the unit just under the surface here (the
    lightest liquid at least as heavy as the surface's liquid) with the unit just above the
    surface in the other cell (the heaviest liquid there lighter than it, or its air).  This is
    how water slides under a neighbouring cell of oil and how an oil/water interface levels.
    One unit pair per turn.  "Draining" for an interface: the cell below holds something
    lighter than the surface's liquid, or has room (S of the cell below < 8).
  * With only water every interface coincides with the top surface and never moves, so **a
    water-only world advances bit for bit as under the water kernel** (ties use the water
    kernel's own hash purpose; the tests compare the two).  That is what lets the engine swap
    kernels when the last oil burns away or the first is poured, also inside one step call.
- **Viscosity** (``materials.VISCOSITY``: water 1, oil 2, lava 4): a sideways move of a liquid
  of viscosity n happens only after the cell has *wanted* it on n-1 earlier turns: a wait
  counter in flags bits 6-7 counts those turns (a swap waits for the slower of its two
  liquids).  A counter rather than a (tick + x) gate, so that waiting is a change of state: a
  tick that changes nothing really means nothing wants to move, and "at rest" (one more tick
  changes no cell) stays honest.  Falling and the density exchange are not slowed.
- Rulesets: ``classic`` = the article's rule per surface (flaws kept: restless units at the top
  and at interfaces, no pressure); every other ruleset name runs the ``level`` rules here, and
  ``pressure`` runs ``simulation/pressure_liquids.py`` (pressure for every liquid, by density;
  its moves lower the potential below too) before them.
- This pass only moves liquid: it never creates or destroys a unit, never changes ``mat`` and
  ignores the gas layers (gases have their own capacity and pass).  Reactions are the fire
  pass's, later in the same tick: lava that sinks into a pool's cell meets the water there and
  crusts.  So in the whole pipeline lava and water never lie layered at rest; the layering
  below is this pass's own guarantee (oil over water, oil over lava, water over lava when no
  reaction intervenes), tested with the pass alone.

Why the ``level`` rules always come to rest, with several liquids.  Let the potential be
PE = sum over units of density x height, a unit's height being 8 x (rows above the floor) + its
place in its cell's stack.  Written with the surfaces, a row's PE is
sum_f (density_f - density_of_next_lighter) x S_f (S_f - 1) / 2 + (terms fixed by each fluid's
amount in the row), so every surface weighs like a water surface of its own, with a positive
weight.  Then:
- falling and pouring move units down (and the rest of the cell's stack with them): PE drops;
- the density exchange swaps a heavier unit above with a lighter one below (then each cell
  re-sorts, each step of that a heavier unit passing a lighter one downwards): PE drops;
- a sideways unit or unit pair that moves surfaces between two cells of one row changes PE by
  sum over the moved surfaces f of weight_f x (S_f(there) - S_f(here) + 1), and every moved
  surface has S_f(there) <= S_f(here) - 2 (the gradient or plateau rule's hole; the unit just
  under / above a surface lies between it and the next surfaces, which sit at least as far
  apart): PE drops strictly;
- the one exception is the plateau transfer to a *draining* cell at v-1, which can leave PE
  unchanged; that cell then holds the surface's liquid over a cell with room or with a lighter
  liquid, so its next turn is a fall or an exchange (strict) unless a strict move changed the
  cell below first -- as in the water kernel's proof;
- a viscosity wait changes only a counter, and only while a move is wanted; whether a cell
  wants a move depends on the liquids alone, not the tick.  If PE stopped dropping for good,
  no liquid would move any more, so every waiting counter would reach its bound and move:
  impossible.
PE is a bounded integer, so every closed world comes to rest.  At rest no cell has liquid over
a cell with room, no heavier liquid sits on a full cell holding a lighter one, and along each
row every surface is level within one unit with no 1-unit step leading down across a plateau
(the same argument as the water kernel's): the liquids lie in layers, oil over water over lava.
The property tests check PE never rising and rest being reached.

Speed (issue 7, the living cave).  Written, like the water kernel, for the machine code numba
makes of it; every change bit-identical (the naive reference, python == numba, the golden
hashes).  Flat views of the three liquid layers (water at y*W + x, oil at HW + that, lava at
HW2 + that), of the flags and of mat, indices masked with ``IDX`` (no negative-index
wraparound code, and fewer arrays whose pointers and sizes stay live); the row below's word
views are the row viewed before (three views a row, not six).  The visit loop is the water
kernel's: a segment's cells holding liquid as one int64 of bits (built with shifts from the
three layers' words), the next cell by a leading/trailing-zero count, and ``cand``, the bit of
each all-liquid word, where the full-word skip is tested (when the scan reaches the word, as
before).  Step 1-2: a cell that fits whole into the room below falls by six stores (no min
chain); the fall test reads the material below only when that cell is empty, so its branch
resolves from the amounts.  Step 3 starts with the top surface as straight-line code -- the
water kernel's ``dmax`` test on the cells' totals before any plateau scan, the scan starting
from the neighbour's amounts already read -- and only then the interfaces, in rows holding oil
or lava, only for cells whose stack or neighbours can need them, and only when one of the
cell's interfaces (S_water, S_lava) is above a neighbour's (none above: no move is possible,
the test is exact); the density exchange tests the two ranks (selects) before choosing its
liquids.

What a tick does (living cave, level, 1024x512, ticks 5-44 of the bench scene, counted with an
instrumented copy): ~44k cells visited, ~27k falls (~21k whole), ~2k exchanges, ~21k reach
step 3 (~6.2k top gradient moves or waits, ~3.6k top plateau scans of ~1.6 cells), ~7.7k reach
the interfaces and ~3.3k pass their pre-test (~1.1k unit pairs move).  Where the time goes
(ablations: the kernel cut short at one point, run on the same saved states; not additive):
the visit loop with the row prelude ~0.36 ms of ~1.6 (the views and row words ~0.09), fetching
a cell ~0.05, the fall and the exchange ~0.42, the top surface ~0.51, the interfaces ~0.29 for
their ~3.3k cells.  cachegrind (an earlier session) counted ~350 instructions and ~2.6
(simulated) mispredicted branches per visited cell.  The level kernel's frame is 1912 bytes
(``subq $1912, %rsp``, main's 1768) and 1594 of its 4721 instructions address the stack
(main's 1554 of 4585; numba's ``inspect_asm``).

Measured with ``python tests/ab_liquids.py --scene every|oillava --rules level|pressure``
(main's two modules imported under other names, both passes run on the same pre-pass state of
every tick, the fastest of three runs kept, the results compared bit for bit, medians over 50
ticks; 2026-12-22 10:02 UTC, load average ~2 on the 2 shared cores), 1024x512, ms a tick, main
-> this:
  living cave, level:          pass 1.785 -> 1.587 (x1.12)
  living cave, pressure:       pass 2.912 -> 2.726 (x1.07): kernel 1.748 -> 1.557 (x1.12)
  oil and lava cave, level:    pass 1.555 -> 1.419 (x1.10)
  oil and lava cave, pressure: pass 2.626 -> 2.510 (x1.05): kernel 1.524 -> 1.397 (x1.09)
(pressure: ``pressure_liquids`` unchanged, ~1.1 ms).  The tick's passes, living cave, level:
3.81 -> 3.61 ms (1.38e8 -> 1.45e8 cell-updates/s); its 2.5e8 target (2.1 ms a tick) is out of
this pass's reach alone: the other passes take ~2.0 ms there.  Steps, kernel only (a harness
running only the kernel on 40 saved pre-pass states, interleaved, the fastest of 5 runs, median
ratio over the states, living cave, level): the 64-cell visit loop x1.055, with the interface
pre-test x1.06-1.07, with the whole-fall path x1.11, with the fall test from the amounts
x1.015-1.03 more (the oil and lava cave x1.07, the living cave under pressure x1.09 for the
first three).

Tried and dropped (same harness, against the kept code of the time): visit segments of 56 cells
(every mask a positive int64) x0.96; building the segment's mask with the builtin ``int()`` of
an int64 (not rebound to np.int64): numba compiles it to a *call*, ~24% of the kernel's samples
under perf; the cells over an empty cell of air found from word masks (the row below's liquids
and materials) and fallen by a fast path x0.94; the segment's cells compacted into an array of
positions first (no dependency through the bit mask) x0.95; the interface loop moved into a
compiled helper called for the ~3.3k cells a tick x0.92 (the call costs more than the smaller
loop saves); touching each row's flags and materials (and the next row's liquids) a cache line
at a time before its cells x0.96-0.98; the solid table as a 64-bit mask (a shift, not a
dependent load) x0.99; the viscosity table as a compile-time constant, a
branch-free flag copy in the whole fall (the water kernel's SEL8), the interface loop's range
from the pre-test: each within +-2% (noise).  Earlier: a branch-free fall (writing the
unchanged cell when nothing falls) 5% slower; the fall's flags through a table mask, no gain;
the row's "other" and occupancy words found in one pass, no gain.
"""

from __future__ import annotations

import numpy as np
from numba import config as _numba_config

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import FLUID_LAYERS
from inprofundis_tui.simulation import pressure_liquids
from inprofundis_tui.simulation import water as Wk
from inprofundis_tui.simulation import rowsleep as RS
from inprofundis_tui.core.hashjit import PY_HASH, hash_at, hash_key, leading_zeros, trailing_zeros
from inprofundis_tui.core.jitconfig import kernel, rebind

RULES_CLASSIC = Wk.RULES_CLASSIC
RULES_LEVEL = Wk.RULES_LEVEL
RULES = RULES_LEVEL  # replaced per specialisation by rebind

CAP = M.CAPACITY
HAS_DIR = Wk.HAS_DIR
DIR_RIGHT = Wk.DIR_RIGHT
DIR_BITS = HAS_DIR | DIR_RIGHT
#: flags bits 6-7: the viscosity wait counter (claimed in core/world.py).
WAIT_SHIFT = 6
WAIT_MASK = 3 << WAIT_SHIFT
KEEP_NOT_WAIT = 0xFF ^ WAIT_MASK
#: Ties on the top surface use the water kernel's purpose (a water-only world must advance
#: exactly as under the water kernel); interface ties have their own (10 + surface).
PURPOSE_TIE = Wk.PURPOSE_TIE
PURPOSE_IFACE = 10

WATER = M.WATER
OIL = M.OIL
LAVA = M.LAVA
AIR = 3  # "no liquid" as a swap partner (index of VISC_TABLE's last entry)

# The kernel hard-codes the stack order and that the three liquids are consecutive layers.
assert M.DENSITY[LAVA] > M.DENSITY[WATER] > M.DENSITY[OIL]
assert FLUID_LAYERS[WATER] + 1 == FLUID_LAYERS[OIL] and FLUID_LAYERS[OIL] + 1 == FLUID_LAYERS[LAVA]
assert (WATER, OIL, LAVA) == (0, 1, 2)
#: Viscosity by liquid id, then AIR (1: a swap with air waits only for the liquid).
VISC_TABLE = np.array([M.VISCOSITY[WATER], M.VISCOSITY[OIL], M.VISCOSITY[LAVA], 1], np.int64)
assert 1 <= VISC_TABLE.min() and VISC_TABLE.max() <= 4  # the wait counter holds 0..3

FULL8 = Wk.FULL8
LOW_BITS = Wk.LOW_BITS
IDX = Wk.IDX  # index mask: a masked index is provably >= 0 (no wraparound code)
#: Cells per visit segment, one bit each in an int64 (the compiled loops; run uncompiled, the
#: masks are Python ints, see the end of this module).  64, not 56: 56 measured 5-9% slower.
SEG = 64


def liquids_tick(mat, liq, flags, solid, visc, seed, tick, mark, wm, wl, seen, base, stats):
    """Advance the water, oil and lava of one world by one tick, in place.

    mat, flags: uint8 (H, W).  liq: uint8 (3, H, W), the water, oil and lava layers (indexed by
    fluid id).  solid: uint8 per material id.  visc: int64 (4,) viscosity per liquid id + air.
    mark: int64 (W,) scratch.  wm, wl, seen, base, stats: the lasting row sleep
    (``rowsleep``): row y reads rows y and y+1 (mat, liquids, flags), so it is skipped while
    seen[y] is newer than wm and wl of both; the rows it writes get wl.  Returns the number of moves made (writes to liquid layers).
    """
    H = liq.shape[1]
    W = liq.shape[2]
    # Flat views: the water of (y, x) at y*W + x, its oil at HW + that, its lava at HW2 + that.
    HW = (H * W) & IDX
    HW2 = (2 * HW) & IDX
    lq = liq.reshape(3 * H * W)
    fa = flags.reshape(H * W)
    ma = mat.reshape(H * W)
    classic = RULES == RULES_CLASSIC  # a compile-time constant in each specialisation
    need = 1 if classic else 2
    nwords = W >> 3
    tail0 = nwords * 8  # the first cell after the row's whole words
    nseg = (W + SEG - 1) // SEG
    writes = 0
    for i in range(W):
        mark[i] = 0
    vy = -2  # the row whose word views ww, ow, lw hold (none yet)
    ww = liq[WATER, 0, : nwords * 8].view(np.int64)
    ow = ww
    lw = ww
    bww = ww
    bow = ww
    blw = ww
    stamp = 0
    key = hash_key(seed, tick)
    for y in range(H - 1, -1, -1):
        stamp += 1
        now = base + H - y  # this row's visit stamp (rows visited bottom-up)
        has_below = y + 1 < H
        sy = seen[y]
        if sy > wl[y] and sy > wm[y] and (not has_below or (sy > wl[y + 1] and sy > wm[y + 1])):
            continue  # asleep: nothing it reads was written since it last did nothing
        seen[y] = now
        yb = y + 1 if has_below else y  # aliases row y on the last row; has_below guards it
        r0 = (y * W) & IDX  # row y and the row below in the flat views
        rb0 = (yb * W) & IDX
        if vy == y + 1:  # the row below is the last row viewed: its word views serve again
            bww = ww
            bow = ow
            blw = lw
        ww = liq[WATER, y, : nwords * 8].view(np.int64)
        ow = liq[OIL, y, : nwords * 8].view(np.int64)
        lw = liq[LAVA, y, : nwords * 8].view(np.int64)
        if vy != y + 1:  # (each view costs reference counting)
            bww = liq[WATER, yb, : nwords * 8].view(np.int64)
            bow = liq[OIL, yb, : nwords * 8].view(np.int64)
            blw = liq[LAVA, yb, : nwords * 8].view(np.int64)
        vy = y
        # A "pure" row: no oil or lava in it and no oil in the row below.  There every surface
        # of every cell coincides with the top one (S_water = total) for every read the rule
        # makes (the plateau's "drains" test reads the row below), no exchange is possible
        # (water over water or lava), and no move can bring oil or lava in: the interfaces
        # would find exactly what the top surface found, so only the top is evaluated -- the
        # water kernel's work, no more.
        # (Branch-free, vectorised; the same loop finds a row holding no liquid at all.  On the
        # last row the "below" views alias row y, whose oil counts anyway.)
        other = 0
        for k in range(nwords):
            other |= ow[k] | lw[k] | bow[k]
        # The cells to visit, a 64-cell segment at a time (the water kernel's loop): one bit
        # per cell holding liquid when the scan reaches the segment, visited in scan order.
        # Exactly the cells a full scan processes: a cell's liquid changes before its turn only
        # by receiving some, which marks it nocalc (no cell but the one whose turn it is ever
        # loses liquid, and a swap keeps the other cell's total).  cand: the bit, in scan order
        # first, of each whole word all of whose cells hold liquid -- the only words the word
        # skip below can take (a cell empty when the segment's bits are taken receives at most
        # 7 units before its turn, so a word that is full when the scan reaches it was all
        # non-empty then); the skip's own test is made when the scan reaches the word, as the
        # word loop made it.
        anyl = 0
        for k in range(nwords):
            anyl |= ww[k] | ow[k] | lw[k]
        for xx in range(nwords * 8, W):
            other |= lq[HW + r0 + xx] | lq[HW2 + r0 + xx] | lq[HW + rb0 + xx]
            anyl |= lq[r0 + xx] | lq[HW + r0 + xx] | lq[HW2 + r0 + xx]
        if anyl == 0:
            continue  # no liquid in the row: nothing to do
        s_low = 2 if other == 0 else 0  # the lowest surface evaluated
        wrote = 0  # bit 0: row y written, bit 1: row y + 1, bit 2: decided on a mark
        rtl = ((y + tick) & 1) == 1
        for si in range(nseg):
            g = nseg - 1 - si if rtl else si
            gx0 = g * SEG
            gx1 = gx0 + SEG if gx0 + SEG < W else W
            k0 = gx0 >> 3
            vm = 0
            cand = 0
            for k in range(k0, (gx1 if gx1 < tail0 else tail0) >> 3):
                wv = int(ww[k] | ow[k] | lw[k])
                # One bit per cell holding liquid: amounts are <= 8, so bits 0-3 of a byte
                # fold into its bit 0 without touching other bytes; three shifts pack the 8
                # bits.
                nzw = wv | (wv >> 1)
                nzw = (nzw | (nzw >> 2)) & LOW_BITS
                nzw = nzw | (nzw >> 7)
                nzw = nzw | (nzw >> 14)
                byte = (nzw | (nzw >> 28)) & 0xFF
                sh = 8 * (k - k0)
                vm |= byte << sh
                cand |= int(byte == 0xFF) << (sh + (7 if rtl else 0))
            for c in range(gx0 if gx0 > tail0 else tail0, gx1):
                if lq[r0 + c] != 0 or lq[HW + r0 + c] != 0 or lq[HW2 + r0 + c] != 0:
                    vm |= 1 << (c - gx0)
            while vm != 0:
                # The next cell in scan order: the highest set bit right to left, else the
                # lowest (both counts computed: a select picks one).
                hi_bit = 63 - leading_zeros(vm)
                lo_bit = trailing_zeros(vm)
                bpos = hi_bit if rtl else lo_bit
                vm ^= 1 << bpos
                x = (gx0 + bpos) & IDX
                if (cand >> bpos) & 1 != 0:
                    # Pure speed, exact: skip a word whose cells cannot move.  Full water over
                    # full cells holding no oil, between full-water or solid cells (no fall, no
                    # exchange, no surface differs); full oil over full cells, between full or
                    # solid cells (oil never sinks; it has no interface of its own).
                    wj = x >> 3
                    fullw = ww[wj] == FULL8
                    fullo = ow[wj] == FULL8
                    if (fullw or fullo) and (
                        not has_below
                        or (bww[wj] + bow[wj] + blw[wj] == FULL8 and (fullo or bow[wj] == 0))
                    ):
                        xl = 8 * wj - 1
                        xr = xl + 9
                        if fullw:
                            okl = xl < 0 or solid[ma[r0 + xl]] != 0 or lq[r0 + xl] == CAP
                            okr = xr >= W or solid[ma[r0 + xr]] != 0 or lq[r0 + xr] == CAP
                        else:
                            okl = xl < 0 or solid[ma[r0 + xl]] != 0 or (
                                int(lq[r0 + xl]) + int(lq[HW + r0 + xl])
                                + int(lq[HW2 + r0 + xl]) == CAP)
                            okr = xr >= W or solid[ma[r0 + xr]] != 0 or (
                                int(lq[r0 + xr]) + int(lq[HW + r0 + xr])
                                + int(lq[HW2 + r0 + xr]) == CAP)
                        if okl and okr:
                            vm &= ~(0xFF << (bpos & ~7))
                            continue
                cw = int(lq[r0 + x])
                co = int(lq[HW + r0 + x])
                cl = int(lq[HW2 + r0 + x])
                t = cw + co + cl
                if t == 0:
                    continue
                if mark[x] == stamp:
                    continue  # nocalc: received liquid this tick
                f = int(fa[r0 + x])

                # -- steps 1 and 2: fall whole into room below, or pour what fits, heaviest
                # first; then the density exchange with a full cell below.
                if has_below:
                    bw = int(lq[rb0 + x])
                    bo = int(lq[HW + rb0 + x])
                    bl = int(lq[HW2 + rb0 + x])
                    bt = bw + bo + bl
                    # Room below: an open cell takes CAP - bt, a solid empty one nothing (a
                    # cell holding liquid is open).  The test reads the material only when the
                    # cell below is empty: the branch resolves from the amounts, sooner than
                    # through the material and a table (measured 1.5-3% faster than the water
                    # kernel's ROOM table here).  What falls: all of it when it fits (t <=
                    # room), else (min'd branch-free, heaviest first) lava, then water, then
                    # oil up to the room.
                    room = CAP - bt
                    if bt < CAP and (bt != 0 or solid[ma[rb0 + x]] == 0):
                        writes += 1
                        wrote |= 3
                        if t <= room:  # it falls whole
                            lq[rb0 + x] = bw + cw
                            lq[HW + rb0 + x] = bo + co
                            lq[HW2 + rb0 + x] = bl + cl
                            lq[r0 + x] = 0
                            lq[HW + r0 + x] = 0
                            lq[HW2 + r0 + x] = 0
                            if bt == 0:
                                fa[rb0 + x] = f  # a falling body keeps its flow direction
                            fa[r0 + x] = 0  # an empty cell carries no flags
                            continue
                        dm = cl - room
                        ml = room + (dm & (dm >> 63))  # min(cl, room)
                        r2 = room - ml
                        dm = cw - r2
                        mw = r2 + (dm & (dm >> 63))
                        r3 = r2 - mw
                        dm = co - r3
                        mo = r3 + (dm & (dm >> 63))
                        cl -= ml
                        cw -= mw
                        co -= mo
                        t -= ml + mw + mo
                        lq[rb0 + x] = bw + mw
                        lq[HW + rb0 + x] = bo + mo
                        lq[HW2 + rb0 + x] = bl + ml
                        lq[r0 + x] = cw
                        lq[HW + r0 + x] = co
                        lq[HW2 + r0 + x] = cl
                        bl += ml
                        bw += mw
                        bo += mo
                        bt = CAP
                    if bt == CAP and mark[x] == stamp - 1:
                        # No exchange with a cell that received liquid this tick: a decision
                        # made on this tick's marks, so the row must be visited again.
                        wrote |= 4
                    elif bt == CAP and (2 if cl > 0 else (1 if cw > 0 else 0)) > (
                            0 if bo > 0 else (1 if bw > 0 else 2)):
                        # The heaviest liquid here (bottom of this stack) is heavier than the
                        # lightest there (its top; the ranks are tested first, as selects: an
                        # exchange is rare).
                        if cl > 0:
                            hc = LAVA
                            ha = cl
                        elif cw > 0:
                            hc = WATER
                            ha = cw
                        else:
                            hc = OIL
                            ha = co
                        if bo > 0:
                            gc = OIL
                            ga = bo
                        elif bw > 0:
                            gc = WATER
                            ga = bw
                        else:
                            gc = LAVA
                            ga = bl
                        k = ha if ha < ga else ga
                        here_g = cw if gc == WATER else (co if gc == OIL else cl)
                        there_h = bw if hc == WATER else (bo if hc == OIL else bl)
                        lq[(hc * HW + r0 + x) & IDX] = ha - k
                        lq[(gc * HW + r0 + x) & IDX] = here_g + k
                        lq[(gc * HW + rb0 + x) & IDX] = ga - k
                        lq[(hc * HW + rb0 + x) & IDX] = there_h + k
                        mark[x] = stamp  # received risen units: the row above leaves them
                        writes += 1
                        wrote |= 3
                        continue

                # -- step 3: below is solid or full.  The neighbours' amounts, read once and
                # without branches: at the border a cell reads itself and is blocked there (its
                # own amounts then count only in the interface test below, which adds the
                # cell's own oil anyway).
                xl = (x - 1 if x > 0 else x) & IDX
                xr = (x + 1 if x + 1 < W else x) & IDX
                cxl = r0 + xl
                cxr = r0 + xr
                nlw = int(lq[cxl])
                nlo = int(lq[HW + cxl])
                nll = int(lq[HW2 + cxl])
                nrw = int(lq[cxr])
                nro = int(lq[HW + cxr])
                nrl = int(lq[HW2 + cxr])
                lblock = (xl == x) | ((nlw + nlo + nll == 0) & (solid[ma[cxl]] != 0))
                rblock = (xr == x) | ((nrw + nro + nrl == 0) & (solid[ma[cxr]] != 0))

                # -- the top surface first: the water kernel's step 3 on the cells' totals,
                # moving the top (lightest) liquid cu of the cell.  A gradient move or its
                # viscous wait ends the turn; so does a plateau transfer.
                cu = OIL if co > 0 else (WATER if cw > 0 else LAVA)
                v = t
                lv = 99 if lblock else nlw + nlo + nll  # 99: blocked (solid or the border)
                rv = 99 if rblock else nrw + nro + nrl
                dl = v - lv
                dr = v - rv
                dmax = dl if dl > dr else dr
                scan_oil = False  # the top surface's plateau scans read a cell with oil
                if dmax >= need:
                    # -- top surface, gradient move: water.py's step 3, moving the top liquid.
                    # One unit at a time to the lower side that can take it (ties: the flow
                    # flag, else the hash); with one side the count has a closed form (classic
                    # ceil(d/2), level floor(d/2)).  At most the top liquid's amount moves.
                    vv = visc[cu]
                    if vv > 1:
                        wait = (f >> WAIT_SHIFT) & 3
                        if wait < vv - 1:
                            fa[r0 + x] = (f & KEEP_NOT_WAIT) | ((wait + 1) << WAIT_SHIFT)
                            wrote |= 1
                            continue
                        f = f & KEEP_NOT_WAIT
                    amt = co if cu == OIL else (cw if cu == WATER else cl)
                    gl = 0
                    gr = 0
                    okl = v - lv >= need
                    okr = v - rv >= need
                    if okl and not okr:
                        gl = (v - lv + 2 - need) // 2
                        if gl > amt:
                            gl = amt
                        v -= gl
                    elif okr and not okl:
                        gr = (v - rv + 2 - need) // 2
                        if gr > amt:
                            gr = amt
                        v -= gr
                    else:
                        pref_known = False
                        pref_right = False
                        while gl + gr < amt:
                            okl = v - lv >= need
                            okr = v - rv >= need
                            if okl and okr:
                                if lv < rv:
                                    okr = False
                                elif rv < lv:
                                    okl = False
                                else:
                                    if not pref_known:
                                        if (f & HAS_DIR) != 0:
                                            pref_right = (f & DIR_RIGHT) != 0
                                        else:
                                            pref_right = (
                                                hash_at(key, x, y, PURPOSE_TIE) & 1
                                            ) == 1
                                        pref_known = True
                                    if pref_right:
                                        okl = False
                                    else:
                                        okr = False
                            if okl:
                                lv += 1
                                gl += 1
                                v -= 1
                            elif okr:
                                rv += 1
                                gr += 1
                                v -= 1
                            else:
                                break
                    writes += 1
                    wrote |= 1
                    lq[(cu * HW + r0 + x) & IDX] = amt - gl - gr
                    if gl > 0:
                        cn = (cu * HW + r0 + x - 1) & IDX
                        lq[cn] = int(lq[cn]) + gl
                        fa[(r0 + x - 1) & IDX] = HAS_DIR
                        mark[(x - 1) & IDX] = stamp
                    if gr > 0:
                        cn = (cu * HW + r0 + x + 1) & IDX
                        lq[cn] = int(lq[cn]) + gr
                        fa[(r0 + x + 1) & IDX] = HAS_DIR | DIR_RIGHT
                        mark[(x + 1) & IDX] = stamp
                    if v == 0:
                        fa[r0 + x] = 0
                    elif gl > 0 and gr == 0:
                        fa[r0 + x] = HAS_DIR
                    elif gr > 0 and gl == 0:
                        fa[r0 + x] = HAS_DIR | DIR_RIGHT
                    elif vv > 1:
                        fa[r0 + x] = f  # a fork keeps the cell's flag, minus the wait
                    continue
                if not classic and dmax == 1:
                    # -- level only: the plateau transfer (water.py's) on the top surface: scan
                    # each side over a run of cells whose total is v-1 for a hole: a cell at
                    # <= v-2, or one at v-1 over an open cell with room (it drains).  The scan
                    # stops at rock, at a higher cell, and at a cell that received liquid this
                    # tick.
                    hl = -1
                    hr = -1
                    for d in (-1, 1):
                        if (rv if d == 1 else lv) != v - 1:
                            continue
                        hole = -1
                        k = x + d
                        # The first cell is the neighbour, read above: open, at v-1.
                        if (nro if d == 1 else nlo) != 0:
                            scan_oil = True
                        while True:
                            if mark[k & IDX] == stamp:
                                break
                            if has_below:
                                cb = (rb0 + k) & IDX
                                if solid[ma[cb]] == 0:
                                    bko = int(lq[HW + cb])
                                    if bko != 0:
                                        scan_oil = True
                                    if int(lq[cb]) + bko + int(lq[HW2 + cb]) < CAP:
                                        hole = k  # drains
                                        break
                            k += d
                            if k < 0 or k >= W:
                                break
                            ck = (r0 + k) & IDX
                            ko = int(lq[HW + ck])
                            wk = int(lq[ck]) + ko + int(lq[HW2 + ck])
                            if wk == 0 and solid[ma[ck]] != 0:
                                break
                            if ko != 0:
                                scan_oil = True
                            if wk <= v - 2:
                                hole = k
                                break
                            if wk != v - 1:
                                break
                        if d == 1:
                            hr = hole
                        else:
                            hl = hole
                    if hl >= 0 or hr >= 0:
                        if hl >= 0 and hr >= 0:
                            if (f & HAS_DIR) != 0:
                                go_right = (f & DIR_RIGHT) != 0
                            else:
                                go_right = (hash_at(key, x, y, PURPOSE_TIE) & 1) == 1
                        else:
                            go_right = hr >= 0
                        h = hr if go_right else hl
                        # One unit of the top liquid to cell h (into its air).
                        vv = visc[cu] if visc[cu] > visc[AIR] else visc[AIR]
                        if vv > 1:
                            wait = (f >> WAIT_SHIFT) & 3
                            if wait < vv - 1:
                                fa[r0 + x] = (f & KEEP_NOT_WAIT) | ((wait + 1) << WAIT_SHIFT)
                                wrote |= 1
                                continue  # viscous: this turn is spent waiting
                        dflag = HAS_DIR | DIR_RIGHT if go_right else HAS_DIR
                        writes += 1
                        wrote |= 1
                        cx = (cu * HW + r0 + x) & IDX
                        ch = (cu * HW + r0 + h) & IDX
                        lq[cx] = int(lq[cx]) - 1
                        lq[ch] = int(lq[ch]) + 1
                        # (as in the water kernel: a giver left empty carries no flags)
                        fa[r0 + x] = dflag if t > 1 else 0
                        fa[(r0 + h) & IDX] = dflag
                        mark[h & IDX] = stamp
                        continue

                # -- the interfaces (S_water, then S_lava), in rows holding oil or lava.  No oil
                # or lava here and no oil beside: S_water = S_top in every value the top surface
                # read (and S_lava = 0 here), so the interfaces would find what the top found
                # -- nothing.  Exact, and the water kernel's cost.
                if s_low == 2 or (co + cl + nlo + nro == 0 and not scan_oil):
                    continue
                # An interface moves only down to a neighbour whose surface is lower (by 2 for
                # a gradient move, by 1 at the start of a plateau scan): none is lower (the
                # blocked sides count as 99), nothing moves.  Exact, and branch-light.
                s1 = cl + cw
                l1 = 99 if lblock else nll + nlw
                r1 = 99 if rblock else nrl + nrw
                l0 = 99 if lblock else nll
                r0s = 99 if rblock else nrl
                m1 = l1 if l1 < r1 else r1
                m0 = l0 if l0 < r0s else r0s
                if s1 <= m1 and cl <= m0:
                    continue
                for s in range(1, -1, -1):
                    # This cell's surface s and the liquid of the unit just under it.
                    if s == 1:
                        v = cl + cw
                        cu = WATER if cw > 0 else LAVA
                    else:
                        v = cl
                        cu = LAVA
                    if v == 0:
                        break  # no liquid at or under this surface, nor under the lower ones
                    lv = 99  # 99: blocked (solid or the border)
                    if not lblock:
                        lv = nll
                        if s >= 1:
                            lv += nlw
                    rv = 99
                    if not rblock:
                        rv = nrl
                        if s >= 1:
                            rv += nrw
                    purpose = PURPOSE_IFACE + s

                    if v - lv < need and v - rv < need:
                        if classic:
                            continue
                        # -- level only: plateau transfer (water.py's, on surface s).  Scan
                        # each side over a run of cells whose surface is at v-1 for a hole: a
                        # cell at <= v-2, or one at v-1 that drains (the cell below it has room,
                        # or, for an interface, a lighter liquid).  The scan stops at rock, at
                        # a higher cell, and at a cell that received liquid this tick.
                        hl = -1
                        hr = -1
                        for d in (-1, 1):
                            if (rv if d == 1 else lv) != v - 1:
                                continue
                            hole = -1
                            k = x + d
                            while 0 <= k < W:
                                wk = int(lq[HW2 + ((r0 + k) & IDX)])
                                if s >= 1:
                                    wk += int(lq[((r0 + k) & IDX)])
                                if wk == 0 and solid[ma[((r0 + k) & IDX)]] != 0:
                                    break
                                if wk <= v - 2:
                                    hole = k
                                    break
                                if wk != v - 1:
                                    break
                                if mark[k & IDX] == stamp:
                                    break
                                if has_below and solid[ma[((rb0 + k) & IDX)]] == 0:
                                    bk = int(lq[HW2 + ((rb0 + k) & IDX)])
                                    if s >= 1:
                                        bk += int(lq[((rb0 + k) & IDX)])
                                    if bk < CAP:
                                        hole = k  # drains
                                        break
                                k += d
                            if d == 1:
                                hr = hole
                            else:
                                hl = hole
                        if hl < 0 and hr < 0:
                            continue
                        if hl >= 0 and hr >= 0:
                            if (f & HAS_DIR) != 0:
                                go_right = (f & DIR_RIGHT) != 0
                            else:
                                go_right = (hash_at(key, x, y, purpose) & 1) == 1
                        else:
                            go_right = hr >= 0
                        h = hr if go_right else hl
                    else:
                        h = -1  # a gradient move (below)
                        go_right = False

                    if h < 0:
                        # Interface, gradient move: one unit pair to the lower side that can
                        # take it (ties: the flow flag, else the hash).
                        okl = v - lv >= need
                        okr = v - rv >= need
                        if okl and okr:
                            if lv < rv:
                                go_right = False
                            elif rv < lv:
                                go_right = True
                            elif (f & HAS_DIR) != 0:
                                go_right = (f & DIR_RIGHT) != 0
                            else:
                                go_right = (hash_at(key, x, y, purpose) & 1) == 1
                        else:
                            go_right = okr
                        h = x + 1 if go_right else x - 1

                    if h >= 0:
                        # A one-unit move of surface s from here to cell h: the unit just under
                        # the surface here (cu) changes places with the unit just above it there
                        # (cp: its heaviest liquid lighter than cu's surface, or its air).
                        hw = int(lq[((r0 + h) & IDX)])
                        ho = int(lq[HW + ((r0 + h) & IDX)])
                        hla = int(lq[HW2 + ((r0 + h) & IDX)])
                        if s == 1:
                            cp = OIL if ho > 0 else AIR
                        else:
                            cp = WATER if hw > 0 else (OIL if ho > 0 else AIR)
                        vv = visc[cu] if visc[cu] > visc[cp] else visc[cp]
                        if vv > 1:
                            wait = (f >> WAIT_SHIFT) & 3
                            if wait < vv - 1:
                                fa[r0 + x] = (f & KEEP_NOT_WAIT) | ((wait + 1) << WAIT_SHIFT)
                                wrote |= 1
                                break  # viscous: this turn is spent waiting
                        dflag = HAS_DIR | DIR_RIGHT if go_right else HAS_DIR
                        writes += 1
                        wrote |= 1
                        if cu == WATER:
                            lq[r0 + x] = cw - 1
                            lq[((r0 + h) & IDX)] = hw + 1
                        elif cu == OIL:
                            lq[HW + r0 + x] = co - 1
                            lq[HW + ((r0 + h) & IDX)] = ho + 1
                        else:
                            lq[HW2 + r0 + x] = cl - 1
                            lq[HW2 + ((r0 + h) & IDX)] = hla + 1
                        if cp != AIR:
                            # (cp is lighter than cu, so it is a different layer)
                            lq[(cp * HW + r0 + h) & IDX] = int(lq[(cp * HW + r0 + h) & IDX]) - 1
                            lq[(cp * HW + r0 + x) & IDX] = int(lq[(cp * HW + r0 + x) & IDX]) + 1
                        # (as in the water kernel: a giver left empty carries no flags)
                        fa[r0 + x] = dflag if (cp != AIR or t > 1) else 0
                        fa[((r0 + h) & IDX)] = dflag
                        mark[h & IDX] = stamp
                        break

        if (wrote & 3) != 0:
            stats[0] += 1
            wl[y] = now
            if (wrote & 2) != 0:
                wl[y + 1] = now
        if (wrote & 4) != 0:
            seen[y] = -1
            stats[1] += 1
    return writes


# One source, one compiled loop per ruleset (RULES is folded into a constant).  ``int`` is
# bound to int64 in the compiled loops: numba's int() of a uint8 is a uint64, and uint64 mixed
# with int64 arithmetic is float64 there (the values are small: the same numbers either way).
# Uncompiled (NUMBA_DISABLE_JIT=1) it stays the builtin, as in the python engine: the visit
# loop's 64-bit masks are then Python ints (an int64 scalar would overflow at bit 63).
_INT64 = {} if _numba_config.DISABLE_JIT else dict(int=np.int64)
liquids_tick_classic = kernel(rebind(liquids_tick, "liquids_tick_classic", RULES=RULES_CLASSIC,
                                     **_INT64))
liquids_tick_level = kernel(rebind(liquids_tick, "liquids_tick_level", RULES=RULES_LEVEL,
                                   **_INT64))

_PY_TICK = {}


def tick_function(classic: bool, engine: str):
    """The one-tick kernel for ``engine``: classic, or level for every other ruleset."""
    rules = RULES_CLASSIC if classic else RULES_LEVEL
    if engine == "numba":
        return liquids_tick_classic if classic else liquids_tick_level
    if rules not in _PY_TICK:
        from inprofundis_tui.core import hashing

        _PY_TICK[rules] = rebind(
            liquids_tick, f"liquids_tick_py{rules}", RULES=rules, **PY_HASH,
            leading_zeros=hashing.leading_zeros64, trailing_zeros=hashing.trailing_zeros64,
        )
    return _PY_TICK[rules]


def liquid_layers(world) -> np.ndarray:
    """The (3, H, W) view of the water, oil and lava layers, indexed by fluid id."""
    a = FLUID_LAYERS[WATER]
    return world.cells[a : a + 3]


def run(ctx) -> int:
    """The liquids pass: one tick of water, oil and lava (``passes.TickContext``)."""
    sim = ctx.sim
    wd = sim.world
    mark = sim.scratch.get("liquids_mark")
    if mark is None or mark.shape[0] != wd.width:
        mark = np.zeros(wd.width, np.int64)
        sim.scratch["liquids_mark"] = mark
    fn = tick_function(sim.classic, sim.engine)
    rs = RS.rows_of(ctx)
    pressured = 0
    if sim.rules == "pressure":
        # Pressure for every liquid, weighed by density, before the ordinary rules, as the
        # water pass's pressure tick does for water (simulation/pressure_liquids.py).  It reads
        # only the rock and the liquids and never the tick: after a pass that moved nothing it
        # is skipped (exactly) until some row is written.  It does not log the rows it writes,
        # so a pass that moved anything stamps every row's liquids (exact, and a moving body
        # keeps the liquids pass awake anyway).
        base = rs.begin_pass()
        # The verdict lives with the row clock it is stamped in (a pass run by itself gets a
        # throwaway clock, and with it no verdict).
        quiet = rs.seen_for("liquids.pressure")  # [0]: stamp of a pass that moved nothing
        if quiet[0] < 0 or max(int(rs.wl.max()), int(rs.wm.max())) >= quiet[0]:
            pressured = pressure_liquids.run(sim)
            if pressured:
                rs.wl[:] = base + 1
                rs.stats[0] += wd.height
            quiet[0] = base + 1 if pressured == 0 else -1
    return pressured + int(fn(wd.mat, liquid_layers(wd), wd.flags, sim._solid, VISC_TABLE,
                              sim.seed32, ctx.tick, mark, rs.wm, rs.wl, rs.seen_for("liquids"),
                              rs.begin_pass(), rs.stats))


