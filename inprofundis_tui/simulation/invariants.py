"""Invariants of a running world, checked after every tick inside one compiled loop.

Used by ``inprofundis stress`` (``simulation/stress.py``).  ``CheckedSimulator.run(n)`` runs n
ticks exactly as ``Simulator.step(n)`` does -- the same per-tick kernels, the same sleeping
bookkeeping kept across the call -- and after each tick checks, in this order (the codes of
``INVARIANTS``):

- ``ledger``: each fluid's total equals its ledger (start + created - destroyed; no reaction
  creates or destroys a fluid yet, so: the start total);
- ``amount``: a cell's liquids total 0..8 units (uint8 arrays cannot go below 0);
- ``in_solid``: a solid cell holds no fluid;
- ``dry_flags``: flow flags only on cells that hold fluid ("an empty cell carries no flags");
- ``changed_count``: the kernel's changed count equals the cells whose state (fluids, flags or
  material) differs from the previous tick -- compared against a copy kept here;
- ``rest_kept``: once a tick changed nothing, no later tick of the run changes anything.

Why the checks live in a compiled loop: a multi-tick call keeps the sleeping of settled segments
(most of the speed on big worlds), while a Python-side check would need one call per tick,
and so an all-awake scan every tick.  The loop is checked against the shipped path: the stress
command reruns every world through ``Simulator.step`` and compares counts and hashes.

Data-driven over fluids: ``FLUIDS`` names the World arrays that hold fluid units; the check
takes them as one tuple, so a new fluid is a new name there (and, when reactions arrive, its
created/destroyed counts go into ``ledger``).  When core/ lists a world's fluids in a schema,
read ``FLUIDS`` from it.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.simulation import water as W
from inprofundis_tui.simulation.engine import Simulator, seed32
from inprofundis_tui.simulation.jitconfig import kernel

#: World attributes holding fluid units (uint8, H x W, 0..8), in ledger order.
FLUIDS = ("water",)

#: Invariant names; a violation's code is its index + 1 (0 = none).
INVARIANTS = ("ledger", "amount", "in_solid", "dry_flags", "changed_count", "rest_kept")
LEDGER, AMOUNT, IN_SOLID, DRY_FLAGS, CHANGED_COUNT, REST_KEPT = range(1, 7)

#: report array layout: code, tick index in the run, x, y, got, want
REPORT_LEN = 6
CAP = M.CAPACITY
assert len(M.MATERIALS) <= 63, "solid_bits holds one bit per material"
SOLID_BITS = int(sum(1 << int(m) for m in np.nonzero(M.SOLID)[0]))


@kernel
def check_tick(mat, flags, fluids, solid_bits, prev, ledger, changed, liq, dif, report):
    """Check one tick's result; ``prev`` (nf + 2, H, W) holds the previous state (fluids,
    flags, mat) and is updated to this one.  Returns the first violated code (0: none) and fills
    ``report[2:]`` with its cell and values (x = y = -1 for a whole-world invariant).

    solid_bits: bit m set when material m blocks fluids (a shift instead of a table lookup, so
    the row loops vectorise).  liq, dif: int32 (W,) scratch rows.  The loops are kept simple on
    purpose -- one pass per array and row -- so LLVM vectorises them; a cell is located only in
    a row already known to hold a violation.
    """
    H, W = flags.shape
    nf = len(fluids)
    code = 0
    totals = np.zeros(nf, np.int64)
    differ = 0
    for y in range(H):
        for x in range(W):
            liq[x] = 0
            dif[x] = 0
        for i in range(nf):
            row = fluids[i][y]
            pr = prev[i, y]
            tot = 0
            for x in range(W):
                v = np.int32(row[x])
                tot += v
                liq[x] += v
                dif[x] |= np.int32(row[x] != pr[x])
                pr[x] = row[x]
            totals[i] += tot
        fr = flags[y]
        mr = mat[y]
        pf = prev[nf, y]
        pm = prev[nf + 1, y]
        bad = 0
        for x in range(W):
            dif[x] |= np.int32(fr[x] != pf[x]) | np.int32(mr[x] != pm[x])
            pf[x] = fr[x]
            pm[x] = mr[x]
            s = np.int32((solid_bits >> np.int64(mr[x])) & 1)
            wet = np.int32(liq[x] > 0)
            bad |= np.int32(liq[x] > CAP) | (wet & s) | ((1 - wet) & np.int32(fr[x] != 0))
        d = 0
        for x in range(W):
            d += dif[x]
        differ += d
        if bad != 0 and code == 0:
            for x in range(W):
                s = (solid_bits >> np.int64(mr[x])) & 1
                if liq[x] > CAP:
                    code = AMOUNT
                elif liq[x] > 0 and s != 0:
                    code = IN_SOLID
                elif liq[x] == 0 and fr[x] != 0:
                    code = DRY_FLAGS
                if code != 0:
                    report[2] = x
                    report[3] = y
                    report[4] = fr[x] if code == DRY_FLAGS else liq[x]
                    report[5] = CAP if code == AMOUNT else 0
                    break
    for i in range(nf):
        if totals[i] != ledger[i]:  # the ledger outranks the per-cell findings
            code = LEDGER
            report[2] = -1
            report[3] = -1
            report[4] = totals[i]
            report[5] = ledger[i]
            return code
    if code == 0 and differ != changed:
        code = CHANGED_COUNT
        report[2] = -1
        report[3] = -1
        report[4] = changed
        report[5] = differ
    return code


@kernel
def checked_ticks(mat, water, flags, fluids, solid, solid_bits, seed, tick0, rules, mark, touch, tcnt,
                  segstate, out_changed, prev, ledger, fault, hist, report, rest0):
    """``water.water_ticks`` with ``check_tick`` after every tick.  Stops at the first violation
    (``report[0]`` its code, ``report[1]`` the tick index) and returns the ticks run.

    fault (tick index, x, y): before that tick, one unit of water is added at (x, y) -- the
    stress command's self-test; tick index -1: no fault.  hist (k, nf + 1, H, W): the fluids and
    flags after each of the first k ticks (k = 0: nothing recorded).  rest0 != 0: an earlier
    run already had a tick that changed nothing.
    """
    segstate[:] = 0  # the same call-level bookkeeping as water.water_ticks
    touch[0:2] = 0
    tcnt[:] = 0
    nf = len(fluids)
    liq = np.zeros(flags.shape[1], np.int32)
    dif = np.zeros(flags.shape[1], np.int32)
    rest = rest0 != 0
    for i in range(out_changed.shape[0]):
        if i == fault[0]:
            water[fault[2], fault[1]] += 1
        if rules == W.RULES_CLASSIC:
            c = W.water_tick_classic(
                mat, water, flags, solid, seed, tick0 + i, mark, touch, tcnt, segstate, i + 1
            )
        else:
            c = W.water_tick_level(
                mat, water, flags, solid, seed, tick0 + i, mark, touch, tcnt, segstate, i + 1
            )
        out_changed[i] = c
        code = check_tick(mat, flags, fluids, solid_bits, prev, ledger, c, liq, dif, report)
        if code == 0 and rest and c != 0:
            code = REST_KEPT
            report[2] = -1
            report[3] = -1
            report[4] = c
            report[5] = 0
        if c == 0:
            rest = True
        if i < hist.shape[0]:
            for j in range(nf):
                hist[i, j] = fluids[j]
            hist[i, nf] = flags
        if code != 0:
            report[0] = code
            report[1] = i
            return i + 1
    return out_changed.shape[0]


class CheckedSimulator(Simulator):
    """A numba Simulator whose ``run`` checks the invariants after every tick."""

    def __init__(self, world, rules: str = W.DEFAULT_RULES):
        super().__init__(world, rules=rules, engine="numba")
        self.ledger = np.array([self.fluid(n).sum(dtype=np.int64) for n in FLUIDS], np.int64)
        self._prev = self._snapshot()
        self.rest = False  # a tick changed nothing (carried across runs)

    def fluid(self, name: str) -> np.ndarray:
        return getattr(self.world, name)

    def _snapshot(self) -> np.ndarray:
        wd = self.world
        return np.stack([self.fluid(n) for n in FLUIDS] + [wd.flags, wd.mat]).astype(np.uint8)

    def run(self, ticks: int, fault=None, record: bool = False):
        """Run ``ticks`` ticks with checks.  Returns (changed per tick run, violation or None,
        history or None).  A violation is a dict: invariant, tick (the world's tick number),
        x, y (None for a whole-world invariant), got, want.  ``fault``: (tick index, x, y)."""
        wd = self.world
        out = np.zeros(ticks, np.int64)
        report = np.zeros(REPORT_LEN, np.int64)
        hist = np.zeros((ticks if record else 0, len(FLUIDS) + 1, wd.height, wd.width), np.uint8)
        fault_arr = np.array(fault if fault is not None else (-1, 0, 0), np.int64)
        fluids = tuple(self.fluid(n) for n in FLUIDS)
        n = checked_ticks(
            wd.mat, wd.water, wd.flags, fluids, self._solid, SOLID_BITS, seed32(wd.seed), wd.tick,
            self._rules_id, self._mark, self._touch, self._tcnt, self._segstate, out,
            self._prev, self.ledger, fault_arr, hist, report, int(self.rest),
        )
        violation = None
        if report[0] != 0:
            x, y = int(report[2]), int(report[3])
            violation = {
                "invariant": INVARIANTS[report[0] - 1],
                "tick": wd.tick + int(report[1]),
                "x": x if x >= 0 else None,
                "y": y if y >= 0 else None,
                "got": int(report[4]),
                "want": int(report[5]),
            }
        self.rest = self.rest or bool((out[:n] == 0).any())
        wd.tick += n
        return out[:n], violation, (hist[:n] if record else None)
