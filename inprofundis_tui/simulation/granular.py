"""Falling solids (SPEC section 7): sand and boulders fall, sink through fluids, pile and roll.

One in-place scan per tick, like the water kernel's: rows from the bottom up (a falling solid
lands in a row already processed, so it moves at most one row a tick), each row left-to-right
or right-to-left alternating with (row + tick).  Solids only ever move down a row (straight or
diagonally), never within their row, so no nocalc marks are needed.

Open cells are air, moss and fire (``SOLID`` is 0).  Rule for one sand or boulder cell:
1. The cell below is open: FALL into it.
2. Else (below is a solid; the world's floor stops it too):
   - sand slides diagonally down-left or down-right when both the cell beside it and the cell
     below that are open (Powder Toy style; both sides possible: the hash picks).  So a grain
     on top of a column slides exactly when a neighbouring column is at least 2 cells lower:
     at rest, neighbouring columns of a pile differ by at most one cell;
   - a boulder on a BOULDER rolls off the same way (Boulder Dash, in one diagonal step).  A
     boulder on sand, dirt, rock or the player stays put (sand is soft; the player holds it).
3. Moving is a SWAP: the solid enters the target cell and everything fluid the target held --
   every liquid and every gas -- moves up (or up and across) into the cell it left, which held
   nothing (it was solid), so there is always room and nothing is lost.  Sinking through
   water is the same swap: the water is pushed up.  Moss and fire in the target are crushed
   and smothered: the cell left behind is air (they are materials, not fluids: no ledger).
   The liquids' flow-direction bits (flags 1, 2) travel with the liquid; the solid carries its
   own flags and timer; the cell left behind gets timer 0.

Momentum: flags bit 2 (``FALLING`` = 4) marks a solid that moved this tick.  A solid that
was moving and finds a solid cell below it has landed: the pass appends ``(x, y, material)``
of the cell it hit to ``sim.hits`` (a player underneath is never overwritten -- PLAYER is solid
-- so the game can crush the player from the report).  The floor border is no cell: no report.

Why it comes to rest: every move lowers one solid by one row, and nothing ever raises a solid,
so the sum over solids of their heights is a bounded integer that every move lowers.  Together
with the liquids: count a solid as heavier than a full cell of liquid (weight 9 against 8
units): a move lowers the solid one row and raises at most one cell's liquid one row, so the
weighted height sum still drops, and the gas it pushes up is gas going where it rises anyway.

Returned value: the number of writes to ``mat`` and the fluid layers (wakes the water kernel).
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import hashing
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import FLUID_LAYERS, GAS_LAYERS, LAYER_INDEX, LIQUID_LAYERS
from inprofundis_tui.simulation import rowsleep as RS
from inprofundis_tui.core.hashjit import PY_HASH, hash_at, hash_key, leading_zeros, trailing_zeros
from inprofundis_tui.core.jitconfig import kernel, rebind

AIR = M.AIR
BOULDER = M.BOULDER
FALLS_SAND = M.FALLS_SAND
FLAGS_LAYER = LAYER_INDEX["flags"]
TIMER_LAYER = LAYER_INDEX["timer"]
LIQ_LO, LIQ_HI = min(LIQUID_LAYERS), max(LIQUID_LAYERS) + 1
GAS_LO, GAS_HI = min(GAS_LAYERS), max(GAS_LAYERS) + 1
assert tuple(LIQUID_LAYERS) == tuple(range(LIQ_LO, LIQ_HI)), "liquid layers must be contiguous"
assert tuple(GAS_LAYERS) == tuple(range(GAS_LO, GAS_HI)), "gas layers must be contiguous"
assert len(FLUID_LAYERS) == len(LIQUID_LAYERS) + len(GAS_LAYERS)
assert {int(m) for m in np.nonzero(M.FALLS)[0]} == {M.SAND, M.BOULDER}, "word skip looks for these"

FALLING = 4  # flags bit 2: moved this tick (granular owns it)
DIR_BITS = 3  # flags bits 0, 1: the liquids' flow direction
PURPOSE_SIDE = 30  # which way to slide or roll when both sides are free

# Word skip: which bytes of an int64 word of eight material ids equal k.  Ids are < 16, so
# (word ^ k*LOW) + 0x0F.. carries into a byte's bit 4 exactly when that byte differs from k,
# never across bytes, and stays >= 0: the same bits in numba int64 and plain Python ints.
assert M.NCELL <= 16, "the word skip packs material ids in nibbles"
_LOW = 0x0101010101010101
_NIB = 0x0F * _LOW
_BIT4 = 0x10 * _LOW
PAT_SAND = M.SAND * _LOW
PAT_BOULDER = M.BOULDER * _LOW


def granular_tick(cells, solid, falls, seed, tick, hits, out, wm, wl, wg, seen, base, stats):
    """Advance sand and boulders by one tick, in place.

    cells: uint8 (L, H, W) every layer.  solid, falls: uint8 per material id.
    hits: int64 (>= H*W,) scratch; out: int64 (2,) scratch.  On return out[0] = number of
    impacts written to hits[:out[0]], each ((y * W + x) * 16 + material) of the cell hit.
    wm, wl, wg, seen, base, stats: the lasting row sleep (``rowsleep``): row y reads only the
    materials of rows y and y+1 and its solids' own flag bit, so it is skipped while seen[y]
    is newer than wm of both (flowing liquid and gas around resting sand never wake it, nor
    fires counting down: a timer written alone stamps wt, and a solid carries its timer
    without reading it); a move stamps wm of both rows (timers included), and wl / wg when
    the swap carried liquid / gas.
    Returns the number of writes to mat and the fluid layers.
    """
    mat = cells[0]
    flags = cells[FLAGS_LAYER]
    timer = cells[TIMER_LAYER]
    H = mat.shape[0]
    W = mat.shape[1]
    nwords = W >> 3
    nwall = (W + 7) >> 3
    key = hash_key(seed, tick)
    writes = 0
    nh = 0
    occ = np.zeros(nwall + 1, np.int64)  # a row's words holding falling solids (indices)
    for y in range(H - 1, -1, -1):
        now = base + H - y  # this row's visit stamp (rows visited bottom-up)
        has_below = y + 1 < H
        sy = seen[y]
        if sy > wm[y] and (not has_below or sy > wm[y + 1]):
            continue  # asleep: nothing it reads was written since it last did nothing
        seen[y] = now
        mr = mat[y]
        fr = flags[y]
        m64 = mat[y, : nwords * 8].view(np.int64)
        # The whole row first, branch-free (vectorised): no sand, no boulder -> nothing to do.
        # (as a branch-free compaction: the words holding sand or boulders, in order; the word
        # loop below visits only these -- nothing enters row y while it is scanned)
        nocc = 0
        for ob in range(0, nwords, 32):  # 32 words a block: a bit mask, then its set bits
            oe = ob + 32 if ob + 32 < nwords else nwords
            obits = 0
            for k in range(ob, oe):
                v = m64[k]
                hit = (~((v ^ PAT_SAND) + _NIB) | ~((v ^ PAT_BOULDER) + _NIB)) & _BIT4
                obits |= (1 if hit != 0 else 0) << (k - ob)
            while obits != 0:
                occ[nocc] = ob + trailing_zeros(obits)
                nocc += 1
                obits &= obits - 1
        tailf = 0
        for xx in range(nwords * 8, W):
            tailf |= falls[mr[xx]]
        if tailf != 0:
            occ[nocc] = nwords
            nocc += 1
        if nocc == 0:
            continue
        wrote = 0  # bit 0: row y's solids, 1: both rows' solids, 2: liquids moved, 3: gases
        rtl = ((y + tick) & 1) == 1
        for wi in range(nocc):
            wj = occ[nocc - 1 - wi] if rtl else occ[wi]
            x0 = 8 * wj
            x1 = x0 + 8 if x0 + 8 < W else W
            # Visit only the sand and boulder cells of the word, in scan order: exactly the
            # cells a full scan would move (nothing enters row y while it is scanned).
            if wj < nwords:
                v = int(m64[wj])
                a = (v ^ PAT_SAND) + _NIB  # a byte's bit 4 is clear iff it was SAND
                b = (v ^ PAT_BOULDER) + _NIB
                nz = ((~a | ~b) & _BIT4) >> 4
                if nz == 0:
                    continue  # no sand, no boulder in these eight cells
            else:
                nz = 0
                for xx in range(x0, x1):
                    if falls[mr[xx]] != 0:
                        nz = nz | (1 << (8 * (xx - x0)))
            while nz != 0:
                if rtl:
                    bpos = 63 - leading_zeros(nz)
                    nz = nz ^ (1 << bpos)
                else:
                    bpos = trailing_zeros(nz)
                    nz = nz & (nz - 1)
                x = x0 + (bpos >> 3)
                m = int(mr[x])
                fk = int(falls[m])
                f = int(fr[x])
                tm = timer[y, x]  # read early: a move carries it, and its miss overlaps the rule
                tx = -1
                if has_below:
                    mb = int(mat[y + 1, x])
                    if solid[mb] == 0:
                        tx = x  # 1. fall (or sink)
                    else:
                        if (f & FALLING) != 0:  # landed: report what it hit
                            hits[nh] = ((y + 1) * W + x) * 16 + mb
                            nh += 1
                        if fk == FALLS_SAND or mb == BOULDER:  # 2. slide / roll
                            okl = x > 0 and solid[mr[x - 1]] == 0 and solid[mat[y + 1, x - 1]] == 0
                            okr = (x + 1 < W and solid[mr[x + 1]] == 0
                                   and solid[mat[y + 1, x + 1]] == 0)
                            if okl and okr:
                                if (hash_at(key, x, y, PURPOSE_SIDE) & 1) == 1:
                                    tx = x + 1
                                else:
                                    tx = x - 1
                            elif okl:
                                tx = x - 1
                            elif okr:
                                tx = x + 1
                if tx < 0:
                    if (f & FALLING) != 0:
                        fr[x] = f & ~FALLING  # at rest now
                        wrote |= 1
                    continue
                # 3. swap with the target: its fluids move up into the cell left behind.
                ty = y + 1
                lq = 0
                for k in range(LIQ_LO, LIQ_HI):
                    v = cells[k, ty, tx]
                    lq |= v
                    cells[k, y, x] = v
                    cells[k, ty, tx] = 0
                gq = 0
                for k in range(GAS_LO, GAS_HI):
                    v = cells[k, ty, tx]
                    gq |= v
                    cells[k, y, x] = v
                    cells[k, ty, tx] = 0
                if lq != 0:
                    wrote |= 4
                if gq != 0:
                    wrote |= 8
                mat[ty, tx] = m
                mr[x] = AIR
                fr[x] = int(flags[ty, tx]) & DIR_BITS
                flags[ty, tx] = (f & ~DIR_BITS) | FALLING
                timer[ty, tx] = tm
                timer[y, x] = 0
                writes += 2
                wrote |= 3
        if wrote != 0:
            stats[0] += 1
            wm[y] = now
            if (wrote & 2) != 0:
                wm[y + 1] = now
            if (wrote & 4) != 0:  # the liquids of a target came up
                wl[y] = now
                wl[y + 1] = now
            if (wrote & 8) != 0:
                wg[y] = now
                wg[y + 1] = now
    out[0] = nh
    return writes


granular_tick_jit = kernel(granular_tick)
#: The python engine: the same source, its hash bound to the plain-Python twin.
granular_tick_py = rebind(granular_tick, "granular_tick_py", **PY_HASH,
                          leading_zeros=hashing.leading_zeros64,
                          trailing_zeros=hashing.trailing_zeros64)


def run(ctx) -> int:
    """The pipeline's falling-solids pass: one tick; impacts are appended to ``sim.hits``."""
    sim = ctx.sim
    wd = sim.world
    n = wd.width * wd.height
    hits = sim.scratch.get("granular.hits")
    if hits is None or hits.shape[0] < n:
        # At most one impact per cell and tick; np.empty leaves untouched pages unallocated.
        hits = sim.scratch["granular.hits"] = np.empty(n, np.int64)
        sim.scratch["granular.out"] = np.zeros(2, np.int64)
    out = sim.scratch["granular.out"]
    fn = granular_tick_jit if sim.engine == "numba" else granular_tick_py
    rs = RS.rows_of(ctx)
    writes = int(fn(wd.cells, sim._solid, M.FALLS, sim.seed32, ctx.tick, hits, out, rs.wm,
                    rs.wl, rs.wg, rs.seen_for("granular"), rs.begin_pass(), rs.stats))
    nh = int(out[0])
    if nh:
        h = hits[:nh]
        cell = h >> 4
        ys, xs = np.divmod(cell, wd.width)
        sim.hits.extend(zip(xs.tolist(), ys.tolist(), (h & 15).tolist()))
    return writes
