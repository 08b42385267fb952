"""Small widgets around the map: status bar, side panel (position, minimap, tool, look, legend),
and the "terminal too small" notice.

Each one only calls ``update`` when its text really changed: an unchanged panel costs no bytes.
"""

from __future__ import annotations

import numpy as np
from rich.text import Text
from textual.widgets import Static

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import FLAG_DIR_RIGHT, FLAG_HAS_DIR
from inprofundis_tui.tui import palette as P


class Quiet(Static):
    """A Static that ignores updates with the same content.

    ``fixed=True`` (the status bar, panel parts with a fixed height in the stylesheet) repaints
    without a layout pass: a layout of the whole screen cost ~10 ms in the frame benchmark.
    """

    _last: object = None

    def __init__(self, *args, fixed: bool = False, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._fixed = fixed

    def show(self, content) -> None:
        key = content.plain + repr(content.spans) if isinstance(content, Text) else content
        if key != self._last:
            self._last = key
            self.update(content, layout=not self._fixed)


class StatusBar(Quiet):
    pass


class TooSmall(Static):
    pass


def minimap_text(world, view: tuple[int, int, int, int], cursor: tuple[int, int], width: int,
                 height: int, glyphs: str) -> Text:
    """The whole world in ``width`` x ``height`` characters, the view's rectangle highlighted.

    Samples a fixed grid of cells (4 x 4 per character) instead of reducing the whole world, so
    the cost does not grow with the world's size.
    """
    H, W = world.height, world.width
    width = max(1, min(width, W))
    height = max(1, min(height, H))
    sub = 4
    ys = np.minimum((np.arange(height * sub) * H) // (height * sub), H - 1)
    xs = np.minimum((np.arange(width * sub) * W) // (width * sub), W - 1)
    mat = world.mat[np.ix_(ys, xs)]
    water = world.water[np.ix_(ys, xs)]
    solid = M.SOLID[mat].reshape(height, sub, width, sub).sum(axis=(1, 3))
    wet = (water > 0).reshape(height, sub, width, sub).sum(axis=(1, 3))
    ox, oy, vw, vh = view
    cx = min(width - 1, cursor[0] * width // W)
    cy = min(height - 1, cursor[1] * height // H)
    bx0, bx1 = max(0, ox) * width // W, min(W, ox + vw) * width // W
    by0, by1 = max(0, oy) * height // H, min(H, oy + vh) * height // H
    g_rock, g_water = ("▓", "≈") if glyphs == "unicode" else ("#", "~")
    text = Text()
    for r in range(height):
        for c in range(width):
            if (c, r) == (cx, cy):
                ch, style = "+", "bold #000000 on #ffd700"
            elif wet[r, c] * 4 >= sub * sub - solid[r, c] and wet[r, c] > 0:
                ch, style = g_water, P.WATER_DEPTH_COLORS[1]
            elif solid[r, c] * 2 >= sub * sub:
                ch, style = g_rock, "#8a7f74"
            else:
                ch, style = " ", ""
            inside = bx0 <= c <= max(bx0, bx1 - 1) and by0 <= r <= max(by0, by1 - 1)
            if inside:
                style = (style + " on #2a2f45").strip()
            text.append(ch, style or None)
        if r < height - 1:
            text.append("\n")
    return text


def look_text(world, x: int, y: int) -> str:
    """What is in cell (x, y): material, water level, flags, markers."""
    if not (0 <= x < world.width and 0 <= y < world.height):
        return "outside the world"
    m = int(world.mat[y, x])
    row = M.MATERIALS[m]
    v = int(world.water[y, x])
    f = int(world.flags[y, x])
    lines = [f"x {x}  y {y}", f"{row['name']}{' (solid)' if row['solid'] else ''}"]
    if v:
        lines.append(f"water {v}/{M.CAPACITY}")
    elif not row["solid"]:
        lines.append("no water")
    if f & FLAG_HAS_DIR:
        lines.append("flow " + ("right" if f & FLAG_DIR_RIGHT else "left"))
    else:
        lines.append("flow: none")
    lines.append(f"flags 0b{f:08b}")
    if world.start == (x, y):
        lines.append("player start @")
    if world.exit == (x, y):
        lines.append("exit >")
    return "\n".join(lines)


def legend_text(pal: P.Palette) -> Text:
    """Glyph legend generated from the palette (so it always matches the glyph set)."""
    t = Text()
    styles = pal.styles

    def add(code: int, label: str) -> None:
        t.append(pal.glyph_of(code), styles[int(pal.style_id[code])])
        t.append(f" {label}\n")

    for m in M.CELL_MATERIALS:
        if m == M.AIR:
            continue
        add(int(pal.base_code[m]), str(M.MATERIALS["name"][m]))
    for level in (1, 4, 8):
        add(pal.water0 + (level - 1) * P.DEPTH_BUCKETS, f"water {level}/8")
    add(pal.water0 + 7 * P.DEPTH_BUCKETS + 3, "deep water")
    add(pal.start_code, "start")
    add(pal.exit_code, "exit")
    t.rstrip()
    return t
