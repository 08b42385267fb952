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

``threaded=False`` (tests, snapshots): nothing runs by itself; ``step_now`` advances exactly.
"""

from __future__ import annotations

import threading
import time
from collections import deque

from inprofundis_tui.core.world import World
from inprofundis_tui.simulation.engine import DEFAULT_ENGINE, DEFAULT_RULES, Simulator
from inprofundis_tui.game.defaults import DEFAULT_RATE
from inprofundis_tui.game.sandbox import Sandbox

#: Speeds offered by + and - (ticks per second).
RATES = (1, 2, 5, 10, 15, 20, 30, 45, 60, 90, 120, 240, 480, 960)
LOCK_BUDGET = 0.004
MAX_LAG = 0.5


class SimRunner:
    def __init__(
        self,
        world: World,
        rules: str | None = DEFAULT_RULES,
        engine: str = DEFAULT_ENGINE,
        rate: int = DEFAULT_RATE,
        threaded: bool = True,
        clock=time.monotonic,
    ):
        self.world = world
        self.sim = Simulator(world, rules=rules or DEFAULT_RULES, engine=engine)
        self.sandbox = Sandbox(world)
        self.lock = threading.RLock()
        self.rate = int(rate)
        self.threaded = threaded
        self.paused = True
        self.last_changed = 0  # changed cells in the most recent tick
        self.dropped = 0  # ticks given up because the machine could not keep up
        self.pour_at: tuple[int, int, int] | None = None  # (x, y, size) while pouring
        self._clock = clock
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._rebase = True
        self._thread: threading.Thread | None = None
        self._tick_cost = 1e-4  # running estimate of seconds per tick (batch sizing)
        self._samples: deque = deque(maxlen=64)  # (time, tick) for the measured ticks/s
        self.error: BaseException | None = None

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
        self._wake.set()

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
        if self.pour_at is not None:
            # The hose tops its cells up before every tick, so it is applied tick by tick.
            x, y, size = self.pour_at
            for _ in range(n):
                self.sandbox.pour(x, y, size)
                self.last_changed = int(self.sim.step(1)[-1])
        else:
            self.last_changed = int(self.sim.step(n)[-1])
        self._samples.append((self._clock(), self.world.tick))
        return self.last_changed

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
                if due <= 0:
                    next_t = base_t + (self.world.tick + 1 - base_tick) / rate
                    self._wake.wait(min(0.25, max(0.0, next_t - now)))
                    self._wake.clear()
                    continue
                if due > rate * MAX_LAG:
                    self.dropped += due - 1
                    base_t, base_tick, due = now, self.world.tick, 1
                n = max(1, min(due, int(LOCK_BUDGET / max(self._tick_cost, 1e-7))))
                t0 = time.perf_counter()
                with self.lock:
                    if self.paused or self._rebase:
                        continue
                    self._advance(n)
                cost = (time.perf_counter() - t0) / n
                self._tick_cost = 0.8 * self._tick_cost + 0.2 * cost
        except BaseException as e:  # surfaced by the UI (never a silent dead thread)
            self.error = e
