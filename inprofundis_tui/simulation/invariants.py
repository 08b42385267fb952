"""Invariants of a running world, checked after every tick inside one compiled loop.

Used by ``inprofundis stress`` (``simulation/stress.py``).  ``CheckedSimulator.run(n)`` runs n
ticks exactly as ``Simulator.step(n)`` does -- the same per-tick kernels, the same sleeping
bookkeeping kept across the call -- and after each tick checks, in this order (the codes of
``INVARIANTS``):

- ``ledger``: each fluid's total equals its ledger (start + created - destroyed, from
  ``Simulator.ledger``; the water kernel creates and destroys nothing);
- ``amount``: a cell's liquids total 0..8 units, and so do its gases (a separate capacity,
  ``core.world``); uint8 layers cannot go below 0;
- ``in_solid``: a solid cell holds no fluid;
- ``dry_flags``: no flow-direction flags on a cell without liquid ("an empty cell carries no
  flags");
- ``changed_count``: the kernel's changed count equals the cells where any layer differs from
  the previous tick -- compared against a copy of the layers kept here;
- ``rest_kept``: once a tick changed nothing, no later tick of the run changes anything.

Why the checks live in a compiled loop: a multi-tick call keeps the sleeping of settled segments
(most of the speed on big worlds), while a Python-side check would need one call per tick,
and so an all-awake scan every tick.  The loop is checked against the shipped path: the stress
command reruns every world through ``Simulator.step`` and compares counts and hashes.

Data-driven over the world schema (``core.world.LAYERS``, ``core.materials.FLUIDS``): the check
reads the ``cells`` array and the layer indices of the fluids, liquids and gases, so a new
fluid or layer is checked without an edit here.  What is *run* is the water kernel only
(``CheckedSimulator`` refuses a world that needs other passes); when more phenomena land,
their passes go into ``checked_ticks``' tick beside it.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core import world as WL
from inprofundis_tui.core.jitconfig import kernel
from inprofundis_tui.simulation import water as W
from inprofundis_tui.simulation.engine import Simulator, seed32

#: Fluids in ledger order (fluid ids), and the ``cells`` plane of each.
FLUIDS = M.FLUID_NAMES
FLUID_PLANES = np.array(WL.FLUID_LAYERS, np.int64)
IS_GAS = np.array([1 if f in M.GASES else 0 for f in range(M.NFLUID)], np.int64)
MAT_PLANE = WL.LAYER_INDEX["mat"]
FLAGS_PLANE = WL.LAYER_INDEX["flags"]
FLOW_BITS = int(WL.FLAG_HAS_DIR | WL.FLAG_DIR_RIGHT)

#: Invariant names; a violation's code is its index + 1 (0 = none).
INVARIANTS = ("ledger", "amount", "in_solid", "dry_flags", "changed_count", "rest_kept")
LEDGER, AMOUNT, IN_SOLID, DRY_FLAGS, CHANGED_COUNT, REST_KEPT = range(1, 7)

#: report array layout: code, tick index in the run, x, y, got, want
REPORT_LEN = 6
CAP = M.CAPACITY
assert M.NCELL <= 63, "solid_bits holds one bit per cell material"
SOLID_BITS = int(sum(1 << int(m) for m in np.nonzero(M.SOLID)[0]))


@kernel
def check_tick(cells, fluid_planes, is_gas, solid_bits, prev, expect, changed, liq, gas, dif,
               report):
    """Check one tick's result; ``prev`` (a copy of ``cells`` after the previous tick) is
    updated to this one.  Returns the first violated code (0: none) and fills ``report[2:]``
    with its cell and values (x = y = -1 for a whole-world invariant).

    solid_bits: bit m set when material m blocks fluids (a shift instead of a table lookup, so
    the row loops vectorise).  liq, gas, dif: int32 (W,) scratch rows.  The loops are kept
    simple on purpose -- one pass per layer and row -- so LLVM vectorises them; a cell is
    located only in a row already known to hold a violation.
    """
    L = cells.shape[0]
    H = cells.shape[1]
    W_ = cells.shape[2]
    nf = fluid_planes.shape[0]
    code = 0
    totals = np.zeros(nf, np.int64)
    differ = 0
    for y in range(H):
        for x in range(W_):
            liq[x] = 0
            gas[x] = 0
            dif[x] = 0
        for k in range(L):
            row = cells[k, y]
            pr = prev[k, y]
            for x in range(W_):
                dif[x] |= np.int32(row[x] != pr[x])
                pr[x] = row[x]
        for f in range(nf):
            row = cells[fluid_planes[f], y]
            acc = gas if is_gas[f] != 0 else liq
            tot = 0
            for x in range(W_):
                v = np.int32(row[x])
                tot += v
                acc[x] += v
            totals[f] += tot
        fr = cells[FLAGS_PLANE, y]
        mr = cells[MAT_PLANE, y]
        bad = 0
        d = 0
        for x in range(W_):
            d += dif[x]
            s = np.int32((solid_bits >> np.int64(mr[x])) & 1)
            wet = np.int32(liq[x] > 0)
            some = np.int32(liq[x] + gas[x] > 0)
            flow = np.int32((fr[x] & FLOW_BITS) != 0)
            bad |= np.int32(liq[x] > CAP) | np.int32(gas[x] > CAP) | (some & s) | ((1 - wet) & flow)
        differ += d
        if bad != 0 and code == 0:
            for x in range(W_):
                s = (solid_bits >> np.int64(mr[x])) & 1
                if liq[x] > CAP or gas[x] > CAP:
                    code = AMOUNT
                elif liq[x] + gas[x] > 0 and s != 0:
                    code = IN_SOLID
                elif liq[x] == 0 and (fr[x] & FLOW_BITS) != 0:
                    code = DRY_FLAGS
                if code != 0:
                    report[2] = x
                    report[3] = y
                    if code == DRY_FLAGS:
                        report[4] = fr[x]
                    elif code == AMOUNT and gas[x] > CAP:
                        report[4] = gas[x]
                    else:
                        report[4] = liq[x] + gas[x]
                    report[5] = CAP if code == AMOUNT else 0
                    break
    for f in range(nf):
        if totals[f] != expect[f]:  # the ledger outranks the per-cell findings
            report[2] = -1
            report[3] = -1
            report[4] = totals[f]
            report[5] = expect[f]
            return LEDGER
    if code == 0 and differ != changed:
        code = CHANGED_COUNT
        report[2] = -1
        report[3] = -1
        report[4] = changed
        report[5] = differ
    return code


@kernel
def checked_ticks(cells, mat, water, flags, solid, seed, tick0, rules, mark, touch, tcnt,
                  segstate, out_changed, fluid_planes, is_gas, solid_bits, prev, expect, fault,
                  hist, report, rest0):
    """``water.water_ticks`` with ``check_tick`` after every tick.  Stops at the first violation
    (``report[0]`` its code, ``report[1]`` the tick index) and returns the ticks run.

    mat, water, flags: views of ``cells``.  fault (tick index, x, y): before that tick, one
    unit of water is added at (x, y) -- the stress command's self-test; tick index -1: no
    fault.  hist (k, L, H, W): every layer after each of the first k ticks (k = 0: nothing
    recorded).  rest0 != 0: an earlier run already had a tick that changed nothing.
    """
    segstate[:] = 0  # the same call-level bookkeeping as water.water_ticks
    touch[0:2] = 0
    tcnt[:] = 0
    W_ = cells.shape[2]
    liq = np.zeros(W_, np.int32)
    gas = np.zeros(W_, np.int32)
    dif = np.zeros(W_, np.int32)
    rest = rest0 != 0
    for i in range(out_changed.shape[0]):
        if i == fault[0]:
            water[fault[2], fault[1]] += 1
        if rules == W.RULES_CLASSIC:
            c = W.water_tick_classic(
                mat, water, flags, solid, seed, tick0 + i, mark, touch, tcnt, segstate, i + 1
            )
        elif rules == W.RULES_PRESSURE:
            # The one-tick pressure kernel (pass + level rules, no skipping across ticks):
            # the rerun through Simulator.step checks the skipping against it.
            c = W.water_tick_pressure_jit(
                mat, water, flags, solid, seed, tick0 + i, mark, touch, tcnt, segstate, i + 1
            )
        else:
            c = W.water_tick_level(
                mat, water, flags, solid, seed, tick0 + i, mark, touch, tcnt, segstate, i + 1
            )
        out_changed[i] = c
        code = check_tick(cells, fluid_planes, is_gas, solid_bits, prev, expect, c, liq, gas,
                          dif, report)
        if code == 0 and rest and c != 0:
            code = REST_KEPT
            report[2] = -1
            report[3] = -1
            report[4] = c
            report[5] = 0
        if c == 0:
            rest = True
        if i < hist.shape[0]:
            hist[i] = cells
        if code != 0:
            report[0] = code
            report[1] = i
            return i + 1
    return out_changed.shape[0]


class CheckedSimulator(Simulator):
    """A numba Simulator whose ``run`` checks the invariants after every tick (water-only
    worlds: the pass the checked loop runs)."""

    def __init__(self, world, rules: str = W.DEFAULT_RULES):
        super().__init__(world, rules=rules, engine="numba")
        passes = [p.name for p in self.active_passes()]
        if passes not in ([], ["water"]):
            raise ValueError(f"the checked loop runs the water kernel only, this world needs "
                             f"{passes}")
        self.start = np.array([world.fluid(f).sum(dtype=np.int64) for f in range(M.NFLUID)])
        self._prev = world.cells.copy()
        self.rest = False  # a tick changed nothing (carried across runs)

    def expected_units(self) -> np.ndarray:
        """Each fluid's ledger: start + created - destroyed."""
        return self.start + self.ledger[:, 0] - self.ledger[:, 1]

    def run(self, ticks: int, fault=None, record: bool = False):
        """Run ``ticks`` ticks with checks.  Returns (changed per tick run, violation or None,
        history or None).  A violation is a dict: invariant, tick (the world's tick number),
        x, y (None for a whole-world invariant), got, want.  ``fault``: (tick index, x, y)."""
        wd = self.world
        out = np.zeros(ticks, np.int64)
        report = np.zeros(REPORT_LEN, np.int64)
        hist = np.zeros(((ticks if record else 0),) + wd.cells.shape, np.uint8)
        fault_arr = np.array(fault if fault is not None else (-1, 0, 0), np.int64)
        n = checked_ticks(
            wd.cells, wd.mat, wd.water, wd.flags, self._solid, seed32(wd.seed), wd.tick,
            self._rules_id, self._mark, self._touch, self._tcnt, self._segstate, out,
            FLUID_PLANES, IS_GAS, SOLID_BITS, self._prev, self.expected_units(), fault_arr,
            hist, report, int(self.rest),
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
