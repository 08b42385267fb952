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
on, and the changed count is taken by comparing the cell layers with a snapshot.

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
from inprofundis_tui.simulation import water as W
from inprofundis_tui.simulation.jitconfig import kernel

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


LOW8 = 0x0101010101010101


DIFF_BLOCK = 32  # words per block of the change test


def diff_sync(cur, snap, cur_tail, snap_tail):
    """Cells where any layer differs between the world and the snapshot; then snap = world.

    cur, snap: uint64 (L, n) -- each layer's cells read as whole 8-cell words (a cell is the
    same byte of the same word in every layer, so the layers' XORs can be OR-ed together);
    cur_tail, snap_tail: uint8 (L, t) the cells after the last whole word.

    Most words do not change in a tick, so a block of DIFF_BLOCK words is first tested for
    any change in any layer with a branch-free OR of XORs (a loop LLVM vectorises); a block that
    changed is copied and its words' XORs gathered layer by layer (branch-free too), then
    counted.  The count is the same as word by word.
    """
    L = cur.shape[0]
    nw = cur.shape[1]
    n = 0
    acc = np.zeros(DIFF_BLOCK, np.uint64)  # per word of a changed block: the cells' XORs
    for j0 in range(0, nw, DIFF_BLOCK):
        j1 = j0 + DIFF_BLOCK if j0 + DIFF_BLOCK < nw else nw
        any_ = np.uint64(0)
        for k in range(L):
            for j in range(j0, j1):
                any_ |= cur[k, j] ^ snap[k, j]
        if any_ == 0:
            continue
        for j in range(j1 - j0):
            acc[j] = 0
        for k in range(L):
            for j in range(j0, j1):
                a = cur[k, j]
                acc[j - j0] |= a ^ snap[k, j]
                snap[k, j] = a
        for j in range(j1 - j0):
            d = acc[j]
            if d != 0:
                t = d | (d >> np.uint64(4))
                t |= t >> np.uint64(2)
                t |= t >> np.uint64(1)
                t &= np.uint64(LOW8)  # one bit per differing cell
                n += int((t * np.uint64(LOW8)) >> np.uint64(56))
    for j in range(cur_tail.shape[1]):
        d = 0
        for k in range(L):
            if cur_tail[k, j] != snap_tail[k, j]:
                d = 1
                snap_tail[k, j] = cur_tail[k, j]
        n += d
    return n


diff_sync_jit = kernel(diff_sync)


def _diff_sync_numpy(cells, snap) -> int:
    """``diff_sync`` for the python engine (the same count; the rules are what it checks)."""
    n = int(np.count_nonzero((cells != snap).any(axis=0)))
    snap[...] = cells
    return n


def _diff_sync_words(cells, snap) -> int:
    L = cells.shape[0]
    a = cells.reshape(L, -1)
    b = snap.reshape(L, -1)
    nw = a.shape[1] // 8
    tail_a = a[:, nw * 8:]
    tail_b = b[:, nw * 8:]
    n = diff_sync_jit(a[:, : nw * 8].view(np.uint64), b[:, : nw * 8].view(np.uint64),
                      tail_a, tail_b)
    return n


class Simulator:
    """Steps a World in place with one ruleset and one engine, keeping its scratch buffers.

    ``ledger[f] = (created, destroyed)``: units of fluid ``f`` that reactions made and used up
    since this simulator was built (nothing else creates or destroys fluid).  ``hits``: the
    last ``step`` call's falling-solid impacts, (x, y, material id) of what landed on a solid it could
    not pass (the game crushes a player with them).
    """

    def __init__(self, world: World, rules: str = DEFAULT_RULES, engine: str = DEFAULT_ENGINE):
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

    # ------------------------------------------------------------------ invalidation
    def invalidate(self, x0: int = 0, y0: int = 0, x1: int | None = None,
                   y1: int | None = None) -> None:
        """Report that cells [x0, x1) x [y0, y1) were written outside the kernels (painting,
        pouring, the player, undo, a quick settle...).  Sleep lasts across ``step`` calls, so
        every such writer must report here; with no arguments, the whole world.

        The rectangle's row segments get a write, exactly as if a kernel had written them: a
        sleeping segment whose reach covers one wakes (its own row and the row above read it).
        """
        wd = self.world
        h, w = wd.height, wd.width
        x1 = w if x1 is None else min(int(x1), w)
        y1 = h if y1 is None else min(int(y1), h)
        x0, y0 = max(0, int(x0)), max(0, int(y0))
        if x0 >= x1 or y0 >= y1:
            return
        if (x1 - x0) * (y1 - y0) * 4 >= w * h or self._segstate.shape[1] != h + 1:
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
        or when a pass that is on can create it)."""
        return P.active(presence.present(self.world, self.engine))

    def step(self, ticks: int = 1, count: str = "every") -> np.ndarray:
        """Advance ``ticks`` ticks; returns the changed-cell count of each tick (int64 array).

        ``count="last"``: only the last tick's count is wanted (the others are -1).  Worlds
        with materials other than water count changes by comparing every layer with a
        snapshot, a memory pass per tick; "last" pays it once per call instead.  Water-only
        worlds count every tick exactly either way (the kernel's first-write log)."""
        if count not in ("every", "last"):
            raise ValueError(f"count must be 'every' or 'last', not {count!r}")
        wd = self.world
        if self._mark.shape[0] != wd.width or self._segstate.shape[1] != wd.height + 1:
            self._resize()
        out = np.zeros(ticks, np.int64)
        self.hits = []
        if ticks <= 0:
            return out
        passes = self.active_passes()
        if not self.force_pipeline and [p.name for p in passes] == ["water"]:
            if self.always_awake:
                for i in range(ticks):  # the oracle: each tick from all-awake
                    self._awake = True
                    self._water_only(1, out[i:i + 1])
            else:
                self._water_only(ticks, out)
        else:
            self._pipeline(passes, ticks, out, count == "every")
            self._awake = True  # the pipeline keeps no sleep state for the fast path
        return out

    # ------------------------------------------------------------------ the two paths
    def _water_only(self, ticks: int, out: np.ndarray) -> None:
        wd = self.world
        ticks_fn = W.water_ticks_jit if self.engine == "numba" else _water_ticks_py
        ticks_fn(
            wd.mat, wd.water, wd.flags, self._solid, self.seed32, wd.tick, self._rules_id,
            self._mark, self._touch, self._tcnt, self._segstate, out, 1 if self._awake else 0,
        )
        self._awake = False  # sleep lasts into the next call (writers report: invalidate)
        wd.tick += ticks

    def _pipeline(self, passes, ticks: int, out: np.ndarray, every: bool) -> None:
        wd = self.world
        if self._snap is None or self._snap.shape != wd.cells.shape:
            self._snap = np.empty_like(wd.cells)
        # The water kernel's sleep state lives across the ticks of this call; a write by any
        # other pass wakes everything (segstate cleared), which keeps it exact.
        self._segstate[...] = 0
        self._touch[0:2] = 0
        self._tcnt[:] = 0
        diff = _diff_sync_words if self.engine == "numba" else _diff_sync_numpy
        # Only the water kernel reads the sleep state: without it in the pipeline (the liquids
        # pass stands in for it whenever oil or lava is present) there is nothing to wake, and
        # clearing the ~1 MB state after every writing pass cost ~0.1 ms a pass at 1024x512.
        runs = [(p.run, p.name != "water" and any(q.name == "water" for q in passes))
                for p in passes]
        for i in range(ticks):
            counted = every or i == ticks - 1
            if counted and (i == 0 or not every):
                self._snap[...] = wd.cells  # later counted ticks: diff leaves snap == cells
            if self.always_awake:
                self._segstate[...] = 0
            ctx = P.TickContext(self, wd.tick, i + 1)
            for run, wakes_water in runs:
                if run(ctx) and wakes_water:
                    self._segstate[...] = 0
            out[i] = diff(wd.cells, self._snap) if counted else -1
            wd.tick += 1


def compile_kernels() -> None:
    """Make sure every numba kernel is compiled or loaded from the on-disk cache."""
    tiny = World.empty(4, 3)
    tiny.water[0, 1] = 3
    for rules in RULESETS:
        Simulator(tiny.copy(), rules=rules, engine="numba").step(1)
    P.compile_all()
