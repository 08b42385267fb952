"""The simulation engine: runs the automaton's kernels on a World.

Two engines share one source of rules (``simulation/water.py`` and the phenomenon passes):
- ``numba``: the kernels compiled with ``jitconfig.kernel`` (cache=True, nogil=True);
- ``python``: the very same function objects' code run by the interpreter, with their globals
  (the hash) bound to the plain-Python versions -- no JIT anywhere.

A tick is a pipeline of phenomenon passes (``simulation.passes.PASSES``): liquids, gases,
falling solids, reactions and growth, each an in-place scan of its own.  A scene pays only for
what it holds: at the start of each ``step`` call the engine looks at which layers and active
materials are present, and a world holding only rock, dirt and water takes the water kernel's
own multi-tick loop (``water_ticks``, with its exact sleeping and changed counts) exactly as
before the other materials existed.  Otherwise every tick runs the passes that are switched
on, each skipping the rows it proved quiet (``simulation/rowsleep.py``: sleep that lasts
across ticks and calls, exact), and the changed count is taken by comparing the rows written
during the tick with a snapshot kept row by row.

Threads: ``Simulator(..., threads=N)`` runs a fast-path call of several ticks (any ruleset;
under pressure each tick's pass is built bottom-up behind the tick before) as a wavefront of
ticks a few rows apart, one thread per tick in flight (``simulation/wavefront.py``),
bit-identical to one thread; everything else runs one thread (``threads_used`` says which).

Usage::

    sim = Simulator(world, rules="level", engine="numba")
    changed = sim.step(10)        # numpy array, changed-cell count of each tick
    sim.ledger                    # (NFLUID, 2) int64: units created, destroyed by reactions
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import hashing
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation import passes as P
from inprofundis_tui.simulation import presence
from inprofundis_tui.simulation import rowsleep as RS
from inprofundis_tui.simulation import water as W
from inprofundis_tui.simulation.rowsleep import RowSleep

ENGINES = ("numba", "python")
RULESETS = tuple(W.RULESET_NAMES)
DEFAULT_RULES = W.DEFAULT_RULES
DEFAULT_ENGINE = "numba"


# The python engine: the kernels' own code objects, run by the interpreter.
_water_ticks_py = W.python_ticks()


def seed32(seed: int) -> int:
    """Fold any non-negative seed into the 32 bits the hash consumes."""
    seed = int(seed)
    out = 0
    while True:
        out ^= seed & hashing.MASK32
        seed >>= 32
        if seed == 0:
            return out


class Simulator:
    """Steps a World in place with one ruleset and one engine, keeping its scratch buffers.

    ``ledger[f] = (created, destroyed)``: units of fluid ``f`` that reactions made and used up
    since this simulator was built (nothing else creates or destroys fluid).  ``hits``: the
    last ``step`` call's falling-solid impacts, (x, y, material id) of what landed on a solid it could
    not pass (the game crushes a player with them).
    """

    #: Worlds smaller than this run one thread whatever ``threads`` says (starting threads and
    #: the per-band handshakes would cost more than they save); tests lower it to 0.
    thread_min_cells = 1 << 16
    #: Rows per band of the threaded path (None: sized by time, ``wavefront.BAND_SECONDS``),
    #: and the tick time under which a helper thread retires (None: ``wavefront.QUIET_SECONDS``;
    #: tests set 0 to keep every thread on).  Any values, same results.
    thread_band = None
    thread_quiet = None

    def __init__(self, world: World, rules: str = DEFAULT_RULES, engine: str = DEFAULT_ENGINE,
                 threads: int = 1):
        if int(threads) < 1:
            raise ValueError(f"threads must be at least 1, got {threads}")
        if rules not in W.RULESET_NAMES:
            raise ValueError(f"unknown rules {rules!r} (choose from {', '.join(RULESETS)})")
        if engine not in ENGINES:
            raise ValueError(f"unknown engine {engine!r} (choose from {', '.join(ENGINES)})")
        self.world = world
        self.rules = rules
        self.engine = engine
        self.classic = rules == "classic"
        self._rules_id = W.RULESET_NAMES[rules]
        self._solid = M.SOLID.copy()
        self.ledger = np.zeros((M.NFLUID, 2), np.int64)
        self.hits: list[tuple[int, int, int]] = []
        #: Debug / oracle switch: never take the water-only fast path (every tick through the
        #: pipeline).  Results are identical either way; tests compare the two.
        self.force_pipeline = False
        #: Debug / oracle switch: every tick starts with every segment awake (no sleep kept
        #: between ticks or calls).  Results are identical either way; tests compare the two.
        self.always_awake = False
        #: Threads a multi-tick call may use (``simulation/wavefront.py``: water-only worlds,
        #: any ruleset, numba engine, ``step(n >= 2)``); results are the same for
        #: every value.  ``threads_used``: how many the last ``step`` call ran (threads that
        #: ran at least one tick; on a quiet world the helpers retire after one).
        self.threads = int(threads)
        self.threads_used = 1
        self._wave_scratch: list = []
        self._resize()

    def _resize(self) -> None:
        w = self.world.width
        self._mark = np.zeros(w, np.int64)
        self._touch = np.zeros((8, w), np.int64)
        self._tcnt = np.zeros(2, np.int64)
        self._segstate = np.zeros((7, self.world.height + 1, (w + W.SEG - 1) // W.SEG), np.int64)
        self._snap = None
        self.scratch: dict[str, np.ndarray] = {}  # per-pass buffers, keyed by the pass
        self._awake = True  # the next fast-path call starts all-awake
        #: The pipeline's lasting sleep (``simulation/rowsleep.py``): row write stamps, each
        #: pass's quiet verdicts, the presence of every layer and material per row.
        self._rows = RowSleep(self.world.height)
        self._cells = self.world.cells  # the array the sleep state describes
        self._path = None  # what the last call ran: "fast", or the pipeline's pass names
        self._part = None  # the tick in progress of ``step_rows`` (``simulation/partial.py``)
        self.rows_run = 0  # rows the last ``step_rows`` call ran

    # ------------------------------------------------------------------ invalidation
    def invalidate(self, x0: int = 0, y0: int = 0, x1: int | None = None,
                   y1: int | None = None) -> None:
        """Report that cells [x0, x1) x [y0, y1) were written outside the kernels (painting,
        pouring, the player, undo, a quick settle...).  Sleep lasts across ``step`` calls, so
        every such writer must report here; with no arguments, the whole world.

        The rectangle's row segments get a write, exactly as if a kernel had written them: a
        sleeping segment whose reach covers one wakes (its own row and the row above read it).
        For the tick pipeline its rows are stamped as written (``rowsleep``): every pass that
        reads them wakes, and the changed count and the presence scan look at them again.
        """
        wd = self.world
        h, w = wd.height, wd.width
        x1 = w if x1 is None else min(int(x1), w)
        y1 = h if y1 is None else min(int(y1), h)
        x0, y0 = max(0, int(x0)), max(0, int(y0))
        if x0 >= x1 or y0 >= y1:
            return
        if self._segstate.shape[1] != h + 1 or self._rows.height != h:
            self._resize()  # a resized world: everything starts awake anyway
            return
        self._rows.mark_rows(y0, y1)
        # (during a tick in pieces the water pass is mid-scan: feed its segment sleep now)
        if (x1 - x0) * (y1 - y0) * 4 >= w * h and self._part is None:
            self._awake = True  # most of the world: cheaper to wake everything
            return
        wcount = self._segstate[1]
        rcnt = self._segstate[5]
        g0, g1 = x0 // W.SEG, (x1 - 1) // W.SEG + 1
        wcount[y0:y1, g0:g1] += 1
        rcnt[y0:y1, 0] += 1

    def invalidate_cells(self, ys, xs) -> None:
        """``invalidate`` of the bounding box of the cells (ys[i], xs[i])."""
        if len(ys):
            self.invalidate(int(np.min(xs)), int(np.min(ys)), int(np.max(xs)) + 1,
                            int(np.max(ys)) + 1)

    @property
    def seed32(self) -> int:
        return seed32(self.world.seed)

    def active_passes(self) -> list:
        """The passes this world needs now (a pass is on when anything it acts on is present,
        or when a pass that is on can create it).  Presence is kept per row and rescanned
        only on rows written since the last look (``presence.present_rows``)."""
        self._check_shape()
        return P.active(presence.present_rows(self.world, self._rows, self.engine))

    def _check_shape(self) -> None:
        wd = self.world
        if (self._mark.shape[0] != wd.width or self._segstate.shape[1] != wd.height + 1
                or self._cells is not wd.cells):
            self._resize()

    def step(self, ticks: int = 1, count: str = "every") -> np.ndarray:
        """Advance ``ticks`` ticks; returns the changed-cell count of each tick (int64 array).

        ``count="last"``: only the last tick's count is wanted (the others are -1).  Worlds
        with materials other than water count changes by comparing the rows written during a
        tick with a snapshot kept row by row; "last" pays that once per call instead.
        Water-only worlds count every tick exactly either way (the kernel's first-write log)."""
        if count not in ("every", "last"):
            raise ValueError(f"count must be 'every' or 'last', not {count!r}")
        if self._part is not None:
            self.finish_tick()  # a tick in pieces completes first: ticks stay in order
        self._check_shape()
        out = np.zeros(ticks, np.int64)
        self.hits = []
        self.threads_used = 1
        if ticks <= 0:
            return out
        passes = self.active_passes()
        names = tuple(p.name for p in passes)
        if not self.force_pipeline and names == ("water",):
            if self._path != "fast":
                self._awake = True
            self._path = "fast"
            if self.always_awake:
                for i in range(ticks):  # the oracle: each tick from all-awake
                    self._awake = True
                    self._water_only(1, out[i:i + 1])
            else:
                self._water_only(ticks, out)
            # The water kernel writes only water and flags, and keeps every unit: what is
            # present cannot change but row by row the water moved (kept conservative).
            self._rows.rowbits |= presence.WATER_ROW_BITS
        else:
            if self._path != names:  # another set of passes: no verdict carries over
                self._wake_pipeline()
            self._path = names
            self._pipeline(passes, ticks, out, count == "every")
            self._awake = True  # the fast path keeps no account of the pipeline's writes
        return out

    # ------------------------------------------------------------------ the two paths
    def wave_threads(self, ticks: int) -> int:
        """Threads a fast-path call of ``ticks`` ticks runs: 1 unless the wavefront applies
        (``simulation/wavefront.py``): any ruleset (pressure's pass is built bottom-up behind
        the tick before), the numba engine (the python engine holds the GIL), at least two
        ticks, a world of at least ``thread_min_cells`` cells."""
        from inprofundis_tui.simulation import wavefront

        wd = self.world
        if (self.threads < 2 or ticks < 2 or self.engine != "numba"
                or not wavefront.can_thread(self._rules_id)
                or wd.width * wd.height < self.thread_min_cells):
            return 1
        return min(self.threads, ticks)

    def _water_only(self, ticks: int, out: np.ndarray) -> None:
        wd = self.world
        n = self.wave_threads(ticks)
        if n > 1:
            from inprofundis_tui.simulation import pressure as PR
            from inprofundis_tui.simulation import wavefront

            sc = [s for s in self._wave_scratch if s.fits(wd.width)]
            while len(sc) < n:
                sc.append(wavefront.Scratch(wd.width))
            self._wave_scratch = sc
            tick0 = wd.tick

            def rest(i: int) -> None:  # the ticks left, once one thread is left (a quiet world)
                W.water_ticks_jit(wd.mat, wd.water, wd.flags, self._solid, self.seed32,
                                  tick0 + i, self._rules_id, self._mark, self._touch,
                                  self._tcnt, self._segstate, out[i:], 0)

            wave = wavefront.Wavefront(
                W.rows_function(self._rules_id, self.engine), wd.mat, wd.water, wd.flags,
                self._solid, self.seed32, tick0, self._segstate, out, sc[:n],
                1 if self._awake else 0, band=self.thread_band,
                pressure=PR.open_mask_and_bits(wd.mat, self._solid)
                if self._rules_id == W.RULES_PRESSURE else None)
            quiet = wavefront.QUIET_SECONDS if self.thread_quiet is None else self.thread_quiet
            self.threads_used = wave.run(rest, quiet)
            self._awake = False
            wd.tick += ticks
            return
        ticks_fn = W.water_ticks_jit if self.engine == "numba" else _water_ticks_py
        ticks_fn(
            wd.mat, wd.water, wd.flags, self._solid, self.seed32, wd.tick, self._rules_id,
            self._mark, self._touch, self._tcnt, self._segstate, out, 1 if self._awake else 0,
        )
        self._awake = False  # sleep lasts into the next call (writers report: invalidate)
        wd.tick += ticks

    def _wake_pipeline(self) -> None:
        """Forget every verdict: the next tick is a full scan (the water segments too)."""
        rs = self._rows
        rs.wake_all()
        self._segstate[...] = 0
        rs.rc_seen[:] = 0

    def _pipeline_setup(self):
        """The per-call preparation of ``_pipeline``; returns its (sync, diff) kernels."""
        wd = self.world
        rs = self._rows
        if self._snap is None or self._snap.shape != wd.cells.shape:
            self._snap = np.empty_like(wd.cells)
            rs.synced = 0  # every row must be copied before it is counted
        self._touch[0:2] = 0  # the water pass's first-write log (its count is not used here)
        self._tcnt[:] = 0
        if self.engine == "numba":
            return RS.sync_rows_jit, RS.diff_rows_jit
        return RS.sync_rows_numpy, RS.diff_rows_numpy

    def _pipeline(self, passes, ticks: int, out: np.ndarray, every: bool) -> None:
        wd = self.world
        rs = self._rows
        sync, diff = self._pipeline_setup()
        for i in range(ticks):
            counted = every or i == ticks - 1
            if self.always_awake:  # the oracle: every tick a full scan from the world as is
                self._wake_pipeline()
            elif rs.quiet:
                # The last tick wrote nothing and left nothing pending, and nobody has
                # written since: this tick is the same (nothing moves; see rowsleep).
                out[i] = 0 if counted else -1
                wd.tick += 1
                continue
            if counted:
                sync(wd.cells, self._snap, rs.wm, rs.wl, rs.wg, rs.wt, rs.synced,
                     RS.GROUP_LAYERS)
                rs.synced = rs.since()
            since = rs.since()
            rs.stats[:] = 0
            ctx = P.TickContext(self, wd.tick, i + 1, rs)
            for p in passes:
                p.run(ctx)
            rs.quiet = rs.stats[0] == 0 and rs.stats[1] == 0
            if counted:
                out[i] = diff(wd.cells, self._snap, rs.wm, rs.wl, rs.wg, rs.wt, since,
                              RS.GROUP_LAYERS)
                rs.synced = rs.since()
            else:
                out[i] = -1
            wd.tick += 1


    # ------------------------------------------------------------------ a tick in pieces
    @property
    def tick_in_progress(self) -> bool:
        """A tick begun by ``step_rows`` is not finished: rows above its split still show
        the previous tick (``simulation/partial.py``)."""
        return self._part is not None

    def step_rows(self, max_rows: int) -> int | None:
        """Run about ``max_rows`` rows of the current tick, beginning one if none is in
        progress; returns the tick's changed-cell count when this call finished it, else None.

        A tick's work is its passes in order, H rows each; the water pass is split by rows,
        every other pass runs whole in the piece that reaches it.  However the tick is split,
        the world, the changed count, ``ledger`` and ``hits`` (the last finished tick's) equal
        those of ``step(1)`` (``simulation/partial.py`` says why).  Every tick in pieces takes
        the pipeline, water-only worlds too (same kernel as the fast path)."""
        if self._part is None:
            done = self._begin_tick()
            if done is not None:
                return done
        part, sync, diff = self._part
        finished = part.advance(max_rows)
        self.rows_run = part.ran
        if not finished:
            return None
        self._part = None
        return self._end_tick(part, diff)

    def finish_tick(self) -> int | None:
        """Finish the tick in progress (if any); returns its changed count, else None."""
        if self._part is None:
            return None
        return self.step_rows(1 << 62)

    def tick_progress(self) -> tuple[int, int]:
        """(rows done, rows in all) of the tick in progress ((0, 0): none)."""
        if self._part is None:
            return (0, 0)
        return (self._part[0].rows_done, self._part[0].rows_total)

    def _begin_tick(self) -> int | None:
        """``_pipeline``'s start of one tick (``step(1)``); a quiet tick is done at once
        (returns its count 0)."""
        from inprofundis_tui.simulation import partial

        wd = self.world
        self._check_shape()
        self.hits = []
        passes = self.active_passes()
        names = tuple(p.name for p in passes)
        if self._path != names:
            self._wake_pipeline()
        self._path = names
        rs = self._rows
        sync, diff = self._pipeline_setup()
        self._awake = True  # the fast path keeps no account of the pipeline's writes
        if self.always_awake:
            self._wake_pipeline()
        elif rs.quiet:
            wd.tick += 1
            self.rows_run = 0
            return 0
        sync(wd.cells, self._snap, rs.wm, rs.wl, rs.wg, rs.wt, rs.synced, RS.GROUP_LAYERS)
        rs.synced = rs.since()
        since = rs.since()
        rs.stats[:] = 0
        ctx = P.TickContext(self, wd.tick, 1, rs)
        self._part = (partial.PartialTick(passes, ctx, since), sync, diff)
        return None

    def _end_tick(self, part, diff) -> int:
        wd = self.world
        rs = self._rows
        rs.quiet = rs.stats[0] == 0 and rs.stats[1] == 0
        out = int(diff(wd.cells, self._snap, rs.wm, rs.wl, rs.wg, rs.wt, part.since,
                       RS.GROUP_LAYERS))
        rs.synced = rs.since()
        wd.tick += 1
        return out


def compile_kernels() -> None:
    """Make sure every numba kernel is compiled or loaded from the on-disk cache."""
    tiny = World.empty(4, 3)
    tiny.water[0, 1] = 3
    for rules in RULESETS:
        Simulator(tiny.copy(), rules=rules, engine="numba").step(1)
    P.compile_all()
