"""Driving the simulation at a fixed tick rate, independent of the frame rate.

Textual-free.  A ``SimRunner`` owns the ``Simulator``, the ``Sandbox`` and one lock.

Why a thread and a tick counter (not ``set_interval``): Textual's timers drop late ticks, so a
busy frame would silently slow the simulation.  Here the target tick is computed from a clock::

    due = base_tick + floor((now - base_time) * rate) - world.tick

and the thread runs exactly the ticks that are due.  The numba kernel releases the GIL
(``nogil=True``), so ticks run in parallel with the UI thread's drawing.

Consistency: the world arrays are mutated in place by the kernel, so every reader (the map's
snapshot of its view) and every writer (edits, pour) holds ``lock``.  The thread holds it for a
batch of ticks sized to take about ``LOCK_BUDGET`` seconds, so a frame never waits long.

If the machine cannot keep up (more than ``MAX_LAG`` seconds behind), the backlog is dropped and
counted in ``dropped`` instead of freezing the UI in a catch-up spiral.

At rest (``REST_TICKS`` ticks in a row with no cell changed, no pour), the thread waits until
``REST_PERIOD`` seconds of ticks are due and runs them in ONE ``step()`` call: the engine's
sleep lasts only within a call (issue 9), so one-tick calls on a settled big world cost a
full scan each.  Same ticks, same order, same results (``step(n)`` equals n single steps);
only the moment a tick is run moves, by at most ``REST_PERIOD``.  Any tick that changes a
cell, a pour, ``poke()`` (an edit) or a rate/pause change leaves the rest mode at once.

``threaded=False`` (tests, snapshots): nothing runs by itself; ``step_now`` advances exactly.

Region mode (``region="auto"``, the default): on a world too big to run whole at the tick rate,
only the view plus ``REGION_MARGIN`` cells is simulated and the rest is frozen
(``simulation.region.RegionSimulator``; mass stays exact in the whole world).  "Too big" is
measured, not guessed: when the whole world's ticks cost more than ``REGION_SHARE`` of a tick's
period (``REGION_SHARE / rate`` seconds, as a running estimate over at least
``REGION_SAMPLES`` batches), the runner switches to region mode; it switches back when the rate
is lowered so that the last measured whole-world cost fits again.  Frozen parts that come back
into view are caught up (the skipped ticks when at most ``REGION_CATCH_TICKS``, else a quick
settle), see ``region_label`` for the status bar.  The UI tells the runner its view with
``set_view`` (or ``region_parts``, which also returns the status bar's words); without a view
the runner never leaves the full simulation.  ``region="on"`` / ``"off"`` force it.

Partial ticks (``partial="auto"``, the default; issue 9): when one whole-world tick costs more
than ``LOCK_BUDGET`` (measured as region mode measures it, over ``REGION_SAMPLES`` batches), a
frame would wait for a whole tick; the thread then holds the lock for about ``LOCK_BUDGET``
seconds' worth of rows at a time (``Simulator.step_rows``, rows costed by a running estimate)
and lets the frame draw between pieces.  Ticks still complete in order, so the world after
each tick is bit-identical to whole ticks.  The lag it adds: a frame drawn between two pieces
shows the rows below the split at the new tick and the rows above it at the previous one (at
most one tick behind; the picture may show a tick half done, as In Profundis's did), and an
edit made between two pieces lands in the half-done tick (consistent, reported, but not the
whole-tick result).  The status bar says "partial ticks".  ``partial="on"`` / ``"off"`` force
it; ``partial_rows`` fixes the rows per piece (tests).
"""

from __future__ import annotations

import threading
import time
from collections import deque

from inprofundis_tui.core.world import World
from inprofundis_tui.generation.settle import settle_fast
from inprofundis_tui.simulation.engine import DEFAULT_ENGINE, DEFAULT_RULES, Simulator
from inprofundis_tui.simulation.region import RegionSimulator
from inprofundis_tui.game.defaults import DEFAULT_RATE
from inprofundis_tui.game.sandbox import Sandbox

#: Speeds offered by + and - (ticks per second).
RATES = (1, 2, 5, 10, 15, 20, 30, 45, 60, 90, 120, 240, 480, 960)
LOCK_BUDGET = 0.004
MAX_LAG = 0.5
#: Region mode: the whole world may take at most this share of each tick's period.  Half, so
#: the UI thread (drawing, input) keeps the rest of a core on this 2-core machine.
REGION_SHARE = 0.5
REGION_SAMPLES = 8  # batches measured before deciding
REGION_MARGIN = 32  # cells around the view (bench --only region: 0.2-0.6% of the view's water
#                     misplaced after 200 ticks on a flowing 1024x512 cave, 5-15x faster)
REGION_CATCH_TICKS = 32  # catch-ups run under the lock: at most this many ticks, else settle
REGION_MODES = ("auto", "on", "off")
PARTIAL_MODES = ("auto", "on", "off")
#: Rest mode (module doc): after this many ticks in a row that changed nothing ...
REST_TICKS = 8
#: ... ticks are run in batches of this many seconds' worth, one step() call each.
REST_PERIOD = 0.25


class SimRunner:
    def __init__(
        self,
        world: World,
        rules: str | None = DEFAULT_RULES,
        engine: str = DEFAULT_ENGINE,
        rate: int = DEFAULT_RATE,
        threaded: bool = True,
        clock=time.monotonic,
        region: str = "auto",
        partial: str = "auto",
        threads: int = 1,
    ):
        if region not in REGION_MODES:
            raise ValueError(f"unknown region mode {region!r} (choose from {', '.join(REGION_MODES)})")
        if partial not in PARTIAL_MODES:
            raise ValueError(f"unknown partial mode {partial!r} (choose from "
                             f"{', '.join(PARTIAL_MODES)})")
        self.world = world
        # threads: what a batch of several ticks may use (Simulator, SPEC 10; same results).
        self.sim = Simulator(world, rules=rules or DEFAULT_RULES, engine=engine, threads=threads)
        self.sandbox = Sandbox(world, reactions=self.reactions,
                               on_write=self.sim.invalidate_cells)
        self.lock = threading.RLock()
        self.rate = int(rate)
        self.threaded = threaded
        self.paused = True
        self.last_changed = 0  # changed cells in the most recent tick
        self.quiet_ticks = 0  # ticks in a row (as far as counted) that changed nothing
        self.rest_batches = 0  # batches run in rest mode (for tests and the bench)
        self.dropped = 0  # ticks given up because the machine could not keep up
        self.pour_at: tuple[int, int, int] | None = None  # (x, y, size) while pouring
        self.pour_fluid = "water"  # what the hose pours (a fluid name)
        self._clock = clock
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._rebase = True
        self._thread: threading.Thread | None = None
        self._tick_cost = 1e-4  # running estimate of seconds per tick (batch sizing)
        self._samples: deque = deque(maxlen=64)  # (time, tick) for the measured ticks/s
        self.error: BaseException | None = None
        self.region_mode = region
        self.region_active = region == "on"
        self.view: tuple[int, int, int, int] | None = None
        self._full_cost: float | None = None  # seconds per tick of the whole world (measured)
        self._full_batches = 0
        self._last_stepper = None
        self.partial_mode = partial
        self.partial_active = partial == "on"
        self.partial_rows: int | None = None  # fixed rows per piece (None: LOCK_BUDGET's worth)
        self._row_cost = 1e-6  # running estimate of seconds per row of a tick in pieces
        self._piece_time = 0.0  # seconds spent on the pieces of the tick in progress
        self.longest_hold = 0.0  # the longest lock hold of a tick batch or piece (the bench)
        self.regional = RegionSimulator(
            world, rules=self.sim.rules, engine=engine, margin=REGION_MARGIN, catch_up="auto",
            catch_ticks=REGION_CATCH_TICKS, settle=settle_fast,
        )

    # ------------------------------------------------------------ control
    def start(self) -> None:
        """Start the clock thread (no-op when not threaded)."""
        if self.threaded and self._thread is None:
            self._thread = threading.Thread(target=self._loop, name="sim-clock", daemon=True)
            self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None

    def poke(self) -> None:
        """Something outside the simulation changed the world (an edit): leave rest mode."""
        self.quiet_ticks = 0
        self._wake.set()

    @property
    def resting(self) -> bool:
        """Rest mode: the world changed nothing for REST_TICKS ticks and nothing pours."""
        return self.quiet_ticks >= REST_TICKS and self.pour_at is None

    def set_paused(self, paused: bool) -> None:
        self.paused = bool(paused)
        self._rebase = True
        self._wake.set()

    def toggle_pause(self) -> bool:
        self.set_paused(not self.paused)
        return self.paused

    def set_rate(self, rate: int) -> None:
        self.rate = max(1, int(rate))
        self._rebase = True
        if (self.region_mode == "auto" and self.region_active and self._full_cost is not None
                and self._full_cost <= REGION_SHARE / self.rate):
            self.region_active = False  # the whole world fits again at this rate
        self._wake.set()

    def reactions(self) -> np.ndarray:
        """Units created / destroyed by reactions per fluid, (NFLUID, 2), whichever simulator
        ran the ticks (the whole world's or region mode's)."""
        return self.sim.ledger + self.regional.total_ledger()

    # ------------------------------------------------------------ region mode
    def set_view(self, x: int, y: int, w: int, h: int) -> None:
        """The UI's view (world cells); region mode simulates it plus REGION_MARGIN."""
        self.view = (int(x), int(y), int(w), int(h))
        self.regional.set_view(*self.view)

    @property
    def region_label(self) -> str:
        """What the status bar shows: "simulating view ± 32" in region mode, else ""."""
        return f"simulating view \u00b1 {self.regional.margin}" if self._regional_now() else ""

    def region_parts(self, view: tuple[int, int, int, int]) -> list[str]:
        """Record the UI's view and return the status bar's words for region mode and partial
        ticks ([] when the whole world runs whole ticks): one call from the status bar."""
        self.set_view(*view)
        words = [w for w in (self.region_label, self.partial_label) if w]
        return words

    @property
    def partial_label(self) -> str:
        """"partial ticks" while ticks are spread over several lock holds, else ""."""
        return "partial ticks" if self._partial_now() else ""

    def _partial_now(self) -> bool:
        return self.partial_active and not self._regional_now()

    def _regional_now(self) -> bool:
        return self.region_active and (self.view is not None or self.region_mode == "on")

    def _judge(self, cost: float) -> None:
        """After a batch of whole-world ticks costing ``cost`` s/tick: switch to region mode
        when the whole world does not fit in REGION_SHARE of the tick period."""
        if self._full_cost is None:
            self._full_cost = cost
        else:
            self._full_cost = 0.8 * self._full_cost + 0.2 * cost
        self._full_batches += 1
        if self.partial_mode == "auto" and self._full_batches >= REGION_SAMPLES:
            # a frame must not wait for a whole tick; back to whole ticks well below the budget
            if self._full_cost > LOCK_BUDGET:
                self.partial_active = True
            elif self._full_cost < LOCK_BUDGET / 2:
                self.partial_active = False
        if (self.region_mode == "auto" and self._full_batches >= REGION_SAMPLES
                and self.view is not None and self._full_cost > REGION_SHARE / self.rate):
            self.regional.mark_current()  # the whole world ran up to now
            self.region_active = True

    def faster(self) -> int:
        higher = [r for r in RATES if r > self.rate]
        self.set_rate(higher[0] if higher else self.rate)
        return self.rate

    def slower(self) -> int:
        lower = [r for r in RATES if r < self.rate]
        self.set_rate(lower[-1] if lower else self.rate)
        return self.rate

    # ------------------------------------------------------------ stepping
    def step_now(self, n: int = 1) -> int:
        """Advance exactly ``n`` ticks now (on the caller's thread); returns the last count."""
        with self.lock:
            return self._advance(n)

    def _advance(self, n: int) -> int:
        """Run ``n`` ticks; the caller holds the lock."""
        if n <= 0:
            return self.last_changed
        stepper = self.regional if self._regional_now() else self.sim
        if self.sim.tick_in_progress:
            self.sim.finish_tick()  # a tick in pieces completes first (ticks stay in order)
            n -= 1
            if n <= 0:
                return self.last_changed
        if stepper is self.sim and self._last_stepper is self.regional:
            self.sim.invalidate()  # region mode wrote the world behind the full simulator's back
        self._last_stepper = stepper
        if self.pour_at is not None:
            # The hose tops its cells up before every tick, so it is applied tick by tick.
            x, y, size = self.pour_at
            for _ in range(n):
                self.sandbox.pour(x, y, size, self.pour_fluid)
                self.last_changed = int(stepper.step(1)[-1])
        else:
            self.last_changed = int(stepper.step(n, count="last")[-1])
        # counted from the last tick only ("last" is what keeps a batch cheap): a batch whose
        # last tick is quiet counts as quiet, which can only delay leaving rest mode by a batch
        self.quiet_ticks = self.quiet_ticks + n if self.last_changed == 0 else 0
        self._samples.append((self._clock(), self.world.tick))
        return self.last_changed

    def step_piece(self) -> int | None:
        """One lock hold of partial ticks (what the thread runs): about ``LOCK_BUDGET``
        seconds of rows of the current tick (``partial_rows`` rows when set).  Returns the
        tick's changed count when the piece finished it, else None."""
        with self.lock:
            return self._advance_piece()

    def _advance_piece(self) -> int | None:
        """The caller holds the lock."""
        sim = self.sim
        if self._last_stepper is self.regional:
            sim.invalidate()
        self._last_stepper = sim
        fresh = not sim.tick_in_progress  # its first piece also runs the tick's pre-passes
        if fresh:
            self._piece_time = 0.0
            if self.pour_at is not None:  # the hose tops its cells up before every tick
                x, y, size = self.pour_at
                self.sandbox.pour(x, y, size, self.pour_fluid)
        rows = self.partial_rows
        if rows is None:
            rows = max(1, int(LOCK_BUDGET / max(self._row_cost, 1e-9)))
        t0 = time.perf_counter()
        c = sim.step_rows(rows)
        dt = time.perf_counter() - t0
        self._piece_time += dt
        if sim.rows_run > 0 and (not fresh or self._row_cost <= 1e-6):
            # (a first piece's whole-world pre-pass, e.g. pressure, is no row's cost)
            self._row_cost = 0.8 * self._row_cost + 0.2 * dt / sim.rows_run
        if c is None:
            return None
        self.last_changed = int(c)
        self.quiet_ticks = self.quiet_ticks + 1 if c == 0 else 0
        self._samples.append((self._clock(), self.world.tick))
        return c

    def measured_rate(self) -> float:
        """Ticks per second actually run over about the last second (0 when paused)."""
        if self.paused or len(self._samples) < 2:
            return 0.0
        now = self._clock()
        t1, k1 = self._samples[-1]
        t0, k0 = t1, k1
        for t, k in reversed(self._samples):
            t0, k0 = t, k
            if now - t >= 1.0:
                break
        if t1 <= t0:
            return 0.0
        return (k1 - k0) / (t1 - t0)

    def _loop(self) -> None:
        base_t = self._clock()
        base_tick = self.world.tick
        try:
            while not self._stop.is_set():
                if self.paused:
                    self._wake.wait(0.25)
                    self._wake.clear()
                    self._rebase = True
                    continue
                now = self._clock()
                if self._rebase:
                    base_t, base_tick, self._rebase = now, self.world.tick, False
                    self._samples.clear()
                rate = self.rate
                due = base_tick + int((now - base_t) * rate) - self.world.tick
                if self.resting:
                    batch = max(1, int(rate * REST_PERIOD))
                    if due < batch:  # wait for a whole batch (an edit's poke() wakes us)
                        next_t = base_t + (self.world.tick + batch - base_tick) / rate
                        self._wake.wait(min(REST_PERIOD, max(0.0, next_t - now)))
                        self._wake.clear()
                        continue
                    if due > rate * MAX_LAG + 2 * batch:  # far behind: give the backlog up
                        self.dropped += due - batch
                        base_t, base_tick = now - batch / rate, self.world.tick
                        due = batch
                    with self.lock:
                        if self.paused or self._rebase or not self.resting:
                            continue
                        self._advance(min(due, 2 * batch))
                        self.rest_batches += 1
                    continue
                if due <= 0:
                    next_t = base_t + (self.world.tick + 1 - base_tick) / rate
                    self._wake.wait(min(0.25, max(0.0, next_t - now)))
                    self._wake.clear()
                    continue
                if due > rate * MAX_LAG:
                    self.dropped += due - 1
                    base_t, base_tick, due = now, self.world.tick, 1
                if self._partial_now():
                    t0 = time.perf_counter()
                    with self.lock:
                        if self.paused or self._rebase or not self._partial_now():
                            continue
                        done = self._advance_piece()
                    self.longest_hold = max(self.longest_hold, time.perf_counter() - t0)
                    if done is not None:  # one whole tick's cost, as whole ticks measure it
                        self._tick_cost = 0.8 * self._tick_cost + 0.2 * self._piece_time
                        self._judge(self._piece_time)
                    continue
                n = max(1, min(due, int(LOCK_BUDGET / max(self._tick_cost, 1e-7))))
                t0 = time.perf_counter()
                with self.lock:
                    if self.paused or self._rebase:
                        continue
                    whole = not self._regional_now()
                    self._advance(n)
                hold = time.perf_counter() - t0
                self.longest_hold = max(self.longest_hold, hold)
                cost = hold / n
                self._tick_cost = 0.8 * self._tick_cost + 0.2 * cost
                if whole:
                    self._judge(cost)
        except BaseException as e:  # surfaced by the UI (never a silent dead thread)
            self.error = e
