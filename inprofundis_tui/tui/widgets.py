"""Small widgets around the map: status bar, side panel (position, minimap, tool, look, legend),
and the "terminal too small" notice.

Each one only calls ``update`` when its text really changed: an unchanged panel costs no bytes.
"""

from __future__ import annotations

import numpy as np
from rich.style import Style
from rich.text import Text
from textual.widgets import Static

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import (
    FLAG_DIR_RIGHT,
    FLAG_HAS_DIR,
    GAS_LAYERS,
    LAYERS,
    LIQUID_LAYERS,
)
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

    _lines: int = -1

    def show(self, content) -> None:
        key = content.plain + repr(content.spans) if isinstance(content, Text) else content
        if key != self._last:
            self._last = key
            # A fixed widget still needs a layout pass when its number of lines changes.
            lines = str(key).count("\n")
            self.update(content, layout=not self._fixed or lines != self._lines)
            self._lines = lines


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
    liquid = world.cells[np.ix_(LIQUID_LAYERS, ys, xs)].any(axis=0)
    solid = M.SOLID[mat].reshape(height, sub, width, sub).sum(axis=(1, 3))
    wet = liquid.reshape(height, sub, width, sub).sum(axis=(1, 3))
    ox, oy, vw, vh = view
    cx = min(width - 1, cursor[0] * width // W)
    cy = min(height - 1, cursor[1] * height // H)
    bx0, bx1 = max(0, ox) * width // W, min(W, ox + vw) * width // W
    by0, by1 = max(0, oy) * height // H, min(H, oy + vh) * height // H
    # (the map's rock glyph; '~' is no map glyph in unicode, so it reads as "liquid here")
    g_rock, g_water = ("▓", "~") if glyphs == "unicode" else ("#", "~")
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


#: Names of the known flag bits (core.world FLAG_*); other set bits are shown as numbers.
_FLAG_NAMES = {int(FLAG_HAS_DIR): "has-dir", int(FLAG_DIR_RIGHT): "dir-right"}


def look_text(world, x: int, y: int) -> str:
    """What is in cell (x, y): every layer of ``core.world.LAYERS`` that says something (the
    material always, each fluid's units, flags and timer when set), then the markers."""
    if not (0 <= x < world.width and 0 <= y < world.height):
        return "outside the world"
    cell = world.cells[:, y, x]
    lines = [f"x {x}  y {y}"]
    for layer, v in zip(LAYERS, cell.tolist()):
        if layer.name == "mat":
            row = M.MATERIALS[v] if v < M.NCELL else None
            if row is None:
                lines.append(f"material id {v} (unknown)")
            else:
                lines.append(f"{row['name']}{' (solid)' if row['solid'] else ''}")
        elif layer.fluid >= 0:
            if v:
                lines.append(f"{layer.name} {v}/{M.CAPACITY}")
        elif v:
            if layer.name == "flags":
                bits = [_FLAG_NAMES.get(1 << b, str(1 << b)) for b in range(8) if v >> b & 1]
                lines.append(f"flags 0b{v:08b}")
                lines.append(" " + " ".join(bits))
                if v & FLAG_HAS_DIR:
                    lines.append(" flow " + ("right" if v & FLAG_DIR_RIGHT else "left"))
            else:
                lines.append(f"{layer.name} {v}")
    liquids = sum(int(cell[i]) for i in LIQUID_LAYERS)
    gases = sum(int(cell[i]) for i in GAS_LAYERS)
    if liquids or gases:
        lines.append(f"liquid {liquids}/{M.CAPACITY}  gas {gases}/{M.CAPACITY}")
    elif not M.MATERIALS["solid"][min(int(cell[0]), M.NCELL - 1)]:
        lines.append("no fluid")
    if world.start == (x, y):
        lines.append("player start @")
    if world.exit == (x, y):
        lines.append("exit >")
    return "\n".join(lines)


def ledger_text(units, ledger, reactions) -> str:
    """The fluid ledger: for each fluid present (or ever booked), its units now and start,
    then (when not zero) what the sandbox added/removed and what reactions created/destroyed.

    ``units``, ``ledger.*`` are per fluid id; ``reactions`` is ``Simulator.ledger``."""
    lines = []
    expected = ledger.expected(reactions)
    for f, name in enumerate(M.FLUID_NAMES):
        made, used = (0, 0) if reactions is None else (int(reactions[f, 0]), int(reactions[f, 1]))
        add, rem, start = int(ledger.added[f]), int(ledger.removed[f]), int(ledger.initial[f])
        now = int(units[f])
        if not (now or start or add or rem or made or used):
            continue
        bad = "" if now == int(expected[f]) else " MISMATCH"
        lines.append(f"{name} {now}  start {start}{bad}")
        if add or rem:
            lines.append(f" sandbox +{add} -{rem}")
        if made or used:
            lines.append(f" reactions +{made} -{used}")
    return "\n".join(lines) if lines else "no fluid"


def legend_text(pal: P.Palette, game: bool = False) -> Text:
    """Glyph legend generated from the palette and the tables (every material and fluid, so
    it always matches the glyph set).  ``game``: the game's legend (its treasure, and no start
    marker: the explorer's ``@`` is the player)."""
    t = Text()

    def add(code: int, label: str) -> None:
        t.append(pal.glyph_of(code), pal.style_of(code))
        t.append(f" {label}\n")

    for m in M.CELL_MATERIALS:
        if m == M.AIR:
            continue
        add(int(pal.base_code[m]), str(M.MATERIALS["name"][m]))
    for k, f in enumerate(M.LIQUIDS):
        name = M.FLUID_NAMES[f]
        levels = (1, 4, 8) if f == M.WATER else (1, 8)
        for level in levels:
            add(int(pal.liquid_code[k, level - 1, 0]), f"{name} {level}/{M.CAPACITY}")
        if f == M.WATER:
            add(int(pal.liquid_code[k, M.CAPACITY - 1, P.DEPTH_BUCKETS - 1]), "deep water")
    for k, f in enumerate(M.GASES):
        add(int(pal.gas_code[k, M.CAPACITY - 1]), M.FLUID_NAMES[f])
    if game:
        from inprofundis_tui.tui.gamemap import TREASURE_COLOR, TREASURE_GLYPH

        t.append(TREASURE_GLYPH, Style(color=TREASURE_COLOR, bold=True))
        t.append(" treasure\n")
    else:
        add(pal.start_code, "start")
    add(pal.exit_code, "exit")
    t.rstrip()
    return t
