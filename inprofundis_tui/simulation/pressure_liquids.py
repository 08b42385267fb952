"""Pressure for every liquid, by density (the ``pressure`` ruleset when oil or lava is present).

``simulation/pressure.py`` levels the bodies of a water-only world.  With oil and lava the
liquids pass (``simulation/liquids.py``) runs this pass first instead: the same per-body idea,
run once per liquid (lava, then water, then oil), with the hydrostatic head of each surface
weighed by density, so communicating vessels of oil or of lava level out, and a U-tube holding
oil over water balances as a real one does (the oil leg's water stands lower by the oil's weight).

**Bodies.**  For a liquid L, a *body* is a 4-connected component of cells holding 8 units of L
(built from row runs with a union-find, as in ``pressure.py``).  A body with an open cell under
one of its cells that has room (liquid total < 8) or holds a liquid lighter than L is falling or
about to exchange: it is left to the ordinary rules.

**Heads.**  Every cell's liquids are a stack, heaviest at the bottom (``liquids.py``).  Units are
counted from the world's floor: ``base(y) = 8 * (H - 1 - y)``.  A place where L's surface lies in
a cell (x, y) -- above the cell's heavier liquids ``hv`` and its ``l`` units of L -- has

    S = base(y) + hv + l                 (the L surface, in units above the floor)
    W = sum of density x units lighter than L stacked above that surface
    P = d_L * S + W                      (integer: the densities of ``materials.DENSITY``)

where the *column* above the surface is: the cell's own lighter units, then, while the cell so far
is full (liquids total 8), the cell above it, if it is open and holds only liquids lighter than L;
it ends at the first cell that is not full (included), or under rock, the border or a cell holding
L or a heavier liquid (not included).  ``P`` is the potential energy one more unit of L costs
there: the unit's own ``d_L * S`` plus lifting the column above it by one unit.

- *Sources* of a body (where its weight pushes a unit out): above each of its cells, the cell
  over it if that holds 1..7 units of L (its surface, with its column), else the body's cell
  itself (S = base + 8; its column starts in the cell above -- none under rock or the border).
- *Targets* (where a unit can go in): the open cells just above the body's cells and just left and
  right of each run that hold fewer than 8 units of L, with room for one more unit of L under
  their lighter liquids (``hv + l < 8``) and room at the top of their column (its last cell not
  full).  The L unit goes in at the surface and the column above it rises.

**One move per body per pass.**  The body's highest-P source and lowest-P target (ties: first in
the scan -- runs in row-major order, for each run the cells above it in x order, then the cell on
its left, then on its right) are re-read from the current cells (an earlier body's move may have
changed them).  If ``D = P_s - P_t > d_L``, then ``m = max(1, D // (2 d_L v_L))`` units of L
move (v_L: ``materials.VISCOSITY``, 1 for water: a viscous liquid flows under pressure too, but
more slowly -- lava a quarter as fast), at most the source's L, the target's room and ``units``: the source's L drops by m and its column
settles by m units (every lighter unit above it comes down m places, cells refilled bottom-up in
stack order); the target's L rises by m and its column is lifted by m.  A pair whose columns
share a cell (possible only in one x column) is not moved.  Flags: a cell left with no liquid
loses its flags (as in every liquid kernel); the others keep theirs.

**Why it comes to rest.**  Let PE = sum over units of density x height (a unit's height: 8 x rows
above the floor + its place in its cell's stack), the potential ``liquids.py``'s level rules
strictly lower.  The move removes the m units of L just under S_s (heights S_s-m .. S_s-1), drops
the source column's units (weight W_s) by m, adds m units at heights S_t .. S_t+m-1 and lifts the
target column (weight W_t) by m; the columns are disjoint, so exactly

    dPE = d_L * m * (S_t - S_s + m) + m * (W_t - W_s) = m * (d_L * m - D) < 0

because ``d_L * m <= D / 2 < D`` (or m = 1 and D > d_L).  Viscosity only makes m smaller.  (If a column held a heavier unit above
a lighter one, refilling a cell in stack order only lowers PE further.)  So a pressure move is a
strict move for the level rules' proof (``liquids.py``): PE is a bounded integer, no state
repeats, the world comes to rest.  At rest every body that is not falling has
``P_s - P_t <= d_L`` for its highest source and lowest target, i.e. **every surface of a body
of L, weighed with the lighter liquids above it, is level to within one unit of L**: an oil U-tube
or a lava U-tube ends with its legs within one unit, and in a U-tube holding oil over water in
one leg, the water's head in the oil leg (its surface plus the oil above it x 800/1000) is within
one unit of the water's surface in the other leg (SPEC 7: every oil unit stays above every water
unit -- water is only ever inserted under lighter liquids and taken from under them).

Mass is exact for every liquid (units are moved, never made), a cell never holds more than 8
units (the target's room is checked, refills stop at the column's top, which had the room) and
no liquid enters rock (targets and columns are open cells).  Without oil and lava every column
is empty (W = 0), every P is ``1000 * S``, the candidates and their order are those of
``pressure.pressure_pass``, so on a water-only world this pass moves exactly what the water
pass moves (the tests compare the two): which kernel runs a tick never changes the result.

The pass reads nothing but the liquids and the materials (it writes flags only of cells it
empties); no hash, no tick: deterministic, and the python engine runs the same source.  It
keeps one thing between ticks, a quiet certificate (``run``): a copy of what it read when it
last moved nothing, so a world at rest pays one memory compare a tick, not a pass; anything
written since (by any pass or editor) differs from the copy, so the skip is exact and
``step(n)`` == n x ``step(1)``.

Speed: the per-cell helpers (``heavier``, ``column``, ``restack``) are inlined into the
compiled pass (numba's IR inlining: a call taking arrays costs their reference counting), and
a row's runs of full cells are read from 32-cell chunks of packed full-cell bits (``pack8``)
instead of word by word: on the 1024x512 living cave 1.81 -> 1.30 ms a tick, the oil and lava
cave 1.74 -> 1.26 ms (``tests/ab_liquids.py --rules pressure``; see ``liquids.py``).
"""

from __future__ import annotations

import numba
import numpy as np

from inprofundis_tui.core import hashing
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.hashjit import trailing_zeros
from inprofundis_tui.core.jitconfig import JIT_OPTIONS, kernel, rebind
from inprofundis_tui.core.world import LAYER_INDEX

CAP = M.CAPACITY
WATER = M.WATER
OIL = M.OIL
LAVA = M.LAVA
LOW_BITS = 0x0101010101010101
ALL32 = 0xFFFFFFFF
NO_SOURCE = -1
NO_TARGET = 1 << 60
UNITS = 8  # units one move carries at most (as ``pressure.UNITS``)

#: The liquids heaviest first: the order of a cell's stack from the bottom, and the order in
#: which the pass treats them.  (The liquids pass hard-codes this stack too.)
ORDER = np.array(sorted((WATER, OIL, LAVA), key=lambda f: -int(M.DENSITY[f])), np.int64)
#: RANK[f]: f's place in ORDER (smaller = heavier).
RANK = np.zeros(3, np.int64)
for _i, _f in enumerate(ORDER):
    RANK[_f] = _i
DENS = np.array([int(M.DENSITY[f]) for f in range(3)], np.int64)
#: A viscous liquid's pressure flow is slower: a move carries 1/VISC of the half-difference.
VISC = np.array([int(M.VISCOSITY[f]) for f in range(3)], np.int64)
assert (WATER, OIL, LAVA) == (0, 1, 2) and len(set(DENS.tolist())) == 3
#: The layers the pass reads (consecutive in ``World.cells``): its quiet certificate's copy.
QUIET_LAYERS = tuple(LAYER_INDEX[n] for n in ("mat", "water", "oil", "lava"))
assert QUIET_LAYERS == tuple(range(QUIET_LAYERS[0], QUIET_LAYERS[0] + 4))
#: Rows of ``runs``: y, x0, x1, parent.  ``best``: P source, source pos, P target, target pos,
#: falling (0 resting, 1 falling).
RUN_ROWS = 4
BEST_ROWS = 5


def pack8(fm):
    """Bit 0 of each byte of ``fm`` (every other bit 0), packed into bits 0-7 (byte i to bit
    i), by shifts: no multiply that could wrap."""
    p = (fm | (fm >> 7)) & 0x0003000300030003
    p = (p | (p >> 14)) & 0x0000000F0000000F
    return (p | (p >> 28)) & 0xFF


def column(liq, mat, solid, L, x, y0, rank):
    """The column above L's surface in cell (x, y0): (W, top row, room at its top).

    W: sum of density x units of the liquids lighter than L, from the lighter part of cell y0
    up; the column goes on through the cell above while the cells so far are full and the next
    is open and holds only lighter liquids.  Room: 8 - total of the last cell when it is not
    full, else 0 (capped by rock, the border or a heavier cell)."""
    rl = rank[L]
    Wt = 0
    y = y0
    while True:
        t = 0
        for f in range(3):
            a = int(liq[f, y, x])
            t += a
            if rank[f] > rl:
                Wt += int(DENS[f]) * a
        if t < CAP:
            return Wt, y, CAP - t
        yy = y - 1
        if yy < 0 or solid[mat[yy, x]] != 0:
            return Wt, y, 0
        for f in range(3):
            if rank[f] <= rl and liq[f, yy, x] != 0:
                return Wt, y, 0  # L or a heavier liquid above: the column ends here
        y = yy


def inlined(fn):
    """``fn`` compiled to be inlined into its compiled callers (numba's IR inlining): the
    pass calls these helpers once per candidate cell, and a call taking arrays costs their
    reference counting (measured: the pass 1.4x faster on the living cave, bit for bit)."""
    return numba.njit(inline="always", **{k: v for k, v in JIT_OPTIONS.items() if k != "cache"})(fn)


column_jit = inlined(column)
pack8_jit = inlined(pack8)


def heavier(liq, L, x, y, rank):
    """Units in cell (x, y) of liquids heavier than L (they lie under L in the stack)."""
    hv = 0
    rl = rank[L]
    for f in range(3):
        if rank[f] < rl:
            hv += int(liq[f, y, x])
    return hv


heavier_jit = inlined(heavier)


def restack(liq, flags, L, x, y0, ytop, newl, rank, seq):
    """Set cell (x, y0)'s L to ``newl`` and refill the lighter-than-L units of cells y0 (its
    part above L) .. ytop (upwards) of column x in order, bottom-up, each cell in stack order:
    the column settles onto (or is lifted by) L's new surface.  A cell that held liquid and is
    left with none loses its flags.  ``seq``: int64 (3, >= 2 * (y0 - ytop + 1)) scratch."""
    rl = rank[L]
    hv = 0
    for f in range(3):
        if rank[f] < rl:
            hv += int(liq[f, y0, x])
    for y in range(y0, ytop - 1, -1):
        seq[2, y0 - y] = int(liq[0, y, x]) + int(liq[1, y, x]) + int(liq[2, y, x])
    liq[L, y0, x] = newl
    n = 0
    for y in range(y0, ytop - 1, -1):  # the sequence: cell by cell upwards, each in stack order
        for i in range(3):
            f = ORDER[i]
            if rank[f] > rl:
                a = int(liq[f, y, x])
                if a > 0:
                    seq[0, n] = f
                    seq[1, n] = a
                    n += 1
                    liq[f, y, x] = 0
    y = y0
    room = CAP - hv - newl
    for k in range(n):
        f = seq[0, k]
        a = seq[1, k]
        while a > 0:
            if room == 0:
                y -= 1
                room = CAP
            put = a if a < room else room
            liq[f, y, x] = int(liq[f, y, x]) + put
            a -= put
            room -= put
    for yy in range(y0, ytop - 1, -1):
        if seq[2, y0 - yy] > 0 and liq[0, yy, x] == 0 and liq[1, yy, x] == 0 and liq[2, yy, x] == 0:
            flags[yy, x] = 0


restack_jit = inlined(restack)


def layer_pass(mat, liq, flags, solid, L, units, rank, runs, best, seq):
    """One pressure pass for liquid L, in place.  Returns the cells written (source, target
    and their columns), or -1 when ``runs`` is too small (nothing written: grow, call again)."""
    H = liq.shape[1]
    W = liq.shape[2]
    cap = runs.shape[1]
    d = int(DENS[L])
    rl = rank[L]
    ry = runs[0]
    rx0 = runs[1]
    rx1 = runs[2]
    parent = runs[3]
    nwords = W >> 3
    ntail = W - nwords * 8
    nch = (nwords + (1 if ntail > 0 else 0) + 3) >> 2  # 32-cell chunks of a row
    pk = np.zeros(4 * nch, np.int64)  # a row's full-cell bits, one byte per word
    # -- 1. Runs of cells full of L, row by row; each joined to the overlapping runs above.
    nr = 0
    prev_lo = 0
    prev_hi = 0
    for y in range(H):
        cur_lo = nr
        lw = liq[L, y, : nwords * 8].view(np.int64)
        acc = 0
        for k in range(nwords):  # a row without a full cell (the common case) is skipped
            acc |= lw[k]
        for x in range(nwords * 8, W):
            acc |= int(liq[L, y, x])
        if (acc >> 3) & LOW_BITS == 0:
            prev_lo = nr
            prev_hi = nr
            continue
        # The row's full cells as bits, 32 a chunk (4 words; 32 bits keep every shift on
        # non-negative values): bit 0 of each byte of a word says "cell full" (amounts are
        # <= 8), packed into one byte of pk per word.  Runs are read from the chunks'
        # transitions, so a row costs a few operations per 32 cells plus its runs.
        for k in range(nwords):
            pk[k] = pack8((lw[k] >> 3) & LOW_BITS)
        if ntail > 0:
            wv = 0
            for i in range(ntail):
                wv |= int(liq[L, y, 8 * nwords + i]) << (8 * i)
            pk[nwords] = pack8((wv >> 3) & LOW_BITS)
        start = -1  # the open run's first x, if any
        for c in range(nch):
            fm = pk[4 * c] | (pk[4 * c + 1] << 8) | (pk[4 * c + 2] << 16) | (pk[4 * c + 3] << 24)
            if (start < 0 and fm == 0) or (start >= 0 and fm == ALL32):
                continue  # no run starts or ends in these 32 cells
            i = 0  # the scan's bit position in the chunk
            while True:
                if start < 0:
                    rest = fm >> i
                    if rest == 0:
                        break
                    i += trailing_zeros(rest)
                    start = 32 * c + i
                else:
                    rest = ((~fm) & ALL32) >> i
                    if rest == 0:
                        break
                    i += trailing_zeros(rest)
                    if nr >= cap:
                        return -1
                    ry[nr] = y
                    rx0[nr] = start
                    rx1[nr] = 32 * c + i - 1
                    parent[nr] = nr
                    nr += 1
                    start = -1
        if start >= 0:
            if nr >= cap:
                return -1
            ry[nr] = y
            rx0[nr] = start
            rx1[nr] = W - 1
            parent[nr] = nr
            nr += 1
        a = prev_lo
        b = cur_lo
        while a < prev_hi and b < nr:
            if rx0[a] <= rx1[b] and rx0[b] <= rx1[a]:
                ra = a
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
        prev_lo = cur_lo
        prev_hi = nr
    if nr == 0:
        return 0
    bs = best[0]
    bsp = best[1]
    bt = best[2]
    btp = best[3]
    falling = best[4]
    # -- 2. Roots (a parent has a lower index) and falling bodies.
    for r in range(nr):
        root = parent[parent[r]]
        parent[r] = root
        if root == r:
            bs[r] = NO_SOURCE
            bt[r] = NO_TARGET
            falling[r] = 0
    for r in range(nr):
        root = parent[r]
        y = ry[r]
        if falling[root] != 0 or y + 1 >= H:
            continue
        for x in range(rx0[r], rx1[r] + 1):
            if solid[mat[y + 1, x]] != 0:
                continue
            t = 0
            lighter = 0
            for f in range(3):
                a = int(liq[f, y + 1, x])
                t += a
                if rank[f] > rl:
                    lighter += a
            if t < CAP or lighter > 0:
                falling[root] = 1
                break
    # -- 3. Each resting body's best source and target, first in scan order on ties.
    for r in range(nr):
        root = parent[r]
        if falling[root] != 0:
            continue
        y = ry[r]
        x0 = rx0[r]
        x1 = rx1[r]
        base = CAP * (H - 1 - y)
        s_best = bs[root]
        s_pos = bsp[root]
        t_best = bt[root]
        t_pos = btp[root]
        for x in range(x0, x1 + 1):
            if y == 0 or solid[mat[y - 1, x]] != 0:
                if d * (base + CAP) > s_best:  # under rock or the border: no column
                    s_best = d * (base + CAP)
                    s_pos = y * W + x
                continue
            la = int(liq[L, y - 1, x])
            if la == CAP:
                continue  # the body's interior
            hv = heavier(liq, L, x, y - 1, rank)
            wa, top, room = column(liq, mat, solid, L, x, y - 1, rank)
            sa = d * (base + CAP + hv + la) + wa
            # the source: the L in the cell above, else the top of this cell (whose column is
            # the one above unless a heavier liquid lies there: then it has none)
            if la > 0:
                if sa > s_best:
                    s_best = sa
                    s_pos = (y - 1) * W + x
            else:
                sc = d * (base + CAP) + (wa if hv == 0 else 0)
                if sc > s_best:
                    s_best = sc
                    s_pos = y * W + x
            if hv + la < CAP and room > 0 and sa < t_best:
                t_best = sa
                t_pos = (y - 1) * W + x
        for side in range(2):
            xs = x0 - 1 if side == 0 else x1 + 1
            if xs < 0 or xs >= W or solid[mat[y, xs]] != 0:
                continue
            hv = heavier(liq, L, xs, y, rank)
            la = int(liq[L, y, xs])
            if hv + la >= CAP:
                continue
            wa, top, room = column(liq, mat, solid, L, xs, y, rank)
            sa = d * (base + hv + la) + wa
            if room > 0 and sa < t_best:
                t_best = sa
                t_pos = y * W + xs
        bs[root] = s_best
        bsp[root] = s_pos
        bt[root] = t_best
        btp[root] = t_pos
    # -- 4. One move per resting body, re-read from the current cells.
    written = 0
    for r in range(nr):
        if parent[r] != r or falling[r] != 0 or bs[r] == NO_SOURCE or bt[r] == NO_TARGET:
            continue
        if bs[r] - bt[r] <= d:
            continue
        sy = bsp[r] // W
        sx = bsp[r] - sy * W
        ty = btp[r] // W
        tx = btp[r] - ty * W
        ls = int(liq[L, sy, sx])
        lt = int(liq[L, ty, tx])
        if ls == 0:
            continue
        hs = heavier(liq, L, sx, sy, rank)
        ht = heavier(liq, L, tx, ty, rank)
        if ht + lt >= CAP:
            continue
        ws, stop, sroom = column(liq, mat, solid, L, sx, sy, rank)
        wt, ttop, troom = column(liq, mat, solid, L, tx, ty, rank)
        if troom <= 0:
            continue
        if sx == tx and stop <= ty and ttop <= sy:
            continue  # the two columns share a cell
        diff = d * (CAP * (H - 1 - sy) + hs + ls) + ws - d * (CAP * (H - 1 - ty) + ht + lt) - wt
        if diff <= d:
            continue
        m = diff // (2 * d * int(VISC[L]))
        if m < 1:
            m = 1
        if m > ls:
            m = ls
        if m > CAP - ht - lt:
            m = CAP - ht - lt
        if m > troom:
            m = troom
        if m > units:
            m = units
        restack(liq, flags, L, sx, sy, stop, ls - m, rank, seq)
        restack(liq, flags, L, tx, ty, ttop, lt + m, rank, seq)
        written += (sy - stop + 1) + (ty - ttop + 1)
    return written


layer_pass_jit = kernel(rebind(layer_pass, "layer_pass_jit", column=column_jit, pack8=pack8_jit,
                               heavier=heavier_jit, restack=restack_jit))
_layer_pass_py = rebind(layer_pass, "layer_pass_py", trailing_zeros=hashing.trailing_zeros64)


class Scratch:
    """The pass's buffers for one world size (kept in ``sim.scratch``)."""

    def __init__(self, height: int, width: int):
        self.shape = (height, width)
        self.cap = height * width // 16 + 64
        self.runs = np.empty((RUN_ROWS, self.cap), np.int64)
        self.best = np.empty((BEST_ROWS, self.cap), np.int64)
        self.seq = np.empty((3, 2 * height + 2), np.int64)
        #: mat, water, oil and lava as the last pass that moved nothing saw them (or None)
        self.quiet: np.ndarray | None = None

    def grow(self) -> None:
        self.cap *= 2
        self.runs = np.empty((RUN_ROWS, self.cap), np.int64)
        self.best = np.empty((BEST_ROWS, self.cap), np.int64)


def pressure_liquids(mat, liq, flags, solid, engine: str = "numba", scratch: Scratch | None = None,
                     units: int = UNITS) -> int:
    """One pressure pass for every liquid, heaviest first (lava, water, oil), in place.
    ``liq``: the (3, H, W) water, oil and lava layers.  Returns the cells written."""
    H, W = liq.shape[1], liq.shape[2]
    if scratch is None or scratch.shape != (H, W):
        scratch = Scratch(H, W)
    fn = layer_pass_jit if engine == "numba" else _layer_pass_py
    total = 0
    for L in ORDER:
        n = -1
        while n < 0:
            n = int(fn(mat, liq, flags, solid, int(L), units, RANK, scratch.runs, scratch.best,
                       scratch.seq))
            if n < 0:
                scratch.grow()
        total += n
    return total


def run(sim) -> int:
    """The pass on a Simulator's world (the liquids pass calls it under the pressure rules).

    Skipped exactly at rest: the pass reads only the materials and the liquids, so when they
    equal, word for word, those of a pass that moved nothing, it would move nothing again
    (a *quiet certificate*, as ``pressure.py`` keeps for water; the copy lives in
    ``sim.scratch``, so a new Simulator starts without one)."""
    from inprofundis_tui.simulation import liquids
    from inprofundis_tui.simulation.pressure import same_bytes_jit

    wd = sim.world
    s = sim.scratch.get("pressure_liquids")
    if s is None or s.shape != (wd.height, wd.width):
        s = sim.scratch["pressure_liquids"] = Scratch(wd.height, wd.width)
    a = QUIET_LAYERS[0]
    now = wd.cells[a : a + len(QUIET_LAYERS)].reshape(-1, wd.width)
    if s.quiet is not None:
        same = (same_bytes_jit(s.quiet, now) if sim.engine == "numba"
                else bool(np.array_equal(s.quiet, now)))
        if same:
            return 0
    n = pressure_liquids(wd.mat, liquids.liquid_layers(wd), wd.flags, sim._solid, sim.engine,
                         s)
    s.quiet = now.copy() if n == 0 else None
    return n
