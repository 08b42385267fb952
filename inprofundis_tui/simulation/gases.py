"""Gases (SPEC section 7): steam and cave gas rise, spread under ceilings, steam condenses.

Both gases are whole units 0..8 per cell in their own layers (``steam``, ``gas``); the gases of
a cell total at most 8 units, a capacity SEPARATE from the liquids' (gas is the cell's air
space: it bubbles up through liquid, so liquid never blocks it and this pass never reads the
liquid layers except to find room for condensed water).  Only solids block gas.

One in-place scan per tick, the mirror image of the water kernel (SPEC section 5 with height
inverted):
- rows are visited from the TOP down, so a rising unit lands in a row already processed this
  tick and moves at most one row a tick;
- within a row the scan runs left-to-right or right-to-left, alternating with (row + tick);
- a cell that received gas sideways this tick is *nocalc* (a per-row stamp in ``mark``).

Rule for one cell holding s steam + g gas (t = s + g units), in this order:
1. Condense (steam only): each steam unit turns into one water unit with chance
   ``CONDENSE_CHANCE`` in 256 this tick -- one byte of ``hash5(seed, tick, x, y, PURPOSE)``
   per unit -- as far as the cell has liquid room (8 minus its water, oil and lava); units
   without room wait.  Recorded in the ledger (steam destroyed, water created).
2. Rise: the cell above is open and its gases total less than 8: as much as fits moves up,
   steam first (the lighter gas).  Whatever does not fit goes on to step 3.
3. The cell above is solid, the top border, or full of gas: spread sideways under it, exactly
   as the water kernel's ``level`` rules spread water over a floor: only down a gradient of at
   least 2 units (one unit at a time to the lower side, ties by the hash), else the plateau
   transfer (one unit from level t across a run of *capped* cells at t-1 -- cells whose
   above is blocked -- to a hole at <= t-2, or to an uncapped cell at <= t-1, whose gas rises
   away).  Units move steam first; the left side is served before the right.
   Ties use the hash, not the liquids' flow flags (those belong to the liquids of the cell).

Why it comes to rest (the water argument, height inverted).  Ignoring condensation (which only
ever lowers the finite steam total, so it happens finitely often), every move strictly
decreases the pair (sum over units of their height above the world's top row's ceiling, sum
of squared cell totals) in lexicographic order: rising lowers the first term; a sideways unit
from total t to a neighbour at n <= t-2 changes the sum of squares by 2(n - t + 1) < 0, and so
does a plateau transfer to a hole at <= t-2.  The one exception, a transfer to an *uncapped*
cell at t-1 (sum of squares unchanged), leaves gas under an open, non-full cell, so that
cell's next move is a rise (strict) unless a strict move filled the cell above first.  No state
repeats and the pair is a bounded integer, so gas comes to rest.  At rest every gas unit sits
under a solid or a full gas cell -- in a closed space, gas gathers under the ceiling -- and
along each capped run the totals differ by at most one unit.  (With several passes: falling
solids only ever push gas up, and liquids never touch it, so the argument holds per tick.)

Returned value: the number of writes to the liquid layers (condensation), which wakes the
water kernel; gas moves write no liquid.

How the scan is made (pure speed, bit-identical; ``tests/test_gases_scan.py`` checks it against
the naive reference).  Each awake row first makes, branch-free, the list of its words holding
gas, of its cells holding gas and of those holding steam; then draws every steam cell's
condensation rolls in a loop of its own (a mask of the units whose byte is under the chance:
the hash, four mixing rounds a cell, cost a third of the pass when drawn in the scan
between its unpredictable branches); then visits the listed cells in scan order.  Flat
views with masked indices (as in ``water.py``).  Measured on the bench's "cave with every
material, flowing" at 1024x512 (``bench.scenes.with_every_material``: ~36-40k gas cells and
~21k steam cells a tick, every row awake), in one process against the previous kernel on the
same states, interleaved, medians of 3 x 47 ticks (``python tests/ab_passes.py --passes
gases,granular,fire,growth --rules level --repeats 3``, load average 3.8 on 2 cores):
level 1.62 -> 1.18 ms a tick (1.38x), pressure 1.53 -> 1.12 ms (1.37x).  Of the 1.07 ms
left (level, the same way with parts cut out): 0.46 the lists and rolls (of which ~0.13 the
word scan, ~0.15 the hash), 0.05 visiting, 0.27 condensing and rising, 0.3 spreading.  Tried
and dropped, measured: a branch-free rise (4-5% slower than the branches), both lists made
from the words (7% slower than deriving the steam list from the gas list), rows' words
read from one view of the layer (no gain), the hash's first round made once a column a tick
(8% slower), the rolls stored straight into the per-cell masks (10% slower than a list, then
a scatter).
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.hashjit import (
    PY_HASH,
    hash_at,
    hash_cell,
    hash_key,
    hash_purpose,
)
from inprofundis_tui.core.jitconfig import kernel, rebind
from inprofundis_tui.simulation import rowsleep as RS

CAP = M.CAPACITY
STEAM = M.STEAM
WATER = M.WATER
PURPOSE_TIE = 20  # sideways ties
PURPOSE_CONDENSE = 21  # steam units 0-3 of a cell (one hash byte each)
PURPOSE_CONDENSE_MORE = 22  # steam units 4-7
#: Chance in 256 per tick that one steam unit condenses (mean life 128 ticks where it can).
CONDENSE_CHANCE = 2
LOW_BITS = 0x0101010101010101
# The branch-free roll count: four bytes of a 32-bit hash at a time.  Every value stays below
# 2**33, so numba's int64 and Python's ints give the same bits.
assert 0 < CONDENSE_CHANCE <= 128
LOW4 = 0x01010101
HIGH4 = 0x80808080
CHANCE4 = CONDENSE_CHANCE * LOW4
#: (bits 0, 8, 16, 24) * PACK4 puts them at bits 21-24, no two terms meeting (< 2**46).
PACK4 = 1 | (1 << 7) | (1 << 14) | (1 << 21)
IDX = 0x7FFFFFFF  # (worlds hold < 2**31 cells)


def gas_tick(mat, steam, gas, water, oil, lava, solid, seed, tick, mark, ledger, wm, wl, wg,
             seen, base, stats):
    """Advance steam and gas by one tick, in place; returns the writes to liquid layers.

    mat, steam, gas, water, oil, lava: uint8 (H, W).  solid: uint8 per material id.
    mark: int64 (W,) scratch.  ledger: int64 (NFLUID, 2) (created, destroyed), added to.
    wm, wl, wg, seen, base, stats: the lasting row sleep (``rowsleep``).  Row y reads the rock
    and gases of rows y-1 and y and the liquids of row y (room to condense), so it is skipped
    while seen[y] is newer than those stamps.  A row holding steam is *pending* (seen -1): its
    steam rolls to condense every tick, and a roll may succeed on a later tick.
    """
    H = steam.shape[0]
    W = steam.shape[1]
    nwords = W >> 3
    tail0 = nwords * 8  # the first cell after the row's whole words
    key = hash_key(seed, tick)
    writes = 0
    for i in range(W):
        mark[i] = 0
    occ = np.zeros(nwords + 1, np.int64)  # a row's words holding gas (indices)
    cx = np.zeros(W + 8, np.int64)  # a row's cells holding gas, left to right
    sx = np.zeros(W + 8, np.int64)  # a row's cells holding steam, left to right
    rl = np.zeros(W + 8, np.int64)  # the roll masks of sx's cells
    cm = np.zeros(W, np.int64)  # the roll mask of each cell of sx (others: stale, unread)
    # Flat views: cell (y, x) is y * W + x (fewer arrays in the hot loop -- each array's
    # pointer and size spill out of registers -- and no row views to make a row), indices
    # masked with IDX where numba would otherwise emit negative-index wraparound code.
    sf = steam.reshape(H * W)
    gf = gas.reshape(H * W)
    mf = mat.reshape(H * W)
    wf = water.reshape(H * W)
    of = oil.reshape(H * W)
    lf = lava.reshape(H * W)
    stamp = 0
    for y in range(H):
        stamp += 1
        now = base + 1 + y  # this row's visit stamp (rows visited top-down)
        has_above = y > 0
        sy = seen[y]
        if sy > wm[y] and sy > wl[y] and sy > wg[y] and (
                not has_above or (sy > wm[y - 1] and sy > wg[y - 1])):
            continue  # asleep: nothing it reads was written since it last did nothing
        seen[y] = now
        r0 = (y * W) & IDX  # row y in the flat views
        ra = ((y - 1) * W if has_above else r0) & IDX  # the row above (row y on the top
        # row, where has_above guards every use)
        s64 = steam[y, :tail0].view(np.int64)
        g64 = gas[y, :tail0].view(np.int64)
        # The cells to visit, as lists made branch-free (compactions: each candidate is
        # written, the count advances by its test).  First the words holding gas, then their
        # cells holding gas (cx), then those of cx holding steam (sx), left to right.  They
        # are exactly the cells a full scan would process: a cell of this row gains gas
        # before its turn only sideways, which marks it nocalc, and loses gas only at its
        # own turn.
        nocc = 0
        for k in range(nwords):
            occ[nocc & IDX] = k
            nocc += 1 if (s64[k] | g64[k]) != 0 else 0
        ncl = 0
        nsl = 0
        for i in range(nocc):
            k = occ[i] & IDX
            x0 = 8 * k
            # bit j: cell x0 + j holds gas; amounts <= 8 fold into bit 0 of their byte, then
            # the eight bytes' bits 0 into bits 0-7 (right shifts only: no int64 product
            # wraps, so uncompiled runs have nothing to warn of)
            wv = int(s64[k] | g64[k])
            gb = wv | (wv >> 1)
            gb = (gb | (gb >> 2)) & LOW_BITS
            gb = gb | (gb >> 7)
            gb = gb | (gb >> 14)
            gb = (gb | (gb >> 28)) & 0xFF
            for j in range(8):
                cx[ncl & IDX] = x0 + j
                ncl += (gb >> j) & 1
        for x in range(tail0, W):
            cx[ncl & IDX] = x
            ncl += 1 if (sf[r0 + x] | gf[r0 + x]) != 0 else 0
        for i in range(ncl):
            x = cx[i] & IDX
            sx[nsl & IDX] = x
            nsl += 1 if sf[(r0 + x) & IDX] != 0 else 0
        if ncl == 0:
            continue
        # -- 1. the condensation rolls of every steam cell, before the scan, in a loop of
        # nothing else (no branch between the cells' hashes; drawn in the scan, between its
        # unpredictable branches, the hash cost a third of the pass).  Bit k of a cell's
        # mask: unit k's roll is under the chance -- units 0-3 roll the bytes of one hash,
        # units 4-7 those of another; bit 7 of a byte of ``lt`` is set iff that byte < the
        # chance, and PACK4 gathers the four bits 7 into bits 0-3.  A cell
        # rolls only at its own turn (or never, if nocalc), with the steam it held when the
        # row began -- the steam its turn sees -- so the mask is the rule's draw exactly.
        for i in range(nsl):
            x = sx[i] & IDX
            hc = hash_cell(key, x, y)
            lo = hash_purpose(hc, PURPOSE_CONDENSE)
            hi = hash_purpose(hc, PURPOSE_CONDENSE_MORE)
            ltl = (~(((lo | HIGH4) - CHANCE4) | lo) & HIGH4) >> 7
            lth = (~(((hi | HIGH4) - CHANCE4) | hi) & HIGH4) >> 7
            rl[i] = (((ltl * PACK4) >> 21) & 15) | ((((lth * PACK4) >> 21) & 15) << 4)
        for i in range(nsl):
            cm[sx[i] & IDX] = rl[i]
        wrote = 0  # bit 0: row y's gases, bit 1: the row above's, bit 2: row y's water
        steamy = 0  # nonzero: a steam cell rolled (its row stays pending)
        rtl = ((y + tick) & 1) == 1
        for ii in range(ncl):
            x = (cx[ncl - 1 - ii] if rtl else cx[ii]) & IDX
            p = (r0 + x) & IDX  # the cell, and the one above it, in the flat views
            q = (ra + x) & IDX
            if mark[x] == stamp:
                continue  # nocalc: received gas this tick
            s = int(sf[p])
            g = int(gf[p])
            steamy |= s
            # The units that condense: the rolls of units 0..s-1 under the chance, as far as
            # liquid room goes (the cell's liquids are read only then: a steam cell always
            # rolls, so its row is pending even while the cell has no room -- exact either
            # way: pending only keeps a row awake).  Units without room wait.
            hit = int(cm[x]) & ((1 << s) - 1)  # (s == 0: nothing, whatever cm holds)
            if hit != 0:
                c = hit - ((hit >> 1) & 0x55)  # the count of set bits
                c = (c & 0x33) + ((c >> 2) & 0x33)
                c = (c + (c >> 4)) & 0x0F
                room = CAP - int(wf[p]) - int(of[p]) - int(lf[p])
                c = c if c < room else room  # the rest waits for room
                if c > 0:
                    s -= c
                    sf[p] = s
                    wf[p] = int(wf[p]) + c
                    ledger[STEAM, 1] += c
                    ledger[WATER, 0] += c
                    writes += 1
                    wrote |= 5
                    if s + g == 0:
                        continue

            # -- 2. rise into the cell above, as much as fits, steam first.
            if has_above and solid[mf[q]] == 0:
                room = CAP - int(sf[q]) - int(gf[q])
                if room > 0:
                    ms = s if s < room else room
                    mg = g if g < room - ms else room - ms
                    sf[q] = int(sf[q]) + ms
                    gf[q] = int(gf[q]) + mg
                    s -= ms
                    g -= mg
                    sf[p] = s
                    gf[p] = g
                    wrote |= 3
                    if s + g == 0:
                        continue

            # -- 3. capped: spread sideways (open cells only), level-style.
            t = s + g
            lv = 99  # 99: blocked (solid or the border)
            if x > 0:
                pl = (p - 1) & IDX
                lv = int(sf[pl]) + int(gf[pl])
                if (lv == 0) & (solid[mf[pl]] != 0):
                    lv = 99
            rv = 99
            if x + 1 < W:
                rv = int(sf[p + 1]) + int(gf[p + 1])
                if (rv == 0) & (solid[mf[p + 1]] != 0):
                    rv = 99
            if t - lv < 2 and t - rv < 2:
                # Plateau transfer (module doc).  The scan stops at a solid, at a cell
                # not at t-1, and at a cell that received gas this tick.
                hl = -1
                hr = -1
                for d in (-1, 1):
                    if (rv if d == 1 else lv) != t - 1:
                        continue
                    hole = -1
                    k = x + d
                    while 0 <= k < W:
                        pk = (r0 + k) & IDX
                        qk = (ra + k) & IDX
                        tk = int(sf[pk]) + int(gf[pk])
                        if tk == 0 and solid[mf[pk]] != 0:
                            break
                        if tk <= t - 2:
                            hole = k
                            break
                        if tk != t - 1:
                            break
                        if mark[k & IDX] == stamp:
                            break
                        if has_above and solid[mf[qk]] == 0 and int(sf[qk]) + int(gf[qk]) < CAP:
                            hole = k  # uncapped: its gas rises away
                            break
                        k += d
                    if d == 1:
                        hr = hole
                    else:
                        hl = hole
                if hl < 0 and hr < 0:
                    continue
                if hl >= 0 and hr >= 0:
                    go_right = (hash_at(key, x, y, PURPOSE_TIE) & 1) == 1
                else:
                    go_right = hr >= 0
                h = (hr if go_right else hl) & IDX
                ph = (r0 + h) & IDX
                if s > 0:
                    sf[p] = s - 1
                    sf[ph] = int(sf[ph]) + 1
                else:
                    gf[p] = g - 1
                    gf[ph] = int(gf[ph]) + 1
                mark[h] = stamp
                wrote |= 1
                continue

            # One unit at a time to the lower side that can take it (gradient >= 2); with
            # one side only, the count has a closed form: each unit narrows the gap by 2.
            gl = 0
            gright = 0
            cl = t - lv >= 2
            cr = t - rv >= 2
            if cl and not cr:
                gl = (t - lv) // 2
            elif cr and not cl:
                gright = (t - rv) // 2
            else:
                pref_known = False
                pref_right = False
                tt = t
                a = lv
                b = rv
                while True:
                    cl = tt - a >= 2
                    cr = tt - b >= 2
                    if cl and cr:
                        if a < b:
                            cr = False
                        elif b < a:
                            cl = False
                        else:
                            if not pref_known:
                                pref_right = (hash_at(key, x, y, PURPOSE_TIE) & 1) == 1
                                pref_known = True
                            if pref_right:
                                cl = False
                            else:
                                cr = False
                    if cl:
                        a += 1
                        gl += 1
                        tt -= 1
                    elif cr:
                        b += 1
                        gright += 1
                        tt -= 1
                    else:
                        break
            # Steam first, the left side first.
            ls = s if s < gl else gl
            s -= ls
            lg = gl - ls
            g -= lg
            rs = s if s < gright else gright
            s -= rs
            rg = gright - rs
            g -= rg
            sf[p] = s
            gf[p] = g
            if gl > 0:
                pl = (p - 1) & IDX
                sf[pl] = int(sf[pl]) + ls
                gf[pl] = int(gf[pl]) + lg
                mark[(x - 1) & IDX] = stamp
            if gright > 0:
                sf[p + 1] = int(sf[p + 1]) + rs
                gf[p + 1] = int(gf[p + 1]) + rg
                mark[x + 1] = stamp
            if gl + gright > 0:
                wrote |= 1
        if wrote != 0:
            stats[0] += 1
            wg[y] = now
            if (wrote & 2) != 0:
                wg[y - 1] = now
            if (wrote & 4) != 0:
                wl[y] = now
        if steamy != 0:
            stats[1] += 1
            seen[y] = -1  # a roll that failed may succeed later: keep visiting
    return writes


#: ``int`` is int64 in the compiled loop: numba's int() of a uint8 is a uint64, which mixed with
#: int64 arithmetic becomes float64 (small values: the same numbers either way).
gas_tick_jit = kernel(rebind(gas_tick, "gas_tick_i64", int=np.int64))
#: The python engine: the same source, its hash bound to the plain-Python twin.
gas_tick_py = rebind(gas_tick, "gas_tick_py", **PY_HASH)


def run(ctx) -> int:
    """The pipeline's gas pass: one tick of steam and gas (see the module doc)."""
    sim = ctx.sim
    wd = sim.world
    mark = sim.scratch.get("gases.mark")
    if mark is None or mark.shape[0] != wd.width:
        mark = sim.scratch["gases.mark"] = np.zeros(wd.width, np.int64)
    fn = gas_tick_jit if sim.engine == "numba" else gas_tick_py
    rs = RS.rows_of(ctx)
    return int(fn(wd.mat, wd.steam, wd.gas, wd.water, wd.oil, wd.lava, sim._solid, sim.seed32,
                  ctx.tick, mark, sim.ledger, rs.wm, rs.wl, rs.wg, rs.seen_for("gases"),
                  rs.begin_pass(), rs.stats))
