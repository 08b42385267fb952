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


def diff_sync(cur, snap, cur_tail, snap_tail):
    """Cells where any layer differs between the world and the snapshot; then snap = world.

    cur, snap: uint64 (L, n) -- each layer's cells read as whole 8-cell words (a cell is the
    same byte of the same word in every layer, so the layers' XORs can be OR-ed together);
    cur_tail, snap_tail: uint8 (L, t) the cells after the last whole word.
    """
    L = cur.shape[0]
    n = 0
    for j in range(cur.shape[1]):
        d = np.uint64(0)
        for k in range(L):
            a = cur[k, j]
            b = snap[k, j]
            if a != b:
                d |= a ^ b
                snap[k, j] = a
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
        self._resize()

    def _resize(self) -> None:
        w = self.world.width
        self._mark = np.zeros(w, np.int64)
        self._touch = np.zeros((8, w), np.int64)
        self._tcnt = np.zeros(2, np.int64)
        self._segstate = np.zeros((7, self.world.height + 1, (w + W.SEG - 1) // W.SEG), np.int64)
        self._snap = None
        self.scratch: dict[str, np.ndarray] = {}  # per-pass buffers, keyed by the pass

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
            self._water_only(ticks, out)
        else:
            self._pipeline(passes, ticks, out, count == "every")
        return out

    # ------------------------------------------------------------------ the two paths
    def _water_only(self, ticks: int, out: np.ndarray) -> None:
        wd = self.world
        ticks_fn = W.water_ticks_jit if self.engine == "numba" else _water_ticks_py
        ticks_fn(
            wd.mat, wd.water, wd.flags, self._solid, self.seed32, wd.tick, self._rules_id,
            self._mark, self._touch, self._tcnt, self._segstate, out,
        )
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
        for i in range(ticks):
            counted = every or i == ticks - 1
            if counted and (i == 0 or not every):
                self._snap[...] = wd.cells  # later counted ticks: diff leaves snap == cells
            ctx = P.TickContext(self, wd.tick, i + 1)
            for p in passes:
                foreign = p.run(ctx)
                if foreign and p.name != "water":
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
