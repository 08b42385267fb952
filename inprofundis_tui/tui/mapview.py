"""The map: one Line-API widget (a ScrollView with ``render_line``) over the world arrays.

Per frame (``sync``):
1. snapshot every layer of the cells under the view (plus three rows above, for the depth colours)
   while holding the simulation lock -- the kernel mutates the arrays in place, so this is what
   keeps what is drawn consistent;
2. turn them into codes with vectorised numpy (``palette.cell_codes``) on a canvas the size of
   the view (cells outside a small world get the "outside" code; small worlds are centred);
3. compare with the previous frame's codes: only rows with a changed cell get a new ``Strip``,
   and only the changed span of each such row is refreshed (fewer bytes over SSH);
4. a row's Strip is run-length Segments: one Segment per run of equal *style* (not glyph), the
   text of the whole view decoded from code points in one call.

Bytes over slow links (see also ``tui/sgr.py``, which rewrites the styles as transitions):

- a changed row is sent as its changed *spans* (runs of changed cells, merged across gaps of
  at most ``SPAN_GAP`` unchanged cells, which cost less than a cursor move); the app crops
  each span out of the row exactly (``tui/spans.py``: Textual itself resends a row from the
  widget's left edge to the span's end);
- ``sync(defer_far=True)`` (the frame timer's frames, never an action's): rows more than
  ``NEAR_ROWS`` from the cursor are redrawn on every ``far_every``-th frame only, round-robin by
  row, so a far-off change shows at most ``far_every - 1`` frames late (1 frame, 33-50 ms at
  20-30 frames/s) and the picture is whole again ``far_every - 1`` frames after the world stops.

Scrolling is Textual's (virtual size = world size); ``render_line`` notices when the view moved
or resized since the last sync and rebuilds on the spot, so a frame never shows stale rows.
"""

from __future__ import annotations

import time

import numpy as np
from rich.segment import Segment
from textual import events
from textual.geometry import Region, Size
from textual.message import Message
from textual.scroll_view import ScrollView
from textual.strip import Strip

from inprofundis_tui.tui import palette as P
from inprofundis_tui.game.clock import SimRunner


#: Unchanged cells between two changed spans of a row above which they are sent separately
#: (a cursor move and a restated style cost about as much as 8 cells).
SPAN_GAP = 8
#: Rows within this distance of the cursor row are always redrawn at once (defer_far).
NEAR_ROWS = 8
#: Far rows are redrawn on every FAR_EVERY-th frame (defer_far): staleness <= FAR_EVERY - 1.
FAR_EVERY = 2


def row_spans(changed: np.ndarray, gap: int = SPAN_GAP) -> list[tuple[int, int]]:
    """The spans [a, b) to send for one row's bool ``changed`` cells: runs of changed cells,
    merged across at most ``gap`` unchanged ones."""
    idx = np.flatnonzero(changed)
    if len(idx) == 0:
        return []
    breaks = np.flatnonzero(np.diff(idx) > gap + 1).tolist()
    idx = idx.tolist()
    spans, a = [], idx[0]
    for k in breaks:
        spans.append((a, idx[k] + 1))
        a = idx[k + 1]
    spans.append((a, idx[-1] + 1))
    return spans


def far_rows_due(rows: np.ndarray, cursor_row: int, frame: int, every: int = FAR_EVERY,
                 near: int = NEAR_ROWS) -> np.ndarray:
    """Bool per view row in ``rows``: may it be redrawn this frame?  Near the cursor: always;
    farther: when ``(row + frame) % every == 0`` (each far row once every ``every`` frames)."""
    rows = np.asarray(rows)
    near_ok = np.abs(rows - cursor_row) <= near
    return near_ok | ((rows + frame) % max(1, every) == 0)


class MapView(ScrollView, can_focus=True, inherit_bindings=False):
    """Draws the world and its cursor; posts ``MapView.Pointer`` for mouse edits."""

    class Pointer(Message):
        """The mouse pressed or dragged over world cell (x, y)."""

        def __init__(self, x: int, y: int, button: int, kind: str) -> None:
            super().__init__()
            self.x, self.y, self.button, self.kind = x, y, button, kind

    def __init__(self, runner: SimRunner, glyphs: str = "unicode", far_every: int = FAR_EVERY,
                 **kwargs) -> None:
        super().__init__(**kwargs)
        self.far_every = far_every  # defer_far frames: far rows once every far_every frames
        self.rows_deferred = 0  # changed far rows left for a later frame in the last sync
        self.runner = runner
        self.world = runner.world
        self.set_glyphs(glyphs, refresh=False)
        start = self.world.start or (self.world.width // 2, self.world.height // 2)
        self.cursor_x, self.cursor_y = int(start[0]), int(start[1])
        self.brush = 1
        self.mode = "paint"  # "paint" | "look" | "pour": picks the cursor's overlay layer
        self.virtual_size = Size(self.world.width, self.world.height)
        self._key = None  # (origin x, origin y, view w, view h, glyphs) of the cached strips
        self._codes: np.ndarray | None = None
        self._strips: list[Strip] = []
        self._tex_key = None
        self._tex = None
        self.frames = 0  # syncs that composed the view
        self.last_sync = 0.0
        self.rows_redrawn = 0  # rows rebuilt in the last sync
        self._dragging = False
        self._blank = Strip.blank(0)

    # ------------------------------------------------------------ configuration
    def set_glyphs(self, glyphs: str, refresh: bool = True) -> None:
        self.glyphs = glyphs
        self.palette = P.build_palette(glyphs)
        self._outside_style = self.palette.styles[int(self.palette.style_id[self.palette.outside_code])]
        self._key = None
        if refresh:
            self.refresh()

    # ------------------------------------------------------------ geometry
    def view_origin(self) -> tuple[int, int, int, int]:
        """(world x, world y) of the view's top-left cell, and the view's width and height."""
        vw, vh = self.size
        sx, sy = int(round(self.scroll_offset.x)), int(round(self.scroll_offset.y))
        pad_x = max(0, (vw - self.world.width) // 2)
        pad_y = max(0, (vh - self.world.height) // 2)
        return sx - pad_x, sy - pad_y, vw, vh

    def to_world(self, wx: int, wy: int) -> tuple[int, int]:
        ox, oy, _, _ = self.view_origin()
        return ox + wx, oy + wy

    def move_cursor(self, dx: int, dy: int) -> None:
        self.set_cursor(self.cursor_x + dx, self.cursor_y + dy)

    def set_cursor(self, x: int, y: int) -> None:
        self.cursor_x = min(max(0, int(x)), self.world.width - 1)
        self.cursor_y = min(max(0, int(y)), self.world.height - 1)
        self.follow_cursor()

    def follow_cursor(self, center: bool = False) -> None:
        """Scroll so the cursor stays a few cells inside the view."""
        vw, vh = self.size
        if vw <= 0 or vh <= 0:
            return
        sx, sy = int(round(self.scroll_offset.x)), int(round(self.scroll_offset.y))
        nx = self._follow(sx, self.cursor_x, vw, self.world.width, center)
        ny = self._follow(sy, self.cursor_y, vh, self.world.height, center)
        if (nx, ny) != (sx, sy):
            self.scroll_to(nx, ny, animate=False, force=True)

    @staticmethod
    def _follow(s: int, c: int, view: int, world: int, center: bool) -> int:
        if world <= view:
            return 0
        if center:
            s = c - view // 2
        else:
            m = min(4, view // 4)
            if c - s < m:
                s = c - m
            elif c - s > view - 1 - m:
                s = c - (view - 1 - m)
        return min(max(0, s), world - view)

    # ------------------------------------------------------------ composing
    def _texture(self, x0, y0, w, h) -> np.ndarray:
        key = (x0, y0, w, h)
        if key != self._tex_key:
            self._tex = P.texture_variants(x0, y0, w, h)
            self._tex_key = key
        return self._tex

    def compose_codes(self) -> np.ndarray:
        """The codes of every cell of the view (uint16, view height x view width)."""
        ox, oy, vw, vh = self.view_origin()
        pal = self.palette
        canvas = np.full((vh, vw), pal.outside_code, np.uint16)
        wd = self.world
        H, W = wd.height, wd.width
        x0, x1 = max(ox, 0), min(ox + vw, W)
        y0, y1 = max(oy, 0), min(oy + vh, H)
        if x1 > x0 and y1 > y0:
            canvas[y0 - oy : y1 - oy, x0 - ox : x1 - ox] = self.world_codes(
                x0, y0, x1, y1, self._texture(x0, y0, x1 - x0, y1 - y0))
        self._overlay(canvas, ox, oy)
        return canvas

    def world_codes(self, x0: int, y0: int, x1: int, y1: int, tex: np.ndarray | None = None,
                    cells_hook=None) -> np.ndarray:
        """Normal-layer codes of the world box [x0, x1) x [y0, y1) (inside the world), markers
        included.  ``tex``: its texture variants (computed when None); ``cells_hook(cells,
        x0, y0)`` may edit the copied cells (three padding rows on top) before they are drawn."""
        pal = self.palette
        wd = self.world
        ey0 = max(0, y0 - 3)
        with self.runner.lock:
            # the drawn layers of the box (plus three rows above, for the depth colours)
            cells = wd.cells[: P.DRAWN_LAYERS, ey0:y1, x0:x1].copy()
        if y0 - ey0 < 3:  # rows above the world hold nothing
            pad = np.zeros((cells.shape[0], 3 - (y0 - ey0), x1 - x0), np.uint8)
            cells = np.concatenate([pad, cells], axis=1)
        if cells_hook is not None:
            cells_hook(cells, x0, y0)
        if tex is None:
            tex = P.texture_variants(x0, y0, x1 - x0, y1 - y0)
        codes = P.cell_codes(pal, cells, tex)
        for pos, code in ((wd.start, pal.start_code), (wd.exit, pal.exit_code)):
            if pos is not None:
                px, py = pos
                # a marker shows over air or gas (not over liquid, fire, moss, solids)
                if x0 <= px < x1 and y0 <= py < y1 and pal.marker_ok[codes[py - y0, px - x0]]:
                    codes[py - y0, px - x0] = code
        return codes

    def _overlay(self, canvas: np.ndarray, ox: int, oy: int) -> None:
        pal = self.palette
        vh, vw = canvas.shape
        cx, cy = self.cursor_x - ox, self.cursor_y - oy
        if self.brush > 1 and self.mode != "look":
            r = self.brush - 1
            ya, yb = max(0, cy - r), min(vh, cy + r + 1)
            xa, xb = max(0, cx - r), min(vw, cx + r + 1)
            if ya < yb and xa < xb:
                yy, xx = np.ogrid[ya - cy : yb - cy, xa - cx : xb - cx]
                mask = (yy * yy + xx * xx) <= r * r + r  # same shape as Sandbox.brush_box
                block = canvas[ya:yb, xa:xb]
                block[mask] = block[mask] + pal.n * P.LAYER_BRUSH
        if 0 <= cx < vw and 0 <= cy < vh:
            layer = {"look": P.LAYER_LOOK, "pour": P.LAYER_POUR}.get(self.mode, P.LAYER_CURSOR)
            canvas[cy, cx] = canvas[cy, cx] % pal.n + pal.n * layer

    def _build_rows(self, canvas: np.ndarray, rows) -> None:
        pal = self.palette
        vh, vw = canvas.shape
        styles = pal.styles
        sub = canvas[rows]
        sid = pal.style_id[sub]
        text = pal.cps[sub].astype("<u4").tobytes().decode("utf-32-le")
        change = sid[:, 1:] != sid[:, :-1]
        strips = self._strips
        for i, r in enumerate(rows):
            line = text[i * vw : (i + 1) * vw]
            srow = sid[i]
            bounds = (np.flatnonzero(change[i]) + 1).tolist()
            segs = []
            a = 0
            for b in bounds:
                segs.append(Segment(line[a:b], styles[srow[a]]))
                a = b
            segs.append(Segment(line[a:], styles[srow[a]]))
            strips[r] = Strip(segs, vw)

    def sync(self, full: bool = False, refresh: bool = True, defer_far: bool = False) -> int:
        """Bring the strips up to date with the world; returns the number of rows redrawn.

        ``defer_far``: far rows only on their turn (module doc); an action's frame never defers.
        """
        ox, oy, vw, vh = self.view_origin()
        if vw <= 0 or vh <= 0:
            return 0
        canvas = self.compose_codes()
        key = (ox, oy, vw, vh, self.glyphs)
        self.frames += 1
        self.last_sync = time.perf_counter()  # for the frame-rate benchmark
        if full or key != self._key or self._codes is None:
            self._strips = [None] * vh
            self._build_rows(canvas, list(range(vh)))
            self._codes, self._key = canvas, key
            self.rows_redrawn = vh
            self.rows_deferred = 0
            if refresh:
                self.refresh()
            return vh
        diff = canvas != self._codes
        rows = np.flatnonzero(diff.any(axis=1))
        self.rows_deferred = 0
        if defer_far and len(rows) and self.far_every > 1:
            due = far_rows_due(rows, self.cursor_y - oy, self.frames, self.far_every)
            self.rows_deferred = int(len(rows) - due.sum())
            rows = rows[due]
        self.rows_redrawn = len(rows)
        if len(rows) == 0:
            return 0
        rlist = rows.tolist()
        # what is drawn now; deferred rows keep their old codes, so they stay "changed"
        self._codes[rows] = canvas[rows]
        self._build_rows(canvas, rlist)
        if refresh:
            self.refresh(*[Region(a, r, b - a, 1) for r in rlist for a, b in row_spans(diff[r])])
        return len(rows)

    def render_lines(self, crop: Region) -> list[Strip]:
        # One staleness check per render (not per line: reading size/scroll is not free).
        ox, oy, vw, vh = self.view_origin()
        if (ox, oy, vw, vh, self.glyphs) != self._key:
            self.sync(full=True, refresh=False)  # the view moved or resized since the last sync
        self._blank = Strip.blank(max(0, vw), self._outside_style)
        return super().render_lines(crop)

    def render_line(self, y: int) -> Strip:
        strips = self._strips
        if 0 <= y < len(strips) and strips[y] is not None:
            return strips[y]
        return self._blank

    def on_resize(self, event: events.Resize) -> None:
        self.follow_cursor()
        self._key = None

    # ------------------------------------------------------------ mouse
    def _pointer(self, event: events.MouseEvent, kind: str) -> None:
        x, y = self.to_world(event.x, event.y)
        if 0 <= x < self.world.width and 0 <= y < self.world.height:
            self.post_message(self.Pointer(x, y, event.button, kind))

    def on_mouse_down(self, event: events.MouseDown) -> None:
        self._dragging = True
        self.capture_mouse()
        self._pointer(event, "down")

    def on_mouse_move(self, event: events.MouseMove) -> None:
        if self._dragging and event.button:
            self._pointer(event, "drag")

    def on_mouse_up(self, event: events.MouseUp) -> None:
        if self._dragging:
            self._dragging = False
            self.capture_mouse(False)
            self.post_message(self.Pointer(-1, -1, event.button, "up"))
