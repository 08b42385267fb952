"""A tick in pieces: one tick's rows spread over several calls, bit-identical to a whole tick.

In Profundis ran its field line by line so that a frame could compute just part of it.  Here
``Simulator.step_rows(max_rows)`` runs the current tick's work a band of rows at a time, in the
tick's own order, and keeps everything the tick carries between pieces.  A tick's work is the
pipeline's passes in order (``simulation/passes.py``), each worth H rows:

- the water pass is split by rows: its pre-pass (feeding other writers' rows to the segment
  sleep, and for the pressure rules the pressure pass) runs with its first piece, the scan
  (``water.water_tick`` with a row range) a band at a time from the bottom row up, and its
  bookkeeping (the pressure pass's changed-count correction, stamping the rows it wrote) with
  its last piece;
- every other pass runs whole inside the piece that reaches it (it costs its H rows of the
  budget; a piece may therefore run more rows than asked).

Why any split is exact.  The water scan is sequential over rows, bottom-up; within a tick
everything a row's processing reads from earlier rows is in arrays that outlive the call
(the nocalc marks ``mark``, the changed-count row copies ``touch``, the segment sleep
``segstate``) or is a function of the row alone (the nocalc stamp H - y, the scan direction
(y + tick) & 1, the copy stamps tc * (H + 1) + y + 1).  Running rows [a, H) in one call and
[0, a) in the next executes the very same statements in the very same order as one call, as
long as nothing else touches those arrays or the world in between -- and a pass starts only
after the previous pass's last row, as in a whole tick.  The per-tick state of the pipeline
(snapshot synced at the tick's start, the row stamps, ``stats``, the ledger, ``hits``) is kept
in the ``PartialTick`` and on the Simulator exactly as ``Simulator._pipeline`` keeps it for
``step(1)``; the tick's end (quiet verdict, changed count from the snapshot, tick + 1) runs
with the last piece.  Water-only worlds take the pipeline's water pass (the same kernel as
the fast path, same results: tests compare ``force_pipeline`` with the fast path).

The lag it adds (what a reader between two pieces sees): rows below the split already show
the new tick, rows above it the previous one, so the picture can show a tick half done (as In
Profundis did) and is at most one tick behind; water can appear doubled or missing for a
frame across the split row.  The world is exact again whenever no tick is in progress.  A
writer (painting, pouring) that edits between two pieces edits a half-done tick: the result is
still consistent (every edit is reported through ``invalidate``, which then always feeds the
segment sleep), but it is no longer the whole-tick result; callers that need it finish the
tick first (``Simulator.finish_tick``).
"""

from __future__ import annotations

from inprofundis_tui.simulation import passes as P
from inprofundis_tui.simulation import rowsleep as RS
from inprofundis_tui.simulation import water as W


class WaterSplit:
    """The pipeline's water pass (``passes._water_pass``) run a band of rows at a time."""

    def __init__(self, ctx: P.TickContext):
        sim = ctx.sim
        wd = sim.world
        self.ctx = ctx
        rs = ctx.rows
        numba = sim.engine == "numba"
        self.numba = numba
        self.base = rs.begin_pass()
        (RS.wake_water_jit if numba else RS.wake_water)(sim._segstate, rs.wm, rs.wl,
                                                        rs.water_clock, rs.rc_seen)
        self.fn = W.rows_function(sim._rules_id, sim.engine)
        self.nlog = 0
        self.plog = None
        if sim._rules_id == W.RULES_PRESSURE:
            self.psave, self.pvalid = W.pressure_state(sim._segstate, wd.water)
            self.nlog, self.plog = W.pressure_pre_function(sim.engine)(
                wd.mat, wd.water, wd.flags, sim._solid, sim._segstate, self.psave, self.pvalid)

    def rows(self, y_hi: int, y_lo: int) -> None:
        """Scan rows y_hi - 1 down to y_lo (the caller goes bottom-up without gaps)."""
        sim = self.ctx.sim
        wd = sim.world
        self.fn(wd.mat, wd.water, wd.flags, sim._solid, sim.seed32, self.ctx.tick, sim._mark,
                sim._touch, sim._tcnt, sim._segstate, self.ctx.tc, y_lo, y_hi)

    def end(self) -> int:
        sim = self.ctx.sim
        rs = self.ctx.rows
        if self.nlog > 0:  # (its count is unused by the pipeline; it clears the pass's marks)
            from inprofundis_tui.simulation import pressure as PR

            corr = PR.changed_correction_jit if self.numba else PR.changed_correction
            corr(sim.world.water, sim.world.flags, self.plog, self.psave[3], self.nlog)
        n = (RS.absorb_rows_jit if self.numba else RS.absorb_rows)(sim._segstate, rs.rc_seen,
                                                                   rs.wl, self.base + 1)
        rs.water_clock = self.base + rs.height + 1
        rs.stats[0] += n
        return n


#: Passes that can run in row bands (name -> the class that does it).
SPLITTABLE = {"water": WaterSplit}


class PartialTick:
    """The state of one tick in progress: which pass, which row, and the tick's context."""

    def __init__(self, passes, ctx: P.TickContext, since: int):
        self.passes = passes
        self.ctx = ctx
        self.since = since
        self.k = 0  # the pass being run
        self.y = ctx.sim.world.height  # rows of pass k still to run: [0, y)
        self.split = None  # the split pass in progress
        self.ran = 0  # rows the last ``advance`` ran

    def advance(self, budget: int) -> bool:
        """Run about ``budget`` rows (at least one row or one whole pass); True when the
        tick's passes are all done."""
        h = self.ctx.sim.world.height
        budget = max(1, int(budget))
        start = self.rows_done
        try:
            return self._advance(budget, h)
        finally:
            self.ran = self.rows_done - start if self.k < len(self.passes) else (
                self.rows_total - start)

    def _advance(self, budget: int, h: int) -> bool:
        while budget > 0 and self.k < len(self.passes):
            p = self.passes[self.k]
            cls = SPLITTABLE.get(p.name)
            if cls is None:
                p.run(self.ctx)
                budget -= h
                self.k += 1
                continue
            if self.split is None:
                self.split = cls(self.ctx)
            n = min(budget, self.y)
            self.split.rows(self.y, self.y - n)
            self.y -= n
            budget -= n
            if self.y == 0:
                self.split.end()
                self.split = None
                self.k += 1
                self.y = h
        return self.k >= len(self.passes)

    @property
    def rows_done(self) -> int:
        """Rows of the tick's work done so far (H per pass)."""
        return self.k * self.ctx.sim.world.height + (self.ctx.sim.world.height - self.y)

    @property
    def rows_total(self) -> int:
        return len(self.passes) * self.ctx.sim.world.height
