"""Shaping the cave: brush edits, pouring, opening a dam, undo, and the water ledger.

Textual-free on purpose (the app calls it; tests drive it directly).  Every change a person
makes goes through ``Sandbox._apply``, which records the old cells for undo and books the water
it added or removed in the ``Ledger``.  The simulation conserves water, so at every moment::

    world.total_water() == ledger.initial + ledger.added - ledger.removed

Callers hold the simulation lock while they edit (the runner's ``lock``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World

#: Paint tools, in the order the material picker cycles through them.
TOOLS = ("rock", "dirt", "air", "water")
BRUSH_SIZES = (1, 2, 3, 4, 5, 6, 7, 8)
#: How far "open dam" cuts along the row each way (a dam, not a tunnel through the world).
DAM_REACH = 24
#: Undo depth in strokes (older ones are forgotten).
UNDO_STROKES = 200


@dataclass
class Ledger:
    """Water units the person put in or took out, to check the total against."""

    initial: int
    added: int = 0
    removed: int = 0

    @property
    def expected(self) -> int:
        return self.initial + self.added - self.removed

    def book(self, delta: int) -> None:
        if delta > 0:
            self.added += delta
        elif delta < 0:
            self.removed -= delta


@dataclass
class _Edit:
    stroke: int
    y0: int
    x0: int
    mat: np.ndarray
    water: np.ndarray
    flags: np.ndarray


@dataclass
class EditResult:
    """What an edit did: cells changed, net water booked, and a one-line message."""

    cells: int
    water_delta: int
    message: str = ""


@dataclass
class Sandbox:
    world: World
    ledger: Ledger = field(init=False)
    _undo: list = field(default_factory=list, init=False)
    _stroke: int = field(default=0, init=False)
    _stroke_open: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        self.ledger = Ledger(initial=self.world.total_water())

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

    # --------------------------------------------------------------- edits
    def _apply(self, y0, y1, x0, x1, new_mat, new_water, changed_mask) -> EditResult:
        wd = self.world
        sl = (slice(y0, y1), slice(x0, x1))
        old_mat = wd.mat[sl].copy()
        old_water = wd.water[sl].copy()
        old_flags = wd.flags[sl].copy()
        mat = np.where(changed_mask, new_mat, old_mat).astype(np.uint8)
        water = np.where(changed_mask, new_water, old_water).astype(np.uint8)
        flags = np.where(changed_mask & ((mat != old_mat) | (water != old_water)), 0, old_flags)
        really = (mat != old_mat) | (water != old_water)
        n = int(really.sum())
        if n == 0:
            return EditResult(0, 0, "nothing to change here")
        delta = int(water.sum(dtype=np.int64)) - int(old_water.sum(dtype=np.int64))
        wd.mat[sl] = mat
        wd.water[sl] = water
        wd.flags[sl] = flags.astype(np.uint8)
        self.ledger.book(delta)
        self._undo.append(_Edit(self._stroke_id(), y0, x0, old_mat, old_water, old_flags))
        self._trim_undo()
        return EditResult(n, delta, "")

    def _trim_undo(self) -> None:
        if not self._undo:
            return
        oldest_kept = self._undo[-1].stroke - UNDO_STROKES
        if self._undo[0].stroke <= oldest_kept:
            self._undo = [e for e in self._undo if e.stroke > oldest_kept]

    def paint(self, x: int, y: int, size: int, tool: str) -> EditResult:
        """Paint the brush at (x, y) with ``tool`` (rock, dirt, air or water).

        Rock and dirt replace whatever is there (water in those cells is removed and booked);
        air empties the cells (erase); water fills open cells to full and turns solid cells into
        full water.  The player start and the exit are never covered by a solid.
        """
        if tool not in TOOLS:
            raise ValueError(f"unknown tool {tool!r}")
        y0, y1, x0, x1, mask = self.brush_box(x, y, size)
        if tool == "water":
            new_mat = np.uint8(M.AIR)
            new_water = np.uint8(M.CAPACITY)
            change = mask
        else:
            new_mat = np.uint8(M.material_id(tool))
            new_water = np.uint8(0)
            change = mask
            if M.SOLID[new_mat]:
                change = mask & ~self._markers_mask(y0, y1, x0, x1)
        return self._apply(y0, y1, x0, x1, new_mat, new_water, change)

    def pour(self, x: int, y: int, size: int = 1) -> EditResult:
        """Top the open cells of the brush up to full (solid cells are left alone)."""
        y0, y1, x0, x1, mask = self.brush_box(x, y, size)
        open_ = M.SOLID[self.world.mat[y0:y1, x0:x1]] == 0
        return self._apply(y0, y1, x0, x1, self.world.mat[y0:y1, x0:x1], np.uint8(M.CAPACITY),
                           mask & open_)

    def open_dam(self, x: int, y: int, size: int = 1) -> EditResult:
        """Cut through the wall under the cursor: on each brush row, clear the run of solid
        cells that contains column x (up to DAM_REACH cells each way)."""
        wd = self.world
        h, w = wd.mat.shape
        if not (0 <= x < w and 0 <= y < h) or not M.SOLID[wd.mat[y, x]]:
            return EditResult(0, 0, "open dam: put the cursor on a wall")
        r = max(0, int(size) - 1)
        y0, y1 = max(0, y - r), min(h, y + r + 1)
        x0, x1 = max(0, x - DAM_REACH), min(w, x + DAM_REACH + 1)
        solid = M.SOLID[wd.mat[y0:y1, x0:x1]].astype(bool)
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
        res = self._apply(y0, y1, x0, x1, np.uint8(M.AIR), np.uint8(0), change)
        if res.cells:
            res.message = f"opened the dam: {res.cells} cells of wall removed"
        return res

    # --------------------------------------------------------------- undo
    def undo(self) -> EditResult:
        """Restore the cells of the last stroke as they were before it (water booked)."""
        if not self._undo:
            return EditResult(0, 0, "nothing to undo")
        wd = self.world
        stroke = self._undo[-1].stroke
        cells = delta = 0
        while self._undo and self._undo[-1].stroke == stroke:
            e = self._undo.pop()
            h, w = e.mat.shape
            sl = (slice(e.y0, e.y0 + h), slice(e.x0, e.x0 + w))
            before = int(wd.water[sl].sum(dtype=np.int64))
            cells += int(((wd.mat[sl] != e.mat) | (wd.water[sl] != e.water)).sum())
            wd.mat[sl] = e.mat
            wd.water[sl] = e.water
            wd.flags[sl] = e.flags
            d = int(e.water.sum(dtype=np.int64)) - before
            self.ledger.book(d)
            delta += d
        return EditResult(cells, delta, f"undone ({cells} cells)")

    def check(self) -> bool:
        """The ledger invariant (see module doc)."""
        return self.world.total_water() == self.ledger.expected
