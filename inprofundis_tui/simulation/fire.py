"""Fire and lava: burning, spreading, dousing, lava igniting fuel, lava + water -> rock + steam.

A BUFFERED pass, by two-phase mark-then-apply: every decision reads the world as it was at the
start of the pass, so the scan order can never matter (and no full snapshot is copied).

1. *Mark.*  Sources are fire cells and cells holding lava.  Each source and its 4-neighbours
   become candidates (deduplicated by ``plane``, which holds candidate index + 1).  For each
   candidate the facts its fate needs from its neighbours are read from the untouched world
   and kept as bits (``facts``): touches water, touches lava, touches a fire that water puts
   out, ignites this tick.  Then the gas chain (below) is flooded, also from the untouched
   world.
2. *Apply.*  Each candidate cell is rewritten from its own values and its fact bits.  A cell
   writes only itself, and its own values are changed by nobody else, so phase 2 too is the
   same in any order.

The rules, for one cell C at the start of the pass ("touches" = in C itself or an open
4-neighbour; a roll is ``hash5(seed, tick, x, y, PURPOSE_IGNITE + k) & 255`` for the source in
direction k = 0 self, 1 up, 2 right, 3 down, 4 left):

- **Lava + water.**  C holds lava and touches water:
  if C holds nothing but lava (no water, oil, steam or gas), C turns to ROCK and all its lava is
  destroyed (so no fluid ever needs pushing out of a new rock); otherwise one lava unit of C is
  destroyed (the reaction cannot make rock yet and waits, unit by unit).
- **Boiling.**  C holds water, touches lava or a fire that water puts out (C itself burning, or
  a 4-neighbour fire holding no oil or gas), and its gases total < 8: one water unit becomes
  one steam unit in C.  (No gas room: it waits.)  Burning oil on a pool does not boil the pool.
- **Fire.**  C is FIRE.  It goes out (air, timer 0) if C holds water, or holds no oil or gas
  and touches water.  Otherwise it eats one unit of its gas (first) or oil (destroyed); its
  timer counts down, held at 1 on a tick it ate fuel, and at 0 the fire is out (air).  A FIRE
  cell whose timer is already 0 is a *torch* (a level file's ``*``): it eats fuel like any fire
  but only water puts it out.  Fires this pass lights always start with a timer >= 1.
- **Ignition.**  C is wood or moss, or an open cell holding oil or gas, holds no water and is not
  burning: for each source touching it (fire in a 4-neighbour, lava in a 4-neighbour or in C)
  one roll; it ignites if any roll < its chance (FUEL of wood/moss, FLAMMABLE of oil/gas: the
  largest that applies).  It becomes FIRE with timer BURN (wood, moss) or FLUID_BURN.
- **Gas chain.**  Burning gas spreads instantly through its pocket: every open cell holding gas
  and no water that is 4-connected, through such cells, to a cell that burns gas this tick (a
  fire holding gas, or a cell just ignited that holds gas) ignites in the same tick -- an
  explosion.  The flood is a connected component of the start state, so order-free too.
- Priority within one cell: rock > (boiling, then fire or ignition).

Every unit made or used up goes into ``ledger[fluid] = (created, destroyed)`` here and only
here.  Rows of sources sleep (``simulation/rowsleep.py``): a row whose sources' candidates
changed nothing and rolled nothing, and none of whose inputs (rows y-2..y+2) was written since,
is skipped across ticks and calls.  A candidate that rolls -- a chance to ignite, which may
succeed on a later tick -- keeps every source row that reaches it awake, so a failed roll never
lets pending work go to sleep (the always-awake oracle tests compare).  The gas chain needs no
care: it starts only from cells that burn gas this tick (writes), and a cell it floods is a
write too.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.hashjit import PY_HASH, hash_cell, hash_key, hash_purpose
from inprofundis_tui.core.jitconfig import kernel, rebind
from inprofundis_tui.core.world import LAYER_INDEX
from inprofundis_tui.simulation import bytescan
from inprofundis_tui.simulation import rowsleep as RS

L_MAT = LAYER_INDEX["mat"]
L_WATER = LAYER_INDEX["water"]
L_OIL = LAYER_INDEX["oil"]
L_LAVA = LAYER_INDEX["lava"]
L_STEAM = LAYER_INDEX["steam"]
L_GAS = LAYER_INDEX["gas"]
L_FLAGS = LAYER_INDEX["flags"]
DRY_KEEP = 0xFF ^ (3 | (3 << 6))  # flags bits a cell keeps when its liquids are gone
L_TIMER = LAYER_INDEX["timer"]

AIR = M.AIR
ROCK = M.ROCK
WOOD = M.WOOD
MOSS = M.MOSS
FIRE = M.FIRE
WATER = M.WATER
OIL = M.OIL
LAVA = M.LAVA
STEAM = M.STEAM
GAS = M.GAS
CAP = M.CAPACITY
FIRE_WORD = bytescan.repeat(FIRE)

PURPOSE_IGNITE = 40  # + direction 0..4 (fire's purposes are 40-49)
FLUID_BURN = 1  # timer of a fire lit on oil or gas alone (it burns on while fuel is left)

# fact bits of a candidate
T_WATER = 1  # water in the cell or an open 4-neighbour
T_LAVA = 2  # lava in the cell or an open 4-neighbour
T_DOUSE = 4  # the cell burns, or a 4-neighbour fire holds no oil/gas (water puts it out)
IGNITE = 8
FLOODED = 16  # visited by the gas chain
ROLLED = 32  # a chance to ignite was rolled (failed rolls may succeed later: pending)
# Which bytes of an int64 word of eight material ids equal FIRE (as in ``granular``): ids are
# < 16, so (word ^ FIRE_WORD) + NIB carries into a byte's bit 4 exactly when that byte is not
# FIRE, never across bytes, and stays >= 0 (the same bits in numba and plain Python).
assert M.NCELL <= 16
NIB = 0x0F * bytescan.LOW
BIT4 = 0x10 * bytescan.LOW


def fire_tick(cells, solid, fuel, burn, flammable, seed, tick, plane, cand, facts, stack,
              ledger, wm, wl, wg, wt, seen, base, stats):
    """One tick of fire and lava reactions, in place.  Returns the number of cells whose
    material or liquids it changed.

    wm, wl, wg, wt, seen, base, stats: the lasting row sleep (``rowsleep``).  A row's
    *sources* (fire and lava cells) make candidates in rows y-1..y+1 whose fate reads rows
    y-2..y+2, so the row is skipped while seen[y] is newer than every stamp of those rows (wt
    too: this is the one pass that reads timers).  A write of a timer alone (a fire counting
    down) stamps wt, not wm, so that the passes that read materials but no timer (falling
    solids, growth, the liquids, gases and water) do not wake for it.  A candidate that
    changes or rolls (a chance to ignite that may succeed later) keeps the rows of every
    source that can reach it, y-1..y+1 around it, awake (seen -1).
    """
    H = cells.shape[1]
    W = cells.shape[2]
    nwr = W >> 3  # whole words of a row
    key = hash_key(seed, tick)
    end = base + H + 1  # the stamp of phase 2's writes (after every row's visit)
    n = 0
    occ = np.zeros(nwr + 1, np.int64)  # a row's words holding a source (indices)
    # ---- phase 1a: sources (fire, lava) and their 4-neighbours are the candidates
    for y in range(H):
        now = base + 1 + y
        sy = seen[y]
        awake = False
        for r in range(y - 2, y + 3):
            if 0 <= r < H and (sy <= wm[r] or sy <= wl[r] or sy <= wg[r] or sy <= wt[r]):
                awake = True
                break
        if not awake:
            continue  # asleep: nothing its sources' candidates read was written since
        seen[y] = now
        # The whole row first, branch-free (vectorised): no lava and no fire byte -> none.
        l64 = cells[L_LAVA, y, : nwr * 8].view(np.int64)
        m64 = cells[L_MAT, y, : nwr * 8].view(np.int64)
        # (as a branch-free compaction: the words holding a source, in order; phase 1 only
        # reads the world, so the list stays true)
        nocc = 0
        for ob in range(0, nwr, 32):  # 32 words a block: a bit mask, then its set bits
            oe = ob + 32 if ob + 32 < nwr else nwr
            obits = 0
            for k in range(ob, oe):
                hit = (l64[k] | (~((m64[k] ^ FIRE_WORD) + NIB) & BIT4))
                obits |= (1 if hit != 0 else 0) << (k - ob)
            if obits != 0:  # (its set bits, branch-free: a sparse pass's rows hold few)
                for p in range(oe - ob):
                    occ[nocc] = ob + p
                    nocc += (obits >> p) & 1
        for x in range(nwr * 8, W):
            if cells[L_MAT, y, x] == FIRE or cells[L_LAVA, y, x] != 0:
                occ[nocc] = nwr
                nocc += 1
                break
        for jj in range(nocc):  # whole words (8 cells), then the tail
            j = occ[jj]
            if j < nwr:
                lo = 8 * j
                hi = lo + 8
            else:
                lo = 8 * nwr
                hi = W
            for x in range(lo, hi):
                if cells[L_MAT, y, x] != FIRE and cells[L_LAVA, y, x] == 0:
                    continue
                for k in range(5):
                    yy = y
                    xx = x
                    if k == 1:
                        yy = y - 1
                    elif k == 2:
                        xx = x + 1
                    elif k == 3:
                        yy = y + 1
                    elif k == 4:
                        xx = x - 1
                    if yy < 0 or yy >= H or xx < 0 or xx >= W:
                        continue
                    if plane[yy, xx] != 0:
                        continue
                    m = int(cells[L_MAT, yy, xx])
                    if solid[m] != 0 and m != WOOD:
                        continue  # rock, dirt, ...: nothing here can change
                    # (the four fluids OR-ed, not tested one by one: their loads go out at once)
                    if m == AIR and (cells[L_WATER, yy, xx] | cells[L_OIL, yy, xx]
                                     | cells[L_LAVA, yy, xx] | cells[L_GAS, yy, xx]) == 0:
                        continue  # empty air: nothing to boil, burn or freeze
                    cand[n] = yy * W + xx
                    facts[n] = 0
                    n += 1
                    plane[yy, xx] = n
    if n == 0:
        return 0
    # ---- phase 1b: facts from the untouched world
    sp = 0
    for i in range(n):
        c = int(cand[i])
        y = c // W
        x = c - y * W
        m = int(cells[L_MAT, y, x])
        wat = int(cells[L_WATER, y, x])
        oil = int(cells[L_OIL, y, x])
        lav = int(cells[L_LAVA, y, x])
        gas = int(cells[L_GAS, y, x])
        f = 0
        if wat > 0:
            f |= T_WATER
        if lav > 0:
            f |= T_LAVA
        if m == FIRE:
            f |= T_DOUSE
        chance = 0
        if m != FIRE and wat == 0:
            chance = int(fuel[m])
            if oil > 0 and int(flammable[OIL]) > chance:
                chance = int(flammable[OIL])
            if gas > 0 and int(flammable[GAS]) > chance:
                chance = int(flammable[GAS])
        hc = -1  # hash_cell(key, x, y), made at the first roll
        if chance > 0 and lav > 0:
            hc = hash_cell(key, x, y)
            f |= ROLLED
            if (hash_purpose(hc, PURPOSE_IGNITE) & 255) < chance:
                f |= IGNITE
        for k in range(1, 5):
            yy = y
            xx = x
            if k == 1:
                yy = y - 1
            elif k == 2:
                xx = x + 1
            elif k == 3:
                yy = y + 1
            else:
                xx = x - 1
            if yy < 0 or yy >= H or xx < 0 or xx >= W:
                continue
            nm = int(cells[L_MAT, yy, xx])
            if solid[nm] != 0:
                continue  # holds no fluid and does not burn yet
            if cells[L_WATER, yy, xx] != 0:
                f |= T_WATER
            src = False
            if cells[L_LAVA, yy, xx] != 0:
                f |= T_LAVA
                src = True
            if nm == FIRE:
                src = True
                if cells[L_OIL, yy, xx] == 0 and cells[L_GAS, yy, xx] == 0:
                    f |= T_DOUSE
            if src and chance > 0 and (f & IGNITE) == 0:
                if hc < 0:
                    hc = hash_cell(key, x, y)
                f |= ROLLED
                if (hash_purpose(hc, PURPOSE_IGNITE + k) & 255) < chance:
                    f |= IGNITE
        facts[i] = f
        # cells burning gas this tick seed the gas chain
        if gas > 0 and wat == 0 and (m == FIRE or (f & IGNITE) != 0):
            facts[i] |= FLOODED
            stack[sp] = c
            sp += 1
    # ---- phase 1c: the gas chain (a connected component of the start state)
    while sp > 0:
        sp -= 1
        c = int(stack[sp])
        y = c // W
        x = c - y * W
        for k in range(1, 5):
            yy = y
            xx = x
            if k == 1:
                yy = y - 1
            elif k == 2:
                xx = x + 1
            elif k == 3:
                yy = y + 1
            else:
                xx = x - 1
            if yy < 0 or yy >= H or xx < 0 or xx >= W:
                continue
            nm = int(cells[L_MAT, yy, xx])
            if solid[nm] != 0 or cells[L_GAS, yy, xx] == 0 or cells[L_WATER, yy, xx] != 0:
                continue
            j = int(plane[yy, xx])
            if j == 0:
                cand[n] = yy * W + xx
                facts[n] = 0
                n += 1
                plane[yy, xx] = n
                j = n
            if (facts[j - 1] & FLOODED) == 0:
                facts[j - 1] |= FLOODED
                if nm != FIRE:
                    facts[j - 1] |= IGNITE
                stack[sp] = yy * W + xx
                sp += 1
    # ---- phase 2: apply, each cell from its own values and its facts
    writes = 0
    for i in range(n):
        c = int(cand[i])
        y = c // W
        x = c - y * W
        plane[y, x] = 0
        f = int(facts[i])
        m = int(cells[L_MAT, y, x])
        wat = int(cells[L_WATER, y, x])
        oil = int(cells[L_OIL, y, x])
        lav = int(cells[L_LAVA, y, x])
        stm = int(cells[L_STEAM, y, x])
        gas = int(cells[L_GAS, y, x])
        if (f & ROLLED) != 0:
            # Pending: every source that can reach this cell lies in rows y-1..y+1.
            stats[1] += 1
            for r in range(y - 1 if y > 0 else 0, y + 2 if y + 2 <= H else H):
                seen[r] = -1
        if not ((lav > 0 and (f & T_WATER) != 0) or m == FIRE or (f & IGNITE) != 0
                or (wat > 0 and (f & (T_LAVA | T_DOUSE)) != 0)):
            continue  # no rule applies (most cells of a lava lake)
        tmr = int(cells[L_TIMER, y, x])
        m0 = m
        wat0 = wat
        oil0 = oil
        lav0 = lav
        stm0 = stm
        gas0 = gas
        tmr0 = tmr
        if lav > 0 and (f & T_WATER) != 0:
            if wat == 0 and oil == 0 and stm == 0 and gas == 0:
                ledger[LAVA, 1] += lav
                cells[L_LAVA, y, x] = 0
                cells[L_MAT, y, x] = ROCK
                cells[L_TIMER, y, x] = 0
                cells[L_FLAGS, y, x] = 0
                writes += 1
                wm[y] = end
                wl[y] = end
                stats[0] += 1
                continue
            lav -= 1
            ledger[LAVA, 1] += 1
        if wat > 0 and (f & (T_LAVA | T_DOUSE)) != 0 and stm + gas < CAP:
            wat -= 1
            stm += 1
            ledger[WATER, 1] += 1
            ledger[STEAM, 0] += 1
        if m == FIRE:
            if wat0 > 0 or (oil == 0 and gas == 0 and (f & T_WATER) != 0):
                m = AIR
                tmr = 0
            else:
                ate = False
                if gas > 0:
                    gas -= 1
                    ledger[GAS, 1] += 1
                    ate = True
                elif oil > 0:
                    oil -= 1
                    ledger[OIL, 1] += 1
                    ate = True
                if tmr > 0:  # timer 0: a torch, burns until water puts it out
                    tmr -= 1
                    if ate and tmr == 0:
                        tmr = 1
                    if tmr == 0:
                        m = AIR
        elif (f & IGNITE) != 0:
            b = int(burn[m])
            tmr = b if b > 0 else FLUID_BURN
            m = FIRE
        cells[L_MAT, y, x] = m
        cells[L_WATER, y, x] = wat
        cells[L_OIL, y, x] = oil
        cells[L_LAVA, y, x] = lav
        cells[L_STEAM, y, x] = stm
        cells[L_GAS, y, x] = gas
        cells[L_TIMER, y, x] = tmr
        if wat + oil + lav == 0 and wat0 + oil0 + lav0 > 0:
            # the last liquid boiled or burnt away: its flow direction and viscosity wait go
            # with it ("an empty cell carries no flags", as in the liquid kernels)
            cells[L_FLAGS, y, x] = int(cells[L_FLAGS, y, x]) & DRY_KEEP
        if m != m0 or wat != wat0 or oil != oil0 or lav != lav0:
            writes += 1
        if m != m0:
            wm[y] = end  # (the group of mat holds the timer too)
            stats[0] += 1
        elif tmr != tmr0:
            wt[y] = end  # a timer alone: only this pass reads it
            stats[0] += 1
        if wat != wat0 or oil != oil0 or lav != lav0:
            wl[y] = end
            stats[0] += 1
        if stm != stm0 or gas != gas0:
            wg[y] = end
            stats[0] += 1
    return writes


fire_tick_jit = kernel(fire_tick)
_fire_tick_py = None


def _python_tick():
    global _fire_tick_py
    if _fire_tick_py is None:
        _fire_tick_py = rebind(fire_tick, "fire_tick_py", **PY_HASH)
    return _fire_tick_py


def _scratch(sim):
    """Per-world buffers: the candidate plane (index + 1, zero between ticks) and lists."""
    wd = sim.world
    shape = (wd.height, wd.width)
    s = sim.scratch.get("fire")
    if s is None or s[0].shape != shape:
        n = wd.height * wd.width
        s = (np.zeros(shape, np.int32), np.zeros(n, np.int64), np.zeros(n, np.int64),
             np.zeros(n, np.int64))
        sim.scratch["fire"] = s
    return s


def run(ctx) -> int:
    """The ``fire`` pass of ``simulation.passes``."""
    sim = ctx.sim
    plane, cand, facts, stack = _scratch(sim)
    fn = fire_tick_jit if sim.engine == "numba" else _python_tick()
    rs = RS.rows_of(ctx)
    return int(fn(sim.world.cells, sim._solid, M.FUEL, M.BURN, M.FLAMMABLE, sim.seed32,
                  ctx.tick, plane, cand, facts, stack, sim.ledger, rs.wm, rs.wl, rs.wg, rs.wt,
                  rs.seen_for("fire"), rs.begin_pass(), rs.stats))
