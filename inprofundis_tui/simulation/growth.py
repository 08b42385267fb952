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

The moss cells are found afresh every tick (no sleeping), so a failed roll never puts pending
growth to sleep.
"""

from __future__ import annotations

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import LAYER_INDEX
from inprofundis_tui.simulation import bytescan
from inprofundis_tui.simulation.bytescan import has_byte
from inprofundis_tui.simulation.hashjit import hash5
from inprofundis_tui.simulation.jitconfig import kernel, rebind

L_MAT = LAYER_INDEX["mat"]
L_WATER = LAYER_INDEX["water"]
L_OIL = LAYER_INDEX["oil"]
L_LAVA = LAYER_INDEX["lava"]

AIR = M.AIR
ROCK = M.ROCK
DIRT = M.DIRT
MOSS = M.MOSS
MOSS_WORD = bytescan.repeat(MOSS)
PENDING = 255  # a mark inside the pass only (never a material id: NCELL < 255)

PURPOSE_GROW = 50
GROW_CHANCE = 8  # in 1024 per tick: moss spreads slowly


def growth_tick(cells, words, seed, tick, grown):
    """One tick of moss growth, in place.  ``words``: ``bytescan.words(cells)``.  Returns the
    number of cells that became moss."""
    H = cells.shape[1]
    W = cells.shape[2]
    nw = words.shape[1]
    n = 0
    for j in range(nw + 1):  # whole words, then the tail
        if j < nw:
            if not has_byte(words[L_MAT, j], MOSS_WORD):
                continue
            lo = 8 * j
            hi = lo + 8
        else:
            lo = 8 * nw
            hi = H * W
        for c in range(lo, hi):
            y = c // W
            x = c - y * W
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
                    if (hash5(seed, tick, tx, ty, PURPOSE_GROW) & 1023) < GROW_CHANCE:
                        cells[L_MAT, ty, tx] = PENDING
                        grown[n] = ty * W + tx
                        n += 1
    for i in range(n):
        c = int(grown[i])
        y = c // W
        cells[L_MAT, y, c - y * W] = MOSS
    return n


growth_tick_jit = kernel(growth_tick)
_growth_tick_py = None


def _python_tick():
    global _growth_tick_py
    if _growth_tick_py is None:
        from inprofundis_tui.core import hashing

        _growth_tick_py = rebind(growth_tick, "growth_tick_py", hash5=hashing.hash5,
                                 has_byte=bytescan.has_byte_py)
    return _growth_tick_py


def run(ctx) -> int:
    """The ``growth`` pass of ``simulation.passes``."""
    import numpy as np

    sim = ctx.sim
    wd = sim.world
    grown = sim.scratch.get("growth")
    if grown is None or grown.shape[0] != wd.width * wd.height:
        grown = sim.scratch["growth"] = np.zeros(wd.width * wd.height, np.int64)
    fn = growth_tick_jit if sim.engine == "numba" else _python_tick()
    return int(fn(wd.cells, bytescan.words(wd.cells), sim.seed32, ctx.tick, grown))
