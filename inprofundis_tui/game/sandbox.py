"""Shaping the cave: brush edits, pouring, opening a dam, undo, and the fluid ledger.

Textual-free on purpose (the app calls it; tests drive it directly).  Every change a person
makes goes through ``Sandbox._commit``, which records the old cells (every layer, from
``World.cells``) for undo and books the units of each fluid it added or removed in the
``Ledger``.  The simulation creates and destroys fluid only in reactions, which it counts in
``Simulator.ledger`` (created, destroyed); so for every fluid ``f``, at every moment::

    units[f] == initial[f] + added[f] - removed[f] + created[f] - destroyed[f]

The tools are generated from the tables: every cell material a level can hold, air (erase),
and every fluid.  Their rules keep the world's invariants (``World.validate``):

- a solid material (rock, dirt, sand, boulder, wood) never destroys the fluid of the cells it
  covers: the fluid is pushed to the nearest open cells with room, as a rising level would
  take it (up through a full pool to its surface, then along it; the brush's own cells let it
  through).  If there is not room enough nearby, the
  edit is refused and nothing changes.  Solids never cover the start or exit marker;
- an open material (moss, fire) keeps the cell's fluid;
- air (erase) empties the cells: their fluid is removed and booked;
- a fluid fills the brush cells up to the capacity of its kind (liquids of a cell <= 8, gases
  of a cell <= 8, separately), turning solid cells into open air first; ``pour`` tops up only
  the open cells (a hose, every tick) and never touches a solid;
- the explorer (``player`` cells, placed by the game) is never painted over.

Callers hold the simulation lock while they edit (the runner's ``lock``).
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import FLUID_LAYERS, GAS_LAYERS, LAYER_INDEX, LIQUID_LAYERS, World

#: Paint materials: every cell material a level file can spell, except air (the eraser).
PAINT_MATERIALS = tuple(str(M.MATERIALS["name"][m]) for m in M.LEVEL_MATERIALS if m != M.AIR)
#: Fluid tools (paint and pour), in table order.
FLUID_TOOLS = M.FLUID_NAMES
#: Paint tools, in the order the material picker cycles through them.
TOOLS = PAINT_MATERIALS + ("air",) + FLUID_TOOLS
BRUSH_SIZES = (1, 2, 3, 4, 5, 6, 7, 8)
#: How far "open dam" cuts along the row each way (a dam, not a tunnel through the world).
DAM_REACH = 24
#: Undo depth in strokes (older ones are forgotten).
UNDO_STROKES = 200
#: How many cells the search for room for displaced fluid may visit before the edit is refused.
PUSH_SEARCH = 4096
#: Cost of rising out of a cell that has liquid room, against 1 for a step sideways: a row
#: fills before the row above it (see ``Sandbox._push_aside``).
RISE = 1000
#: Cost of a step sideways inside a full pool (against 1 along its surface).
SIDE_FULL = 8

_MAT = LAYER_INDEX["mat"]
_FLAGS = LAYER_INDEX["flags"]
_TIMER = LAYER_INDEX["timer"]
_FLUID = np.array(FLUID_LAYERS, np.intp)
_LIQ = np.array(LIQUID_LAYERS, np.intp)
_GAS = np.array(GAS_LAYERS, np.intp)
_SOLID = M.MATERIALS["solid"].astype(bool)


def is_fluid_tool(tool: str) -> bool:
    return tool in FLUID_TOOLS


@dataclass
class Ledger:
    """Units of each fluid (arrays indexed by fluid id) the person put in or took out."""

    initial: np.ndarray
    added: np.ndarray = field(default_factory=lambda: np.zeros(M.NFLUID, np.int64))
    removed: np.ndarray = field(default_factory=lambda: np.zeros(M.NFLUID, np.int64))

    def expected(self, reactions: np.ndarray | None = None) -> np.ndarray:
        """Units of each fluid there should be; ``reactions`` is ``Simulator.ledger``."""
        out = self.initial + self.added - self.removed
        if reactions is not None:
            out = out + reactions[:, 0] - reactions[:, 1]
        return out

    def book(self, delta: np.ndarray) -> None:
        delta = np.asarray(delta, np.int64)
        self.added += np.maximum(delta, 0)
        self.removed += np.maximum(-delta, 0)


@dataclass
class _Edit:
    stroke: int
    ys: np.ndarray
    xs: np.ndarray
    old: np.ndarray  # (len(LAYERS), n): every layer of the cells (ys, xs) before the edit


@dataclass
class EditResult:
    """What an edit did: cells changed, net units booked per fluid, and a one-line message."""

    cells: int
    delta: np.ndarray = field(default_factory=lambda: np.zeros(M.NFLUID, np.int64))
    message: str = ""

    @property
    def water_delta(self) -> int:
        return int(self.delta[M.WATER])


@dataclass
class Sandbox:
    world: World
    #: The reactions' ledger (NFLUID, 2) created/destroyed when something runs the world:
    #: ``Simulator.ledger``, or a function returning it (``SimRunner.reactions``: the whole
    #: world's and region mode's simulators together).
    reactions: object = None
    #: Called with (ys, xs) of the cells every edit wrote (``Simulator.invalidate_cells``:
    #: the engine's sleep lasts across steps, so it must hear of every outside write).
    on_write: object = None
    ledger: Ledger = field(init=False)
    _undo: list = field(default_factory=list, init=False)
    _stroke: int = field(default=0, init=False)
    _stroke_open: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        self.ledger = Ledger(initial=self.units())

    def units(self) -> np.ndarray:
        """Units of each fluid in the world now (int64, by fluid id).  Layer by layer, empty
        layers skipped: no copy of the fluid layers (a 4096x2048 world: 13 ms, was 50-72)."""
        cells = self.world.cells
        out = np.zeros(len(_FLUID), np.int64)
        for k, i in enumerate(_FLUID.tolist()):
            layer = cells[i]
            if layer.any():
                out[k] = int(layer.sum(dtype=np.int64))
        return out

    # --------------------------------------------------------------- strokes
    def begin_stroke(self) -> None:
        """Group the following edits (e.g. one mouse drag) into one undo step."""
        self._stroke += 1
        self._stroke_open = True

    def end_stroke(self) -> None:
        self._stroke_open = False

    def _stroke_id(self) -> int:
        if not self._stroke_open:
            self._stroke += 1
        return self._stroke

    # --------------------------------------------------------------- geometry
    def brush_box(self, x: int, y: int, size: int) -> tuple[int, int, int, int, np.ndarray]:
        """Clip the brush centred on (x, y) to the world: (y0, y1, x0, x1, mask)."""
        r = max(0, int(size) - 1)
        h, w = self.world.mat.shape
        y0, y1 = max(0, y - r), min(h, y + r + 1)
        x0, x1 = max(0, x - r), min(w, x + r + 1)
        yy, xx = np.ogrid[y0 - y : y1 - y, x0 - x : x1 - x]
        # A round brush: cells within radius r (+r/2 so small sizes look square-ish, not a +).
        mask = (yy * yy + xx * xx) <= r * r + r
        return y0, y1, x0, x1, mask

    def _markers_mask(self, y0, y1, x0, x1) -> np.ndarray:
        m = np.zeros((y1 - y0, x1 - x0), bool)
        for pos in (self.world.start, self.world.exit):
            if pos is not None:
                px, py = pos
                if y0 <= py < y1 and x0 <= px < x1:
                    m[py - y0, px - x0] = True
        return m

    # --------------------------------------------------------------- committing
    def _commit(self, ys: np.ndarray, xs: np.ndarray, new: np.ndarray) -> EditResult:
        """Write ``new`` (every layer, (L, n)) into the cells (ys, xs): undo record + ledger.

        Flags (flow direction) are cleared where the material or a fluid changed, the timer
        where the material changed: an edited cell starts afresh."""
        wd = self.world
        old = wd.cells[:, ys, xs]  # fancy indexing: a copy
        mat_ch = old[_MAT] != new[_MAT]
        really = mat_ch | (old[_FLUID] != new[_FLUID]).any(axis=0)
        n = int(really.sum())
        if n == 0:
            return EditResult(0, message="nothing to change here")
        ys, xs, old, new = ys[really], xs[really], old[:, really], new[:, really].copy()
        new[_FLAGS] = 0
        new[_TIMER] = np.where(mat_ch[really], 0, old[_TIMER])
        delta = (new[_FLUID].sum(axis=1, dtype=np.int64)
                 - old[_FLUID].sum(axis=1, dtype=np.int64))
        wd.cells[:, ys, xs] = new
        if self.on_write is not None:
            self.on_write(ys, xs)
        self.ledger.book(delta)
        self._undo.append(_Edit(self._stroke_id(), ys, xs, old))
        self._trim_undo()
        return EditResult(n, delta, "")

    def _commit_box(self, y0, y1, x0, x1, block: np.ndarray, extra=None) -> EditResult:
        """Commit a rectangular block of new cells (plus ``extra`` {(y, x): cell} outside it)."""
        yy, xx = np.mgrid[y0:y1, x0:x1]
        ys, xs, new = yy.ravel(), xx.ravel(), block.reshape(block.shape[0], -1)
        if extra:
            pts = sorted(extra)
            ys = np.concatenate([ys, np.array([p[0] for p in pts], ys.dtype)])
            xs = np.concatenate([xs, np.array([p[1] for p in pts], xs.dtype)])
            new = np.concatenate([new, np.stack([extra[p] for p in pts], axis=1)], axis=1)
        return self._commit(ys, xs, new)

    def _trim_undo(self) -> None:
        if not self._undo:
            return
        oldest_kept = self._undo[-1].stroke - UNDO_STROKES
        if self._undo[0].stroke <= oldest_kept:
            self._undo = [e for e in self._undo if e.stroke > oldest_kept]

    # --------------------------------------------------------------- displacement
    def _push_aside(self, y0, x0, block, covered: np.ndarray, amounts: np.ndarray):
        """Find room for ``amounts`` (units per fluid id) pushed out of the ``covered`` cells
        of ``block`` (the new cells of the box at y0, x0; already solid there, fluid removed).

        A cheapest-first search from the covered cells through open cells and the covered
        cells themselves (costs below); each open cell takes what fits in its liquid and its
        gas capacity.  Writes into ``block`` and returns {(y, x): new cell} for cells outside the
        box, or None when there is not room enough within PUSH_SEARCH cells."""
        wd = self.world
        H, W = wd.height, wd.width
        bh, bw = block.shape[1:]
        remaining = amounts.astype(np.int64).copy()
        extra: dict[tuple[int, int], np.ndarray] = {}

        def cell(y, x):
            if y0 <= y < y0 + bh and x0 <= x < x0 + bw:
                return block[:, y - y0, x - x0]  # a view: writes land in the block
            if (y, x) not in extra:
                extra[(y, x)] = wd.cells[:, y, x].copy()
            return extra[(y, x)]

        def passable(y, x):
            if y0 <= y < y0 + bh and x0 <= x < x0 + bw and covered[y - y0, x - x0]:
                return True
            return not _SOLID[int(cell(y, x)[_MAT])]

        # Dijkstra over cells, cheapest first.  Out of a cell with no liquid room (the brush, a
        # full pool) rising is free and a step sideways costs SIDE_FULL; out of a cell that had
        # room a step sideways costs 1 and rising RISE; down costs RISE.  So displaced liquid
        # goes up through a pool to its surface and spreads along it, one row at a time, as a
        # rising level would -- not into the pool's depths, nor into a tower over the brush.
        dist: dict[tuple[int, int], int] = {}
        heap: list = []
        order = 0
        for cy, cx in zip(*np.nonzero(covered)):
            p = (int(cy) + y0, int(cx) + x0)
            dist[p] = 0
            heap.append((0, order, p))
            order += 1
        heapq.heapify(heap)
        visits = 0
        done = set()
        while heap and remaining.any() and visits < PUSH_SEARCH:
            d, _, (y, x) = heapq.heappop(heap)
            if (y, x) in done:
                continue
            done.add((y, x))
            visits += 1
            c = cell(y, x)
            had_room = False
            if not _SOLID[int(c[_MAT])]:
                for layers, kinds in ((_LIQ, M.LIQUIDS), (_GAS, M.GASES)):
                    room = M.CAPACITY - int(c[layers].sum())
                    if layers is _LIQ and room > 0:
                        had_room = True
                    for layer, f in zip(layers.tolist(), kinds):
                        take = min(room, int(remaining[f]))
                        if take > 0:
                            c[layer] += take
                            remaining[f] -= take
                            room -= take
            for dy, dx in ((-1, 0), (0, -1), (0, 1), (1, 0)):
                q = (y + dy, x + dx)
                if not (0 <= q[0] < H and 0 <= q[1] < W) or q in done or not passable(*q):
                    continue
                if dy < 0:
                    nd = d + (RISE if had_room else 0)
                elif dy > 0:
                    nd = d + RISE
                else:
                    nd = d + (1 if had_room else SIDE_FULL)
                if nd < dist.get(q, 1 << 62):
                    dist[q] = nd
                    heapq.heappush(heap, (nd, order, q))
                    order += 1
        if remaining.any():
            return None
        return extra

    # --------------------------------------------------------------- edits
    def paint(self, x: int, y: int, size: int, tool: str) -> EditResult:
        """Paint the brush at (x, y) with ``tool`` (one of TOOLS; rules in the module doc)."""
        if tool not in TOOLS:
            raise ValueError(f"unknown tool {tool!r}")
        wd = self.world
        y0, y1, x0, x1, mask = self.brush_box(x, y, size)
        block = wd.cells[:, y0:y1, x0:x1].copy()
        mat = block[_MAT]
        mask = mask & (mat != M.PLAYER)
        if is_fluid_tool(tool):
            f = M.fluid_id(tool)
            mat[mask & _SOLID[mat]] = M.AIR
            self._top_up(block, mask, f)
            return self._commit_box(y0, y1, x0, x1, block)
        m = M.material_id(tool)
        if m == M.AIR:
            mat[mask] = M.AIR
            block[_FLUID[:, None], mask] = 0
            return self._commit_box(y0, y1, x0, x1, block)
        if not _SOLID[m]:
            mat[mask] = m
            return self._commit_box(y0, y1, x0, x1, block)
        mask &= ~self._markers_mask(y0, y1, x0, x1)
        fluid = block[_FLUID[:, None], mask]  # (NFLUID, covered cells)
        amounts = fluid.sum(axis=1, dtype=np.int64)
        mat[mask] = m
        block[_FLUID[:, None], mask] = 0
        extra = None
        if amounts.any():
            extra = self._push_aside(y0, x0, block, mask, amounts)
            if extra is None:
                return EditResult(0, message=f"no room to push the fluid aside: {tool} not "
                                  "painted (erase the fluid first)")
        return self._commit_box(y0, y1, x0, x1, block, extra)

    @staticmethod
    def _top_up(block: np.ndarray, mask: np.ndarray, f: int) -> None:
        """Fill fluid ``f`` in the open ``mask`` cells of ``block`` up to its kind's capacity."""
        layers = _GAS if M.FLUIDS["gas"][f] else _LIQ
        room = M.CAPACITY - block[layers].sum(axis=0, dtype=np.int16)
        ok = mask & ~_SOLID[block[_MAT]] & (room > 0)
        layer = FLUID_LAYERS[f]
        block[layer][ok] = (block[layer][ok] + room[ok]).astype(np.uint8)

    def pour(self, x: int, y: int, size: int = 1, fluid: str = "water") -> EditResult:
        """Top the open cells of the brush up with ``fluid`` (solid cells are left alone)."""
        f = M.fluid_id(fluid)
        y0, y1, x0, x1, mask = self.brush_box(x, y, size)
        block = self.world.cells[:, y0:y1, x0:x1].copy()
        self._top_up(block, mask, f)
        return self._commit_box(y0, y1, x0, x1, block)

    def open_dam(self, x: int, y: int, size: int = 1) -> EditResult:
        """Cut through the wall under the cursor: on each brush row, clear the run of solid
        cells that contains column x (up to DAM_REACH cells each way; never the explorer)."""
        wd = self.world
        h, w = wd.mat.shape
        if not (0 <= x < w and 0 <= y < h) or not M.SOLID[wd.mat[y, x]]:
            return EditResult(0, message="open dam: put the cursor on a wall")
        r = max(0, int(size) - 1)
        y0, y1 = max(0, y - r), min(h, y + r + 1)
        x0, x1 = max(0, x - DAM_REACH), min(w, x + DAM_REACH + 1)
        block = wd.cells[:, y0:y1, x0:x1].copy()
        solid = _SOLID[block[_MAT]] & (block[_MAT] != M.PLAYER)
        change = np.zeros_like(solid)
        cx = x - x0
        for i in range(y1 - y0):
            if not solid[i, cx]:
                continue
            a = cx
            while a > 0 and solid[i, a - 1]:
                a -= 1
            b = cx
            while b < solid.shape[1] - 1 and solid[i, b + 1]:
                b += 1
            change[i, a : b + 1] = True
        block[_MAT][change] = M.AIR  # solid cells hold no fluid: nothing to move
        res = self._commit_box(y0, y1, x0, x1, block)
        if res.cells:
            res.message = f"opened the dam: {res.cells} cells of wall removed"
        return res

    # --------------------------------------------------------------- undo
    def can_undo(self) -> bool:
        return bool(self._undo)

    def undo(self) -> EditResult:
        """Restore every layer of the cells of the last stroke as they were before it (the
        fluid units that differ from now are booked, so the ledger stays exact)."""
        if not self._undo:
            return EditResult(0, message="nothing to undo")
        wd = self.world
        stroke = self._undo[-1].stroke
        cells = 0
        delta = np.zeros(M.NFLUID, np.int64)
        while self._undo and self._undo[-1].stroke == stroke:
            e = self._undo.pop()
            now = wd.cells[:, e.ys, e.xs]
            cells += int((now != e.old).any(axis=0).sum())
            d = e.old[_FLUID].sum(axis=1, dtype=np.int64) - now[_FLUID].sum(axis=1, dtype=np.int64)
            wd.cells[:, e.ys, e.xs] = e.old
            if self.on_write is not None:
                self.on_write(e.ys, e.xs)
            self.ledger.book(d)
            delta += d
        return EditResult(cells, delta, f"undone ({cells} cells)")

    # --------------------------------------------------------------- the ledger
    def reaction_ledger(self) -> np.ndarray | None:
        return self.reactions() if callable(self.reactions) else self.reactions

    def expected(self) -> np.ndarray:
        return self.ledger.expected(self.reaction_ledger())

    def check(self) -> bool:
        """The ledger invariant (see module doc), for every fluid."""
        return bool(np.array_equal(self.units(), self.expected()))
