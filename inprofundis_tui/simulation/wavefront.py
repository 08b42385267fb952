"""Several ticks at once, bit-identical to one thread: the wavefront across ticks (issue 9).

``water_ticks`` (``simulation/water.py``) runs a water-only world's ticks one after another.
This module runs the same ticks on T threads: thread k runs ticks k, k + T, k + 2T, ... of the
call, each tick a band of rows at a time from the bottom up (``water_tick`` with its row range,
the very kernel a tick in pieces runs: ``simulation/partial.py``), each tick following the one
before it a few rows behind.  Under the ``pressure`` rules each tick's pressure pass is built
bottom-up by the same thread, a few rows at a time behind the tick before
(``simulation/pressure_up.py``, the very moves of ``pressure.pressure_pass``), and the tick's
scan follows its pass (see "Pressure" below).

Why it is exact.  Processing row y of a tick (``water_tick``'s loop body for y, then the count
of row y + 1 that ends it) reads and writes exactly:

- the cells of rows y and y + 1 (water falls into y + 1; sideways moves and the plateau scan
  stay in row y and read row y + 1; the word skip reads row y; ``mat`` is only read);
- the segment sleep ``segstate`` of rows y and y + 1 (``wcount``, ``rcnt``: the reach sums read
  rows y and y + 1 of the reach, writes go to rows y and y + 1) and the per-segment verdicts of
  row y (``quiet``, ``seen``, ``reach_*``, ``seen_row``);
- the tick's own scratch: the nocalc ``mark`` row (stamps H - y, reset by the tick's first
  band), the changed-count log ``touch`` (slots y & 1 and (y + 1) & 1, stamped
  ``tc * (H + 1) + y + 1``), and its changed count;
- after row 0, the count of row 0 (row 0 and ``touch``).

So row y of tick i is final once tick i has processed row y - 1 (the last one that writes it),
and tick i + 1 may process rows [a, b) once tick i has finished every row >= a - 1: what tick i
still has to do touches rows <= a - 1, what tick i + 1 does touches rows >= a.  The two sets
of operations touch disjoint data, so running them in either order, or at the same time, gives
the sequential result -- by induction over every pair of ticks in flight (tick i - 1 is below
tick i by at least the lag whenever tick i runs, and so on down).  The lag used is ``LAG`` = 2
(one spare row; ``docs/threads.md``'s bound): ticks in flight stay at least three rows apart.
For a = 0 the bound means tick i is finished, row 0's count included.

Per tick in flight: its own ``mark``, ``touch`` and ``tcnt`` (one set per thread: thread k's
ticks run one after another), its own tick number and ``tc`` (i + 1, as ``water_ticks`` gives:
the ``touch`` stamps ``tc * (H + 1) + y + 1`` lie in ``[tc * (H + 1) + 1, tc * (H + 1) + H + 1]``,
disjoint between ticks, so a thread's log never mistakes a stamp of its previous tick for its
own).  ``segstate`` is per row and shared: the rows a tick writes are never those another tick
in flight reads.  A tick's changed count is the sum of its bands' counts -- exactly what one
thread returns (every row is counted once, by the band that finishes it).

Synchronisation: one progress value per tick (``done[i]``: every row >= done[i] is finished)
and one ``threading.Condition``; the kernels release the GIL (``jitconfig``: nogil=True), so
the threads run at once.  The Condition's lock orders each band's writes before the progress
that announces them.  Band sizes and timing do not matter for the result, only the order
above: bands are sized from the time the thread's previous tick took (``BAND_SECONDS`` a band,
at least ``BANDS_MIN`` bands a tick), a tick that has caught up with the one before runs as far
as the bound allows, and bands differ from tick to tick.

Pressure.  ``pressure_pass`` reads the whole world before it moves anything, so it cannot run
before the tick ahead is finished everywhere.  ``pressure_up`` computes the same pass from the
bottom up instead: taking row q reads rows q - 1 .. q + 1 of the world as the tick before left
it (final once that tick is done with row q - 2) and writes only cells of bodies already closed
(rows >= q), and it says how far down the scan of its own tick may go (below every body still
open and every move still waiting).  So tick i's thread, before each band, takes its pass as
far as tick i - 1's progress allows, runs the band no lower than both bounds, and then makes
the pass's changed-count correction for the rows that band finished (before announcing them:
tick i + 1 reads them next).  What each touches is disjoint by these bounds, as for the scan.

``interleaved`` runs the very same band operations on one thread in a random order that obeys
the lag (the tests' tool: it explores orders a real run rarely takes, and with ``lag=0`` it
shows the bound is not vacuous: results change).
"""

from __future__ import annotations

import threading
import time

import numpy as np

from inprofundis_tui.simulation import pressure_up as PU
from inprofundis_tui.simulation import water as W

#: Tick i + 1 runs rows [a, b) once tick i has finished every row >= a - LAG (exact: 1).
LAG = 2
#: Rows per band of a thread's first tick (a band is one kernel call and one progress update).
BAND = 32
#: After that, a band is sized to take about this much CPU time (the thread's previous tick,
#: measured with ``time.thread_time``: a thread waiting for a core does not count), within
#: [BAND_MIN, H // BANDS_MIN] rows: a band costs a kernel call and a handshake (~5-50 us, more
#: when the two threads share a core), and a tick follows the one before it about a band
#: behind, so a tick of few bands would mostly wait.  A tick that waits runs as many rows as
#: the tick before allows (at most a band), not a whole band.
BAND_SECONDS = 2e-3
BAND_MIN = 8
BANDS_MIN = 16
#: A thread retires once a tick of its took less CPU time than this (the world is quiet: the
#: threads would only take turns); the caller's thread then runs the rest alone.
QUIET_SECONDS = 1e-3
#: Under pressure the threads do ~1.45x one thread's work (CPU time; the bottom-up pass costs
#: twice the one-thread pass), which pays only when the machine gives them two cores: once
#: this thread has claimed ``CROWDED_AFTER`` ticks, if the process got less than
#: ``CROWDED_CORES`` cores since the call began (CPU time of every thread over wall time), the
#: helpers retire and the rest runs on one thread (exact, like any split).  Measured with one
#: core kept busy by another process: wet cave 2.07 ms a tick on one thread, 3.33 on two.
CROWDED_AFTER = 4
CROWDED_CORES = 1.5
#: Rulesets the wavefront runs (pressure: its pass built bottom-up behind the tick before,
#: ``simulation/pressure_up.py``).
RULES = (W.RULES_CLASSIC, W.RULES_LEVEL, W.RULES_PRESSURE)


def can_thread(rules_id: int) -> bool:
    return rules_id in RULES


class Scratch:
    """One tick in flight's own buffers (``mark``, ``touch``, ``tcnt``; under pressure the
    bottom-up pass's, ``up``), one set per thread."""

    def __init__(self, width: int):
        self.mark = np.zeros(width, np.int64)
        self.touch = np.zeros((8, width), np.int64)
        self.tcnt = np.zeros(2, np.int64)
        self.up = None

    def fits(self, width: int) -> bool:
        return self.mark.shape[0] == width

    def up_for(self, height: int, width: int, cap: int) -> PU.UpScratch:
        """The pressure pass's arrays for ``cap`` runs (made on first use, kept while big
        enough: zeroed pages cost nothing until touched)."""
        if self.up is None or not self.up.fits(height, width, cap):
            self.up = PU.UpScratch(height, width, cap)
        return self.up


def bands(height: int, band: int) -> list[tuple[int, int]]:
    """The bands (a, b) of one tick in scan order: rows b-1 down to a, bottom band first."""
    out = []
    b = height
    while b > 0:
        a = max(b - band, 0)
        out.append((a, b))
        b = a
    return out


def bands_random(height: int, rng: np.random.Generator, most: int) -> list[tuple[int, int]]:
    """One tick's bands of random sizes 1 .. ``most`` (the tests' orders)."""
    out = []
    b = height
    while b > 0:
        a = max(b - int(rng.integers(1, most + 1)), 0)
        out.append((a, b))
        b = a
    return out


class Wavefront:
    """``len(out)`` ticks of a water-only world from tick ``tick0`` (``water_ticks``' loop,
    any ruleset: ``pressure`` given for the pressure rules) with len(scratch) ticks in
    flight.  ``fn``: the row-range kernel (``water.rows_function``).  ``awake``: as
    ``water_ticks`` (1 clears the segment sleep).  ``band``: rows per band (None: sized from
    the time a tick takes, ``BAND_SECONDS``); ``lag``: the bound above (tests vary both).  The
    bands of one tick need not be those of another: the bound is in rows."""

    def __init__(self, fn, mat, water, flags, solid, seed, tick0, segstate, out, scratch,
                 awake, band=None, lag=LAG, pressure=None):
        self.fn = fn
        self.args = (mat, water, flags, solid, int(seed))
        self.water = water
        #: Under the pressure rules: (open mask, its bit rows); each tick's pass is then built
        #: bottom-up behind the tick before (``pass_bound``) and its changed-count correction
        #: made band by band (``correct``).
        self.pressure = pressure
        #: Runs a pass can meet: the water's mass is that of the call's start throughout.
        self.cap = PU.run_cap(*water.shape, int(water.sum(dtype=np.int64))) if pressure else 0
        self.started = [False] * out.shape[0]  # tick i's pass begun
        self.final = [water.shape[0]] * out.shape[0]  # rows >= final[i] of tick i corrected
        self.tick0 = int(tick0)
        self.segstate = segstate
        self.out = out
        self.scratch = scratch
        self.lag = int(lag)
        self.h = water.shape[0]
        self.band = None if band is None else max(1, int(band))
        self.bands = bands(self.h, self.band or BAND)
        if awake != 0:
            segstate[...] = 0
        for s in scratch:
            s.touch[0:2] = 0  # stamps (as water_ticks: per call)
            s.tcnt[:] = 0
        out[:] = 0

    def need(self, a: int) -> int:
        """The progress the tick before must have reached for a band starting at row a."""
        return max(a - self.lag, 0)

    def lowest(self, before: int) -> int:
        """The lowest row a tick may run down to while the tick before it has finished every
        row >= ``before`` (the bound: ``before + lag``; 0 once that tick is finished)."""
        return 0 if before <= 0 else before + self.lag

    def rows_per_band(self, seconds: float | None) -> int:
        """The most rows of a band of a thread's next tick, given the CPU time its previous
        tick took: ``BAND_SECONDS`` of work, and at least ``BANDS_MIN`` bands a tick (a tick
        follows the one before it a band behind: with few bands it would mostly wait)."""
        if self.band is not None:
            return self.band
        if seconds is None:
            return BAND
        rows = int(self.h * BAND_SECONDS / max(seconds, 1e-9))
        return max(min(rows, self.h // BANDS_MIN), BAND_MIN)

    def run_band(self, i: int, a: int, b: int, slot: int | None = None) -> None:
        mat, water, flags, solid, seed = self.args
        s = self.scratch[i % len(self.scratch) if slot is None else slot]
        c = self.fn(mat, water, flags, solid, seed, self.tick0 + i, s.mark, s.touch, s.tcnt,
                    self.segstate, i + 1, a, b)
        self.out[i] += c

    def pass_bound(self, i: int, slot: int, before: int, most: int | None = None) -> int:
        """Tick i's pressure pass taken as far as the tick before allows (it has finished every
        row >= ``before``; 0: finished, or no tick before): taking row q reads rows q - 1 ..
        q + 1, final once that tick is done with row q - 2.  Returns the lowest row tick i's
        scan may run down to (``pressure_up.up_rows``); the whole height while it may not
        start."""
        h = self.h
        u = self.scratch[slot].up_for(h, self.water.shape[1], self.cap)
        if not self.started[i]:
            if before != 0 and before > h - 3:
                return h
            PU.up_begin_jit(self.water, u.fb, u.lhead, u.st)
            self.started[i] = True
        stop = 0 if before == 0 else before + 2
        if most is not None:  # (the tests' orders: fewer rows than allowed)
            stop = max(stop, int(u.st[0]) - most)
        if stop < u.st[0]:
            opn, ob = self.pressure
            PU.up_rows_jit(opn, ob, self.water, self.args[2], self.segstate, u.fb, u.runs,
                           u.rowstart, u.rowend, u.body, u.pend, u.plog, u.pmark, u.lhead,
                           u.lnext, u.st, stop, W.P_UNITS)
        return int(u.st[4])

    def correct(self, i: int, slot: int, a: int) -> None:
        """After tick i's scan band ending at row a: the pass's changed-count correction for
        the rows that became final (>= a + 1; every row once a is 0), before anyone else may
        touch them (the progress is announced after this)."""
        lo = a + 1 if a > 0 else 0
        hi = self.final[i]
        if lo < hi:
            u = self.scratch[slot].up
            self.out[i] += PU.up_correct_jit(self.water, self.args[2], u.plog, u.pmark,
                                             u.lhead, u.lnext, lo, hi)
            self.final[i] = lo

    # -------------------------------------------------------------- threads
    def run(self, rest=None, quiet: float = QUIET_SECONDS) -> int:
        """Run the ticks on T = min(len(scratch), len(out)) threads (this one and T - 1
        others); returns T.  Thread k runs tick k first, then the threads claim the next ticks
        in order as they come free (tick i waits only for tick i - 1, claimed before it: no
        deadlock; scratch set k is thread k's).  A thread other than this one retires once a
        tick of its took less than ``quiet`` CPU seconds (a quiet world gains nothing from
        handshakes); once alone, this thread hands the ticks left to ``rest(i)`` (the
        one-thread loop from tick i, a call of its own: exact as any split of ``step`` calls),
        or without ``rest`` runs them itself."""
        n = self.out.shape[0]
        nthreads = min(len(self.scratch), n)
        done = [self.h] * n  # done[i]: every row >= done[i] of tick i is finished
        cond = threading.Condition()
        failed: list[BaseException] = []
        claim = [nthreads, nthreads]  # the next tick to claim, threads active
        crowded = [False]  # (pressure) the threads are not getting two cores: helpers retire
        wall0 = time.perf_counter()
        cpu0 = time.process_time()

        def wait_for(i: int, need: int) -> bool:
            if i > 0 and done[i - 1] > need:
                with cond:
                    while done[i - 1] > need and not failed:
                        cond.wait()
            return not failed

        def worker(k: int) -> None:
            spent = None
            try:
                while True:
                    handoff = False
                    if spent is None:
                        i = k  # thread k's first tick is tick k
                    else:
                        with cond:
                            i = claim[0]
                            if (k == 0 and self.pressure is not None and i >= CROWDED_AFTER
                                    and not crowded[0]):
                                wall = time.perf_counter() - wall0
                                got = (time.process_time() - cpu0) / max(wall, 1e-9)
                                crowded[0] = got < CROWDED_CORES
                            if i >= n or (k != 0 and (spent < quiet or crowded[0])):
                                claim[1] -= 1  # done, or retiring: quiet, or no core free
                                return
                            handoff = k == 0 and claim[1] == 1 and rest is not None
                            claim[0] = n if handoff else i + 1
                    if handoff:  # alone: the ticks left in one call of the one-thread loop
                        if wait_for(i, 0):
                            rest(i)
                        return
                    most = self.rows_per_band(spent)
                    spent = 0.0
                    y = self.h
                    while y > 0:
                        # As far down as the tick before allows (its progress + the lag; under
                        # pressure also this tick's pass), at most ``most`` rows: a band
                        # [a, y) needs done[i - 1] <= max(a - lag, 0).
                        before = done[i - 1] if i > 0 else 0
                        low = self.lowest(before) if i > 0 else 0
                        if self.pressure is not None:
                            t0 = time.thread_time()
                            low = max(low, self.pass_bound(i, k, before))
                            spent += time.thread_time() - t0
                        if low >= y:
                            with cond:
                                while not failed and done[i - 1] == before:
                                    cond.wait()
                            if failed:
                                return
                            continue
                        a = max(low, y - most)
                        t0 = time.thread_time()
                        self.run_band(i, a, y, k)
                        if self.pressure is not None:
                            self.correct(i, k, a)
                        spent += time.thread_time() - t0
                        y = a
                        with cond:
                            done[i] = a
                            cond.notify_all()
            except BaseException as e:  # the others stop waiting; the caller re-raises
                with cond:
                    failed.append(e)
                    cond.notify_all()

        others = [threading.Thread(target=worker, args=(k,), daemon=True,
                                   name=f"wavefront-{k}") for k in range(1, nthreads)]
        for t in others:
            t.start()
        worker(0)
        for t in others:
            t.join()
        if failed:
            raise failed[0]
        return nthreads

    # -------------------------------------------------------------- one thread, any legal order
    def interleaved(self, rng: np.random.Generator, mixed: bool = False) -> None:
        """The same band operations on this thread, in a random order that obeys the lag:
        at each step one of the ticks that may run its next band does (tick i waits for tick
        i - 1's progress, and for tick i - T, which used its scratch, to finish).
        ``mixed``: each tick cut into random bands of 1 .. 2 * band rows (as the timed sizes
        vary from tick to tick)."""
        if self.pressure is not None:
            return self._interleaved_pressure(rng)
        n = self.out.shape[0]
        slots = len(self.scratch)
        cuts = []
        for _ in range(n):
            if mixed:
                cuts.append(bands_random(self.h, rng, 2 * (self.band or BAND)))
            else:
                cuts.append(self.bands)
        nxt = [0] * n  # next band of each tick
        done = [self.h] * n
        left = sum(len(c) for c in cuts)
        while left:
            ready = []
            for i in range(n):
                if nxt[i] == len(cuts[i]):
                    continue
                if i >= slots and nxt[i - slots] < len(cuts[i - slots]):
                    break  # its scratch is in use; later ticks wait too
                a = cuts[i][nxt[i]][0]
                if i == 0 or done[i - 1] <= self.need(a):
                    ready.append(i)
                if nxt[i] == 0:
                    break  # ticks that have not started start in order
            i = ready[int(rng.integers(len(ready)))]
            a, b = cuts[i][nxt[i]]
            self.run_band(i, a, b)
            done[i] = a
            nxt[i] += 1
            left -= 1

    def _interleaved_pressure(self, rng: np.random.Generator) -> None:
        """``interleaved`` under pressure: at each step a random tick that may act takes its
        pass a random number of rows further (as far as the tick before allows) and, if its
        bound lets it, runs a band of random size.  The earliest unfinished tick can always
        finish (the tick before it is done), so the loop ends."""
        n = self.out.shape[0]
        slots = len(self.scratch)
        h = self.h
        done = [h] * n
        while done[n - 1] != 0:
            ready = []
            for i in range(n):
                if done[i] == 0:
                    continue
                if i >= slots and done[i - slots] != 0:
                    break  # its scratch is in use; later ticks wait too
                ready.append(i)
                if not self.started[i]:
                    break  # ticks that have not started start in order
            i = ready[int(rng.integers(len(ready)))]
            slot = i % slots
            before = done[i - 1] if i > 0 else 0
            low = self.lowest(before) if i > 0 else 0
            low = max(low, self.pass_bound(i, slot, before, int(rng.integers(1, h + 1))))
            if low >= done[i]:
                continue
            a = max(low, done[i] - int(rng.integers(1, 2 * (self.band or BAND) + 1)))
            self.run_band(i, a, done[i], slot)
            self.correct(i, slot, a)
            done[i] = a
