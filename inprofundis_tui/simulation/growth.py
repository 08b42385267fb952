"""Growth: moss creeps slowly along damp rock and dirt next to water.

The rule, for a cell T at the start of the pass: T becomes MOSS when
- T is air holding no liquid (gas may be there: it is T's air);
- T clings to a surface: one of its 4-neighbours is rock or dirt;
- T is damp: some cell of the 3x3 block around T holds water;
- T touches moss (one of its 8 neighbours is moss) -- so moss never appears from nothing, and a
  world without moss never runs this pass;
- and its roll ``hash5(seed, tick, x, y, PURPOSE_GROW) & 1023`` is < GROW_CHANCE (the roll is the
  cell's, not the pair's: how many moss cells touch T does not change its chance).
Moss is open (fluids pass through) and burns (``simulation.fire``).

BUFFERED by two-phase mark-then-apply, done in place: a cell chosen to grow is marked with the
value PENDING in ``mat`` and turned into MOSS after the scan.  PENDING is neither air, moss, rock
nor dirt, and the cell it marks was air, which is none of moss, rock or dirt either, so every
test above reads the same for a marked cell as for the start state -- except "T is air", which
only keeps the same T from being chosen twice.  The scan order therefore never matters.

Rows of moss sleep (``simulation/rowsleep.py``): a row whose moss had no target to roll for,
and none of whose inputs (rows y-2..y+2: their rock and liquids) was written since, is skipped
across ticks and calls; a row that rolled stays awake (a failed roll may succeed later), so
pending growth never sleeps.
"""

from __future__ import annotations

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import LAYER_INDEX
import numpy as np

from inprofundis_tui.simulation import bytescan
from inprofundis_tui.simulation import rowsleep as RS
from inprofundis_tui.core.hashjit import PY_HASH, hash_at, hash_key
from inprofundis_tui.core.jitconfig import kernel, rebind

L_MAT = LAYER_INDEX["mat"]
L_WATER = LAYER_INDEX["water"]
L_OIL = LAYER_INDEX["oil"]
L_LAVA = LAYER_INDEX["lava"]

AIR = M.AIR
ROCK = M.ROCK
DIRT = M.DIRT
MOSS = M.MOSS
MOSS_WORD = bytescan.repeat(MOSS)
# Which bytes of an int64 word of material ids equal MOSS (ids < 16; see ``granular``).
assert M.NCELL <= 16
NIB = 0x0F * bytescan.LOW
BIT4 = 0x10 * bytescan.LOW
PENDING = 255  # a mark inside the pass only (never a material id: NCELL < 255)

PURPOSE_GROW = 50
GROW_CHANCE = 8  # in 1024 per tick: moss spreads slowly


def growth_tick(cells, seed, tick, grown, wm, wl, seen, base, stats):
    """One tick of moss growth, in place.  Returns the number of cells that became moss.

    wm, wl, seen, base, stats: the lasting row sleep (``rowsleep``).  A row's moss reaches
    targets in rows y-1..y+1 whose tests read rows y-2..y+2 (mat and liquids), so the row is
    skipped while seen[y] is newer than wm and wl of those rows (not wt: a fire counting down
    beside moss wakes nothing here); what grows gets wm.  A row whose moss rolled for a target is
    pending (seen -1): the roll may succeed on a later tick."""
    H = cells.shape[1]
    W = cells.shape[2]
    nwr = W >> 3
    key = hash_key(seed, tick)
    end = base + H + 1  # the stamp of the conversions (after every row's visit)
    n = 0
    occ = np.zeros(nwr + 1, np.int64)  # a row's words holding moss (indices)
    for y in range(H):
        now = base + 1 + y
        sy = seen[y]
        awake = False
        for r in range(y - 2, y + 3):
            if 0 <= r < H and (sy <= wm[r] or sy <= wl[r]):
                awake = True
                break
        if not awake:
            continue  # asleep: nothing its moss's targets read was written since
        seen[y] = now
        m64 = cells[L_MAT, y, : nwr * 8].view(np.int64)
        # The whole row first, as a branch-free compaction: the words holding moss, in order
        # (the scan turns only air into PENDING, so the list stays true).
        nocc = 0
        for ob in range(0, nwr, 32):  # 32 words a block: a bit mask, then its set bits
            oe = ob + 32 if ob + 32 < nwr else nwr
            obits = 0
            for k in range(ob, oe):
                hit = (~((m64[k] ^ MOSS_WORD) + NIB) & BIT4)
                obits |= (1 if hit != 0 else 0) << (k - ob)
            if obits != 0:  # (its set bits, branch-free: a sparse pass's rows hold few)
                for p in range(oe - ob):
                    occ[nocc] = ob + p
                    nocc += (obits >> p) & 1
        for x in range(nwr * 8, W):
            if cells[L_MAT, y, x] == MOSS:
                occ[nocc] = nwr
                nocc += 1
                break
        if nocc == 0:
            continue
        rolled = False
        for jj in range(nocc):  # whole words, then the tail
            j = occ[jj]
            if j < nwr:
                lo = 8 * j
                hi = lo + 8
            else:
                lo = 8 * nwr
                hi = W
            for x in range(lo, hi):
                if cells[L_MAT, y, x] != MOSS:
                    continue
                for dy in range(-1, 2):
                    ty = y + dy
                    if ty < 0 or ty >= H:
                        continue
                    for dx in range(-1, 2):
                        tx = x + dx
                        if tx < 0 or tx >= W or cells[L_MAT, ty, tx] != AIR:
                            continue
                        if (cells[L_WATER, ty, tx] != 0 or cells[L_OIL, ty, tx] != 0
                                or cells[L_LAVA, ty, tx] != 0):
                            continue
                        surface = False
                        damp = False
                        for ey in range(ty - 1, ty + 2):
                            if ey < 0 or ey >= H:
                                continue
                            for ex in range(tx - 1, tx + 2):
                                if ex < 0 or ex >= W:
                                    continue
                                if cells[L_WATER, ey, ex] != 0:
                                    damp = True
                                if ey == ty or ex == tx:  # a 4-neighbour (or T itself: air)
                                    em = cells[L_MAT, ey, ex]
                                    if em == ROCK or em == DIRT:
                                        surface = True
                        if not (surface and damp):
                            continue
                        rolled = True
                        if (hash_at(key, tx, ty, PURPOSE_GROW) & 1023) < GROW_CHANCE:
                            cells[L_MAT, ty, tx] = PENDING
                            grown[n] = ty * W + tx
                            n += 1
        if rolled:
            seen[y] = -1  # a roll that failed may succeed later: keep visiting
            stats[1] += 1
    for i in range(n):
        c = int(grown[i])
        y = c // W
        cells[L_MAT, y, c - y * W] = MOSS
        wm[y] = end
        stats[0] += 1
    return n


growth_tick_jit = kernel(growth_tick)
_growth_tick_py = None


def _python_tick():
    global _growth_tick_py
    if _growth_tick_py is None:
        _growth_tick_py = rebind(growth_tick, "growth_tick_py", **PY_HASH)
    return _growth_tick_py


def run(ctx) -> int:
    """The ``growth`` pass of ``simulation.passes``."""
    sim = ctx.sim
    wd = sim.world
    grown = sim.scratch.get("growth")
    if grown is None or grown.shape[0] != wd.width * wd.height:
        grown = sim.scratch["growth"] = np.zeros(wd.width * wd.height, np.int64)
    fn = growth_tick_jit if sim.engine == "numba" else _python_tick()
    rs = RS.rows_of(ctx)
    return int(fn(wd.cells, sim.seed32, ctx.tick, grown, rs.wm, rs.wl, rs.seen_for("growth"),
                  rs.begin_pass(), rs.stats))
