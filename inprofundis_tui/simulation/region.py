"""Simulate only the view plus a margin and freeze the rest of the world, as In Profundis did.

``RegionSimulator(world, margin=32)``; ``set_view(x, y, w, h)``; ``step(n)``.  Each ``step``
copies the *region* (the view grown by ``margin`` cells on every side, clipped to the world and
aligned, see below) into a sub-world, runs the ordinary ``Simulator`` on it (any ruleset, any
engine, every pass: only the public ``Simulator(world, rules, engine).step(n)`` is used), and
writes it back.  Cells outside the region are not read and not written: they are frozen.

The region's edge: the implicit solid border.
  The sub-world's edge behaves as the world's own border -- nothing enters or leaves -- so
  **mass is exact in the whole world by construction** (each fluid's total in the region is
  what the sub-world's ledger says, and the frozen part is untouched).  Water that would flow
  out of the region piles up against the edge instead, and water outside that would flow in
  stays put: that is the error the margin absorbs before it reaches the view, measured by
  ``bench/region.py``.  The alternative, a frozen ring of the real neighbour cells that the
  region reads but never writes, cannot be built on the public ``Simulator``: the kernels
  process every water cell of the array they get, so real neighbour water placed in a ring
  would move (and whatever it moved would have to be written back or thrown away -- the first
  makes the ring just a one-cell-larger region with the same wall behind it, the second breaks
  mass).  A true read-only ring needs a kernel parameter (a per-row column range, or a frozen
  mask, that the scan skips while its rules still read the cells); left for a kernel change.

Alignment: the region's top row is even and its columns start and end on multiples of 8
(``ALIGN_Y``, ``ALIGN_X``; clipped at the world's edge).  Even rows keep every row's scan
direction, which alternates with the parity of (row + tick), the same as in the full
simulation.  The columns make the staleness bookkeeping per 8x2 tile exact.

Randomness in world coordinates: not possible without a kernel offset parameter.  The kernels
hash (seed, tick, x, y) with the sub-world's *local* x, y, and the hash cannot absorb an offset
(x enters it through a mixer, not a sum).  So ties broken by the hash differ from the full
simulation's at the same cell unless the region starts at (0, 0), and the region mode is
deterministic *given the same sequence of calls* (views, margins, step sizes, catch-ups): the
same calls on the same world give the same world, bit for bit, on every run and engine.  The
error table measures the difference from the full simulation anyway.  A region covering the
whole world is the full simulation, bit for bit.

Catching up what comes into view.  Every 8x2 tile remembers the tick it was last simulated to
(``stamp``).  When a ``step`` finds tiles of the region behind the world's tick (they were
frozen and the view moved onto them), it first catches them up, on the stale part only (split
into strips: the columns and rows that are entirely stale, then rectangles of what is left;
never a tile that is up to date), each strip grown by up to ``catch_margin`` cells into tiles
outside the region that are stale too, and run as a walled sub-world of its own:

- ``"ticks"``: run the skipped ticks, at most ``catch_ticks`` of them (the last ones: ticks
  ``now - k .. now - 1``);
- ``"settle"``: a quick settle (pour the water into its basins, then up to ``catch_ticks``
  ordinary ticks): ``generation.settle.settle_fast``, passed in as ``settle=`` because the
  layers point one way (simulation never imports generation);
- ``"auto"``: ``ticks`` when the lag fits in ``catch_ticks``, else ``settle``;
- ``"none"``: nothing (the frozen state is simply taken up again).

Every catch-up is recorded in ``catchups`` (box, strategy, lag, ticks, seconds; the most recent
``KEEP_CATCHUPS``) and counted in ``catchup_count`` / ``catchup_seconds``.  The catch-up
keeps mass exact (walled) and the world valid (``World.validate``).

Sleep: the copy into the sub-world is a write the engine does not see.  When the region's
content differs from what the sub-world held after its last step (the view moved, or the
sandbox edited it), the sub-world's ``Simulator`` is rebuilt, so no sleep or cache state of the
engine ever outlives a change it did not make (today the engine's sleep state lives inside one
``step`` call anyway).
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation.engine import DEFAULT_ENGINE, DEFAULT_RULES, Simulator

ALIGN_X = 8
ALIGN_Y = 2
STRATEGIES = ("auto", "ticks", "settle", "none")
DEFAULT_MARGIN = 32
DEFAULT_CATCH_TICKS = 200
DEFAULT_CATCH_MARGIN = 32
KEEP_CATCHUPS = 1000


class Rect(NamedTuple):
    """Half-open cell rectangle [x0, x1) x [y0, y1) in world coordinates."""

    x0: int
    y0: int
    x1: int
    y1: int

    @property
    def width(self) -> int:
        return self.x1 - self.x0

    @property
    def height(self) -> int:
        return self.y1 - self.y0

    @property
    def cells(self) -> int:
        return max(self.width, 0) * max(self.height, 0)

    def empty(self) -> bool:
        return self.x1 <= self.x0 or self.y1 <= self.y0


def _floor(v: int, a: int) -> int:
    return v // a * a


def _ceil(v: int, a: int) -> int:
    return -(-v // a) * a


def region_for(width: int, height: int, view: tuple[int, int, int, int], margin: int) -> Rect:
    """The aligned region of a view (x, y, w, h) grown by ``margin``, clipped to the world."""
    x, y, w, h = (int(v) for v in view)
    m = max(int(margin), 0)
    x0 = _floor(min(max(x - m, 0), width), ALIGN_X)
    y0 = _floor(min(max(y - m, 0), height), ALIGN_Y)
    x1 = min(_ceil(max(x + w + m, 0), ALIGN_X), width)
    y1 = min(_ceil(max(y + h + m, 0), ALIGN_Y), height)
    return Rect(x0, y0, max(x1, x0), max(y1, y0))


def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) runs of True in a 1-D bool array."""
    out = []
    start = None
    for i, f in enumerate(flags.tolist()):
        if f and start is None:
            start = i
        elif not f and start is not None:
            out.append((start, i))
            start = None
    if start is not None:
        out.append((start, len(flags)))
    return out


def stale_boxes(stale: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Cover a tile mask with boxes (ty0, tx0, ty1, tx1), half-open, that hold stale tiles
    only: the runs of wholly stale columns, then the runs of wholly stale rows among the other
    columns (for a rectangle minus a rectangle -- what moving a view leaves -- that is all),
    then greedy rectangles over whatever is left."""
    boxes: list[tuple[int, int, int, int]] = []
    if not stale.any():
        return boxes
    th, tw = stale.shape
    left = stale.copy()
    cols = stale.all(axis=0)
    for a, b in _runs(cols):
        boxes.append((0, a, th, b))
    left[:, cols] = False
    other = ~cols
    rows = (stale | cols[None, :]).all(axis=1) & left.any(axis=1)
    for ra, rb in _runs(rows):
        for ca, cb in _runs(other):
            if left[ra:rb, ca:cb].any():
                boxes.append((ra, ca, rb, cb))
                left[ra:rb, ca:cb] = False
    while left.any():  # anything else: greedy rectangles of stale tiles only
        ys, xs = np.nonzero(left)
        y0, x0 = int(ys[0]), int(xs[0])
        x1 = x0 + 1
        while x1 < tw and left[y0, x1]:
            x1 += 1
        y1 = y0 + 1
        while y1 < th and left[y1, x0:x1].all():
            y1 += 1
        boxes.append((y0, x0, y1, x1))
        left[y0:y1, x0:x1] = False
    return boxes


class RegionSimulator:
    """Steps only the region around a view (see the module doc); the rest stays frozen.

    ``ledger``: (NFLUID, 2) created / destroyed by reactions, over every sub-simulation.
    ``hits``: the last step's falling-solid impacts, in world coordinates.
    """

    def __init__(self, world: World, rules: str = DEFAULT_RULES, engine: str = DEFAULT_ENGINE,
                 margin: int = DEFAULT_MARGIN, catch_up: str = "ticks",
                 catch_ticks: int = DEFAULT_CATCH_TICKS, settle=None,
                 catch_margin: int = DEFAULT_CATCH_MARGIN):
        if catch_up not in STRATEGIES:
            raise ValueError(f"unknown catch-up {catch_up!r} (choose from {', '.join(STRATEGIES)})")
        if catch_up in ("auto", "settle") and settle is None:
            raise ValueError(f"catch-up {catch_up!r} needs settle= (generation.settle.settle_fast)")
        Simulator(World.empty(1, 1), rules=rules, engine=engine)  # validates rules and engine
        self.world = world
        self.rules = rules
        self.engine = engine
        self.margin = int(margin)
        self.catch_up = catch_up
        self.catch_ticks = int(catch_ticks)
        self.catch_margin = int(catch_margin)
        #: settle(world, max_ticks=, rules=) -> report with ``.ticks``; settles in place.
        self.settle = settle
        self.view: tuple[int, int, int, int] = (0, 0, world.width, world.height)
        th = _ceil(world.height, ALIGN_Y) // ALIGN_Y
        tw = _ceil(world.width, ALIGN_X) // ALIGN_X
        #: Per 8x2 tile: the world tick it has been simulated (or caught up) to.
        self.stamp = np.full((th, tw), int(world.tick), np.int64)
        self.ledger = np.zeros((M.NFLUID, 2), np.int64)
        self.hits: list[tuple[int, int, int]] = []
        self.catchups: list[dict] = []  # the most recent catch-ups (see KEEP_CATCHUPS)
        self.catchup_count = 0
        self.catchup_seconds = 0.0
        self._sub: World | None = None
        self._sim: Simulator | None = None
        self._sub_rect: Rect | None = None

    # ------------------------------------------------------------ geometry
    def set_view(self, x: int, y: int, w: int, h: int) -> None:
        self.view = (int(x), int(y), int(w), int(h))

    @property
    def region(self) -> Rect:
        return region_for(self.world.width, self.world.height, self.view, self.margin)

    def _tiles(self, r: Rect) -> tuple[slice, slice]:
        return (slice(r.y0 // ALIGN_Y, _ceil(r.y1, ALIGN_Y) // ALIGN_Y),
                slice(r.x0 // ALIGN_X, _ceil(r.x1, ALIGN_X) // ALIGN_X))

    def mark_current(self) -> None:
        """Declare every tile up to date (the whole world was simulated up to its tick by
        someone else, e.g. the full simulation before switching to region mode)."""
        self.stamp[...] = int(self.world.tick)

    def stale_tiles(self) -> int:
        """8x2 tiles behind the world's tick (frozen while the view was elsewhere)."""
        return int(np.count_nonzero(self.stamp < self.world.tick))

    # ------------------------------------------------------------ stepping
    def step(self, ticks: int = 1, count: str = "every") -> np.ndarray:
        """Advance the region ``ticks`` ticks (the rest frozen); returns the changed-cell count
        of each tick -- exact for the whole world, since nothing outside the region changes.
        ``count`` as in ``Simulator.step``."""
        wd = self.world
        out = np.zeros(max(int(ticks), 0), np.int64)
        self.hits = []
        if ticks <= 0:
            return out
        r = self.region
        if r.empty():
            wd.tick += ticks
            return out
        self._catch_up(r)
        sub, sim = self._load(r)
        out = sim.step(ticks, count)
        wd.cells[:, r.y0:r.y1, r.x0:r.x1] = sub.cells
        self.hits = [(x + r.x0, y + r.y0, m) for (x, y, m) in sim.hits]
        wd.tick += ticks
        self.stamp[self._tiles(r)] = wd.tick
        return out

    def _load(self, r: Rect) -> tuple[World, Simulator]:
        """The sub-world of ``r`` holding the world's current cells, and its simulator."""
        wd = self.world
        slab = wd.cells[:, r.y0:r.y1, r.x0:r.x1]
        sub = self._sub
        if sub is None or self._sub_rect != r or not np.array_equal(sub.cells, slab):
            if sub is None or sub.cells.shape != slab.shape:
                sub = World.from_cells(slab, seed=wd.seed, tick=wd.tick)
            else:
                sub.cells[...] = slab
            self._retire_sim()
            self._sub, self._sub_rect = sub, r
        sub.seed = wd.seed
        sub.tick = wd.tick
        if self._sim is None:
            self._sim = Simulator(sub, rules=self.rules, engine=self.engine)
        return sub, self._sim

    def _retire_sim(self) -> None:
        if self._sim is not None:
            self.ledger += self._sim.ledger
            self._sim = None

    def total_ledger(self) -> np.ndarray:
        """Created / destroyed units per fluid so far (the live sub-simulator included)."""
        out = self.ledger.copy()
        if self._sim is not None:
            out += self._sim.ledger
        return out

    # ------------------------------------------------------------ catching up
    def _catch_up(self, r: Rect) -> None:
        """Catch up the stale tiles of ``r``, one box at a time (each grown into stale tiles
        outside, see ``_grow``), until none is left."""
        wd = self.world
        now = wd.tick
        sl = self._tiles(r)
        ty0, tx0 = sl[0].start, sl[1].start
        while True:
            stamps = self.stamp[sl]
            stale = stamps < now
            if not stale.any():
                return
            by0, bx0, by1, bx1 = stale_boxes(stale)[0]
            tiles = self._grow(ty0 + by0, tx0 + bx0, ty0 + by1, tx0 + bx1)
            gy0, gx0, gy1, gx1 = tiles
            box = Rect(gx0 * ALIGN_X, gy0 * ALIGN_Y,
                       min(gx1 * ALIGN_X, wd.width), min(gy1 * ALIGN_Y, wd.height))
            lag = int(now - self.stamp[gy0:gy1, gx0:gx1].min())
            rec = self.catch_up_box(box, lag)
            self.catchup_count += 1
            self.catchup_seconds += rec["seconds"]
            self.catchups.append(rec)
            if len(self.catchups) > KEEP_CATCHUPS:  # a long session: keep the recent ones
                del self.catchups[: KEEP_CATCHUPS // 2]
            self.stamp[gy0:gy1, gx0:gx1] = now

    def _grow(self, y0: int, x0: int, y1: int, x1: int) -> tuple[int, int, int, int]:
        """Grow a tile box by up to ``catch_margin`` cells on each side over tiles that are
        stale too: a catch-up box's edge is a wall, and water that really flows out of a thin
        strip cannot leave it, so a wider box (of cells that were frozen anyway) puts the wall
        further from what comes into view; it also catches up the next strips in one go."""
        now = self.world.tick
        st = self.stamp
        th, tw = st.shape
        kx = max(self.catch_margin, 0) // ALIGN_X
        ky = max(self.catch_margin, 0) // ALIGN_Y

        def run(flags) -> int:  # leading Trues
            n = 0
            for f in flags.tolist():
                if not f:
                    break
                n += 1
            return n

        x0 -= run((st[y0:y1, max(x0 - kx, 0):x0] < now).all(axis=0)[::-1])
        x1 += run((st[y0:y1, x1:min(x1 + kx, tw)] < now).all(axis=0))
        y0 -= run((st[max(y0 - ky, 0):y0, x0:x1] < now).all(axis=1)[::-1])
        y1 += run((st[y1:min(y1 + ky, th), x0:x1] < now).all(axis=1))
        return y0, x0, y1, x1

    def catch_up_box(self, box: Rect, lag: int, strategy: str | None = None) -> dict:
        """Bring the cells of ``box`` (frozen ``lag`` ticks) up to date by ``strategy`` (default:
        this simulator's), as a walled sub-world; returns the record kept in ``catchups``."""
        wd = self.world
        strategy = strategy or self.catch_up
        if strategy == "auto":
            strategy = "ticks" if lag <= self.catch_ticks else "settle"
        t = time.perf_counter()
        ran = 0
        if strategy != "none" and lag > 0:
            slab = wd.cells[:, box.y0:box.y1, box.x0:box.x1]
            sub = World.from_cells(slab, seed=wd.seed)
            if strategy == "ticks":
                ran = min(lag, self.catch_ticks)
                sub.tick = wd.tick - ran
                sim = Simulator(sub, rules=self.rules, engine=self.engine)
                sim.step(ran)
                self.ledger += sim.ledger
            else:
                if self.settle is None:
                    raise ValueError("catch-up 'settle' needs settle= (generation.settle.settle_fast)")
                sub.tick = wd.tick
                before = sub.units()
                ran = self.settle(sub, max_ticks=self.catch_ticks, rules=self.rules).ticks
                # The settle's own simulator is not ours: book what its ticks' reactions made
                # or used up as the net change of each fluid, so the books stay exact.
                for f, (name, units) in enumerate(sub.units().items()):
                    d = units - before[name]
                    self.ledger[f, 0 if d > 0 else 1] += abs(d)
            slab[...] = sub.cells
        return dict(box=tuple(box), strategy=strategy, lag=lag, ticks=ran,
                    seconds=time.perf_counter() - t)
