"""The game's map: the sandbox map widget plus treasure, limited sight and remembered cells.

Codes past the palette's layers (see ``tui.palette``): one for treasure (``$``), then a dimmed
copy of every normal code for cells seen before but not in sight now (what was seen then, as a
roguelike remembers it).  Cells never seen are drawn as the outside.  The examine cursor is the
palette's look layer.
"""

from __future__ import annotations

import dataclasses
import threading

import numpy as np
from rich.style import Style

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import LAYER_INDEX
from inprofundis_tui.tui import palette as P
from inprofundis_tui.tui.cosmetics import Cosmetics
from inprofundis_tui.tui.mapview import MapView

TREASURE_GLYPH = "$"
TREASURE_COLOR = "#ffd700"
REMEMBERED_COLOR = "#4a4f63"


class GameHost:
    """What the map widget reads: the world and a lock (the game has no clock thread)."""

    def __init__(self, world) -> None:
        self.world = world
        self.lock = threading.RLock()


def extend_palette(pal: P.Palette) -> tuple[P.Palette, int, int]:
    """(palette with the game's codes, treasure code, first remembered code)."""
    base = P.LAYERS * pal.n
    styles = list(pal.styles)
    tre_sid = len(styles)
    styles.append(Style(color=TREASURE_COLOR, bgcolor=P.MAP_BG, bold=True))
    dim_sid = len(styles)
    styles.append(Style(color=REMEMBERED_COLOR, bgcolor=P.MAP_BG, dim=True))
    treasure = base
    dim0 = base + 1
    cps = np.concatenate([pal.cps[:base], [ord(TREASURE_GLYPH)], pal.cps[: pal.n],
                          [ord(TREASURE_GLYPH)]]).astype(np.uint32)
    sid = np.concatenate([pal.style_id[:base], [tre_sid], np.full(pal.n + 1, dim_sid)]).astype(np.int16)
    ext = dataclasses.replace(pal, cps=cps, style_id=sid, styles=tuple(styles))
    return ext, treasure, dim0


class GameMap(MapView):
    def __init__(self, host: GameHost, glyphs: str = "unicode", **kwargs) -> None:
        self.in_sight = None  # bool (H, W): cells in sight (None: everything)
        self.treasure: dict = {}
        self._memory = None
        self._remembered = None  # the in_sight array last remembered
        #: Cosmetic effects (``tui/cosmetics.py``): drawn after everything else, from their
        #: own hash stream; ``phase`` is the animation step the screen's timer advances.
        self.cosmetics_on = False
        self.cosmetic_seed = 0
        self.phase = 0
        self._box_of = None  # the in_sight array _box was computed from
        self.when_sized = None  # called once, on the first Resize that gives the map a size
        self._box = None
        super().__init__(host, glyphs, **kwargs)
        self.mode = "play"  # "play" | "look" (examine cursor)

    def set_glyphs(self, glyphs: str, refresh: bool = True) -> None:
        super().set_glyphs(glyphs, refresh=False)
        ext, self.treasure_code, self.dim0 = extend_palette(self.palette)
        self.cosmetics = Cosmetics(ext, self.treasure_code, glyphs)
        c = self.cosmetics
        self.palette = dataclasses.replace(ext, cps=c.cps, style_id=c.style_id, styles=c.styles)
        if refresh:
            self.refresh()

    def on_resize(self, event) -> None:
        super().on_resize(event)
        if self.when_sized is not None and self.size.width > 0 and self.size.height > 0:
            callback, self.when_sized = self.when_sized, None
            callback()

    def set_world(self, world) -> None:
        """A new depth: a new world, nothing of it remembered."""
        from textual.geometry import Size

        self.runner.world = world
        self.world = world
        self._memory = None
        self._remembered = None
        self.virtual_size = Size(world.width, world.height)
        self._key = None

    def follow_player(self, x: int, y: int) -> None:
        """Keep the player in the middle half of the view (re-centre when it leaves it)."""
        self.cursor_x, self.cursor_y = x, y
        vw, vh = self.size
        if vw <= 0 or vh <= 0:
            return
        sx, sy = int(round(self.scroll_offset.x)), int(round(self.scroll_offset.y))
        nx, ny = sx, sy
        if not (sx + vw // 4 <= x < sx + vw - vw // 4):
            nx = x - vw // 2
        if not (sy + vh // 4 <= y < sy + vh - vh // 4):
            ny = y - vh // 2
        nx = min(max(0, nx), max(0, self.world.width - vw))
        ny = min(max(0, ny), max(0, self.world.height - vh))
        if (nx, ny) != (sx, sy):
            self.scroll_to(nx, ny, animate=False, force=True)

    def _overlay(self, canvas, ox, oy) -> None:
        pass  # the examine cursor is drawn after sight (compose_codes)

    def compose_codes(self) -> np.ndarray:
        canvas = super().compose_codes()
        pal = self.palette
        ox, oy, vw, vh = self.view_origin()
        wd = self.world
        x0, x1 = max(ox, 0), min(ox + vw, wd.width)
        y0, y1 = max(oy, 0), min(oy + vh, wd.height)
        if x1 > x0 and y1 > y0:
            block = canvas[y0 - oy : y1 - oy, x0 - ox : x1 - ox]
            mat = wd.mat[y0:y1, x0:x1]
            for (tx, ty) in self.treasure:
                if x0 <= tx < x1 and y0 <= ty < y1 and not M.SOLID[mat[ty - y0, tx - x0]]:
                    block[ty - y0, tx - x0] = self.treasure_code
            if self.in_sight is not None:
                if self._remembered is not self.in_sight:
                    self.remember(self.in_sight)
                mem = self._memory[y0:y1, x0:x1]
                hidden = ~self.in_sight[y0:y1, x0:x1]
                m = mem[hidden]
                dim = np.where(m == self.treasure_code, self.dim0 + pal.n, self.dim0 + m)
                block[hidden] = np.where(m == pal.outside_code, pal.outside_code, dim)
        if self.mode == "look":
            cx, cy = self.cursor_x - ox, self.cursor_y - oy
            if 0 <= cx < vw and 0 <= cy < vh:
                c = int(canvas[cy, cx])
                normal = c if c < pal.n else (c - self.dim0 if c >= self.dim0 else pal.exit_code)
                canvas[cy, cx] = min(normal, pal.n - 1) + pal.n * P.LAYER_LOOK
        if self.cosmetics_on:  # last: only cells in sight can show an effect
            self.cosmetics.apply(canvas, ox, oy, wd, self.cosmetic_seed, self.phase,
                                 self._sight_box())
        return canvas

    def remember(self, seen: np.ndarray) -> None:
        """Remember the cells of ``seen`` (bool (H, W)) as they are now, the explorer left out
        (remembered as the open cell it stands in: it will not be there when the cell is
        drawn from memory).  The redraw remembers what is in sight; travel and explore call it
        after every step, so what they passed is remembered as it was when seen (the treasure
        taken on the way is gone, no ghost ``@`` stays behind)."""
        wd = self.world
        pal = self.palette
        if self._memory is None or self._memory.shape != wd.mat.shape:
            self._memory = np.full(wd.mat.shape, pal.outside_code, np.uint16)
        self._remembered = seen
        if seen.shape != wd.mat.shape:  # not this world's (a new depth): nothing to remember
            return
        rows = np.flatnonzero(seen.any(axis=1))
        if not len(rows):
            return
        cols = np.flatnonzero(seen.any(axis=0))
        x0, x1, y0, y1 = int(cols[0]), int(cols[-1]) + 1, int(rows[0]), int(rows[-1]) + 1

        def no_player(cells, bx, by):
            mat = cells[LAYER_INDEX["mat"], 3:]
            mat[mat == M.PLAYER] = M.AIR

        codes = self.world_codes(x0, y0, x1, y1, cells_hook=no_player)
        for (tx, ty) in self.treasure:
            if x0 <= tx < x1 and y0 <= ty < y1 and not M.SOLID[wd.mat[ty, tx]]:
                codes[ty - y0, tx - x0] = self.treasure_code
        vis = seen[y0:y1, x0:x1]
        self._memory[y0:y1, x0:x1][vis] = codes[vis]

    def _sight_box(self):
        """World (x0, y0, x1, y1) around the cells in sight (None: all in sight), computed once
        per ``in_sight`` array (a redraw's), not per animation frame."""
        seen = self.in_sight
        if seen is None:
            return None
        if self._box_of is not seen:
            rows = np.flatnonzero(seen.any(axis=1))
            cols = np.flatnonzero(seen.any(axis=0))
            self._box = ((int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1)
                         if len(rows) else (0, 0, 0, 0))
            self._box_of = seen
        return self._box
