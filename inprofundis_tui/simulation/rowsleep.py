"""Sleep that lasts for the tick pipeline: per-row write clocks and per-pass quiet verdicts.

The water-only fast path sleeps by segments inside ``water.py``; this module gives the other
passes (liquids, gases, granular, fire, growth), the changed count and the presence scan the
same property across ticks AND ``step`` calls: a row none of whose inputs was written since a
pass last found nothing to do in it is skipped, and the result stays bit-identical to a full
scan (the ``Simulator.always_awake`` oracle).

The state (one ``RowSleep`` per Simulator):

- a *clock*: every pass run takes a range of H + 2 stamps (``begin_pass``), so a stamp orders
  every row visit and every write of a tick; ``invalidate`` takes a stamp too;
- four write stamps per row, one per group of layers, so that a pass wakes only for what it
  reads: ``wm[y]`` the last write to row y's ``mat`` or a solid's flag bits (what falling
  solids and reactions change; the ``timer`` a cell carries or gets with a new material comes
  with it), ``wl[y]`` to its liquids and their flags (flow direction, viscosity wait),
  ``wg[y]`` to its gases, ``wt[y]`` to its timers alone (a fire counting down).  Only the
  fire pass reads timers (falling solids carry theirs without looking), so only it reads
  ``wt``: a row of burning cells wakes no other pass.  Every pass kernel stamps the rows it
  writes (the water kernel and the pressure pass write ``segstate``'s row counters instead,
  absorbed here by ``absorb_rows``);
- ``seen[p, y]``: the stamp at which pass p last visited row y and found nothing to do *and
  nothing pending* (-1: never, or something pending).  Pass p reads, for row y, a fixed set of
  rows (its *halo*: the liquids pass rows y and y+1, the gas pass y-1 and y, ...); it skips
  row y while ``seen[p, y]`` is newer than every halo row's write stamps.

Why a skipped row is exact: a visit that writes nothing found every cell of the row unable to
move, and whether a cell moves is a function of the cells its rule reads (all inside the
halo) -- never of the tick, which only picks a direction among moves that happen either way,
nor of the scan order (with nothing moving every cell sees the start state).  The rules that
act by chance (steam condensing, fire lighting, moss growing) report a visit that *rolled* as
pending, so such a row is never asleep while a roll could still succeed; rules that wait
(viscosity, fire timers) write their counters, which is a write.

Writes made outside the kernels must be reported (``Simulator.invalidate``): they stamp the
rows, which wakes every pass that reads them, the snapshot row and the presence row.  The
water pass of the pipeline keeps its own segment sleep in ``segstate``; writes by other
passes are fed to it as whole-row writes (``wake_water``), exactly as ``invalidate`` does.

The changed count compares only the layer groups stamped during the tick with a snapshot that
is kept equal to the world row by row (``sync_rows``, ``diff_rows``); the presence of each
layer and active material is kept per row (``row_bits``), recomputed for stamped rows only.  A tick in
which no pass wrote anything and nothing is pending is followed by identical ticks until
something is written: the engine then skips whole ticks (``quiet``).
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core.jitconfig import kernel, rebind
from inprofundis_tui.core.world import GAS_LAYERS, LAYER_INDEX, LAYER_NAMES, LIQUID_LAYERS

LOW8 = 0x0101010101010101
HIGH8 = 0x8080808080808080
LOW7 = 0x7F7F7F7F7F7F7F7F
#: The layers of each stamp group (bit 0: wm, bit 1: wl, bit 2: wg, bit 3: wt), as layer bit
#: masks: GROUP_LAYERS[g] for a set g of stamped groups.  ``timer`` is in two groups: a write
#: of a material with its timer (a solid moving, a fire lit or put out) stamps wm only, a
#: timer alone (a fire counting down) wt only; whoever reads timers reads both stamps.
_M = (1 << LAYER_INDEX["mat"]) | (1 << LAYER_INDEX["flags"]) | (1 << LAYER_INDEX["timer"])
_L = sum(1 << k for k in LIQUID_LAYERS) | (1 << LAYER_INDEX["flags"])
_G = sum(1 << k for k in GAS_LAYERS)
_T = 1 << LAYER_INDEX["timer"]
GROUP_LAYERS = np.array([(_M if g & 1 else 0) | (_L if g & 2 else 0) | (_G if g & 4 else 0)
                         | (_T if g & 8 else 0) for g in range(16)], np.int64)
assert GROUP_LAYERS[7] == (1 << len(LAYER_NAMES)) - 1, "every layer belongs to a stamp group"


class RowSleep:
    """The lasting sleep state of one Simulator's pipeline (see the module doc)."""

    def __init__(self, height: int):
        self.height = height
        self.wm = np.zeros(height, np.int64)
        self.wl = np.zeros(height, np.int64)
        self.wg = np.zeros(height, np.int64)
        self.wt = np.zeros(height, np.int64)
        self.seen: dict[str, np.ndarray] = {}  # pass name -> its verdict stamp per row
        self.rc_seen = np.zeros(height + 1, np.int64)  # segstate row counters absorbed
        self.rowbits = np.zeros(height, np.int64)
        self.stats = np.zeros(2, np.int64)  # [0] rows written, [1] rows left pending
        self.clock = 1
        self.water_clock = 0  # rows with wl > it were written since the water pass last ran
        self.synced = 0  # the snapshot equals the world on rows stamped before this
        self.pres_clock = 0  # rowbits are valid for rows stamped before this
        self.quiet = False  # the last tick wrote nothing and left nothing pending
        self.wake_all()

    def wake_all(self) -> None:
        """Every row written now and every verdict forgotten (a full scan follows)."""
        self.clock += 1
        self.wm[:] = self.clock
        self.wl[:] = self.clock
        self.wg[:] = self.clock
        self.wt[:] = self.clock
        for v in self.seen.values():
            v[:] = -1
        self.quiet = False

    def seen_for(self, name: str) -> np.ndarray:
        """Pass ``name``'s verdicts (int64 per row; -1: visit the row)."""
        v = self.seen.get(name)
        if v is None:
            v = self.seen[name] = np.full(self.height, -1, np.int64)
        return v

    def mark_rows(self, y0: int, y1: int) -> None:
        """Rows [y0, y1) were written outside the kernels."""
        self.clock += 1
        self.wm[y0:y1] = self.clock
        self.wl[y0:y1] = self.clock
        self.wg[y0:y1] = self.clock
        self.wt[y0:y1] = self.clock
        self.quiet = False

    def begin_pass(self) -> int:
        """A stamp range for one pass run: the kernel stamps base + 1 ... base + H + 1."""
        base = self.clock
        self.clock += self.height + 2
        return base

    def since(self) -> int:
        """The first stamp a pass run started now can give."""
        return self.clock + 1


def rows_of(ctx) -> RowSleep:
    """The context's sleep state, or a throwaway all-awake one (a pass run by itself)."""
    rs = getattr(ctx, "rows", None)
    if rs is None:
        rs = RowSleep(ctx.sim.world.height)
    return rs


# ---------------------------------------------------------------- the water kernel's segments
def wake_water(segstate, wm, wl, since, rc_seen):
    """Rows whose rock or liquids were written after ``since`` (by other passes or outside):
    count one write in every segment of each (as ``Simulator.invalidate`` does), so the water
    kernel's sleeping segments that read them wake.  Returns the number of rows woken."""
    wcount = segstate[1]
    rcnt = segstate[5]
    nseg = wcount.shape[1]
    n = 0
    for y in range(wl.shape[0]):
        if wl[y] > since or wm[y] > since:
            for g in range(nseg):
                wcount[y, g] += 1
            rcnt[y, 0] += 1
            rc_seen[y] = rcnt[y, 0]
            n += 1
    return n


def absorb_rows(segstate, rc_seen, wl, stamp):
    """Rows the water kernel or a pressure pass wrote (their row counter moved): stamp them.
    Returns the number of rows."""
    rcnt = segstate[5]
    n = 0
    for y in range(wl.shape[0]):
        c = rcnt[y, 0]
        if c != rc_seen[y]:
            rc_seen[y] = c
            wl[y] = stamp
            n += 1
    return n


# ---------------------------------------------------------------- snapshot and changed count
def row_layers(wm, wl, wg, wt, y, since, group_layers):
    """Bit mask of the layers of row y in a group stamped at or after ``since``."""
    g = 0
    if wm[y] >= since:
        g |= 1
    if wl[y] >= since:
        g |= 2
    if wg[y] >= since:
        g |= 4
    if wt[y] >= since:
        g |= 8
    return group_layers[g]


def sync_rows(cells, snap, wm, wl, wg, wt, since, group_layers):
    """snap = cells on every layer group stamped at or after ``since`` (nothing counted)."""
    L = cells.shape[0]
    H = cells.shape[1]
    W = cells.shape[2]
    nw = W >> 3
    for y in range(H):
        lm = row_layers(wm, wl, wg, wt, y, since, group_layers)
        if lm == 0:
            continue
        for k in range(L):
            if (lm >> k) & 1 == 0:
                continue
            a = cells[k, y, : nw * 8].view(np.uint64)
            b = snap[k, y, : nw * 8].view(np.uint64)
            for j in range(nw):
                b[j] = a[j]
            for x in range(nw * 8, W):
                snap[k, y, x] = cells[k, y, x]


def diff_rows(cells, snap, wm, wl, wg, wt, since, group_layers):
    """The number of cells where any layer differs between the world and the snapshot, over
    the layer groups stamped at or after ``since`` (the others are equal by construction);
    those layers of the snapshot become the world's.

    One pass over a stamped row: each 8-cell word's XORs are gathered over the row's stamped
    layers while the snapshot takes the world's words, then the differing cells are counted a
    word at a time (one bit per cell, the bytes summed by shifts).  (Testing a row for any
    change first and copying only changed rows read every row twice: ~1.3x slower on a
    1024x512 world of 8 layers with every row stamped.)"""
    L = cells.shape[0]
    H = cells.shape[1]
    W = cells.shape[2]
    nw = W >> 3
    n = 0
    acc = np.zeros(nw + 1, np.int64)
    for y in range(H):
        lm = row_layers(wm, wl, wg, wt, y, since, group_layers)
        if lm == 0:
            continue
        for x in range(nw * 8, W):
            d = 0
            for k in range(L):
                if (lm >> k) & 1 != 0 and cells[k, y, x] != snap[k, y, x]:
                    d = 1
                    snap[k, y, x] = cells[k, y, x]
            n += d
        for j in range(nw):
            acc[j] = 0
        for k in range(L):
            if (lm >> k) & 1 == 0:
                continue
            a = cells[k, y, : nw * 8].view(np.int64)
            b = snap[k, y, : nw * 8].view(np.int64)
            for j in range(nw):
                v = a[j]
                acc[j] |= v ^ b[j]
                b[j] = v
        for j in range(nw):
            d = acc[j]
            # one bit per differing cell (bits 0-7 of a byte fold onto its bit 0; a sign
            # fill from byte 7 is cut by the mask), then the eight bytes summed by shifts
            # (int64 throughout: nothing wraps, so uncompiled numpy has nothing to warn of)
            t = d | (d >> 4)
            t |= t >> 2
            t = (t | (t >> 1)) & LOW8
            t += t >> 32
            t += t >> 16
            t += t >> 8
            n += t & 0xFF
    return n


row_layers_jit = kernel(row_layers)
sync_rows_jit = kernel(rebind(sync_rows, "sync_rows", row_layers=row_layers_jit))
diff_rows_jit = kernel(rebind(diff_rows, "diff_rows", row_layers=row_layers_jit))
wake_water_jit = kernel(wake_water)
absorb_rows_jit = kernel(absorb_rows)


def _layer_masks(wm, wl, wg, wt, since) -> np.ndarray:
    g = ((wm >= since).astype(np.int64) | ((wl >= since) << 1) | ((wg >= since) << 2)
         | ((wt >= since) << 3))
    return GROUP_LAYERS[g]


def sync_rows_numpy(cells, snap, wm, wl, wg, wt, since, group_layers) -> None:
    """``sync_rows`` for the python engine (numpy bookkeeping; the rules are what it checks)."""
    lm = _layer_masks(wm, wl, wg, wt, since)
    for k in range(cells.shape[0]):
        ys = np.nonzero((lm >> k) & 1)[0]
        snap[k, ys] = cells[k, ys]


def diff_rows_numpy(cells, snap, wm, wl, wg, wt, since, group_layers) -> int:
    lm = _layer_masks(wm, wl, wg, wt, since)
    diff = np.zeros(cells.shape[1:], bool)
    for k in range(cells.shape[0]):
        ys = np.nonzero((lm >> k) & 1)[0]
        cur = cells[k, ys]
        diff[ys] |= cur != snap[k, ys]
        snap[k, ys] = cur
    return int(np.count_nonzero(diff))


# ---------------------------------------------------------------- presence, row by row
def row_bits(cells, wm, wl, wg, wt, since, mats, rowbits, group_layers):
    """rowbits[y] for every row stamped at or after ``since``: bit k (1 <= k < L) set when
    layer k holds anything in row y, bit 16 + i when material mats[i] occurs in it (only the
    stamped groups' bits are recomputed; the others stand)."""
    L = cells.shape[0]
    H = cells.shape[1]
    W = cells.shape[2]
    nw = W >> 3
    nm = mats.shape[0]
    for y in range(H):
        lm = row_layers(wm, wl, wg, wt, y, since, group_layers)
        if lm == 0:
            continue
        bits = rowbits[y]
        for k in range(1, L):
            if (lm >> k) & 1 == 0:
                continue
            a = cells[k, y, : nw * 8].view(np.uint64)
            acc = np.uint64(0)
            for j in range(nw):
                acc |= a[j]
            t = 0
            for x in range(nw * 8, W):
                t |= cells[k, y, x]
            if acc != 0 or t != 0:
                bits |= 1 << k
            else:
                bits &= ~(1 << k)
        if (lm & 1) != 0:
            m8 = cells[0, y, : nw * 8].view(np.uint64)
            for i in range(nm):
                pat = np.uint64(mats[i] * LOW8)
                acc = np.uint64(0)
                for j in range(nw):
                    v = m8[j] ^ pat  # bytes equal to the material become zero bytes
                    # a byte's high bit ends up set iff the byte is zero (no carry leaves a
                    # byte, so nothing wraps: uncompiled numpy would warn about a wrap)
                    acc |= ~(((v & np.uint64(LOW7)) + np.uint64(LOW7)) | v) & np.uint64(HIGH8)
                found = acc != 0
                for x in range(nw * 8, W):
                    if cells[0, y, x] == mats[i]:
                        found = True
                if found:
                    bits |= 1 << (16 + i)
                else:
                    bits &= ~(1 << (16 + i))
        rowbits[y] = bits


row_bits_jit = kernel(rebind(row_bits, "row_bits", row_layers=row_layers_jit))


def row_bits_numpy(cells, wm, wl, wg, wt, since, mats, rowbits, group_layers) -> None:
    lm = _layer_masks(wm, wl, wg, wt, since)
    for k in range(1, cells.shape[0]):
        ys = np.nonzero((lm >> k) & 1)[0]
        here = cells[k, ys].any(axis=1)
        rowbits[ys] = np.where(here, rowbits[ys] | (1 << k), rowbits[ys] & ~(1 << k))
    ys = np.nonzero(lm & 1)[0]
    for i, m in enumerate(mats):
        here = (cells[0, ys] == m).any(axis=1)
        bit = 1 << (16 + i)
        rowbits[ys] = np.where(here, rowbits[ys] | bit, rowbits[ys] & ~bit)
