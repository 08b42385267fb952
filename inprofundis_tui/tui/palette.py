"""What each cell looks like: glyph sets, a prebuilt palette of styles, and cell codes.

Every visible cell is reduced to one small integer, its *code*, by vectorised numpy over the
whole view (no per-cell Python).  A code indexes three prebuilt tables:

- ``cps[code]``       the glyph's code point (the row's text is one ``bytes.decode``),
- ``style_id[code]``  which of the few distinct styles it uses (runs merge on equal ids),
- ``styles[sid]``     the rich ``Style`` itself, built once.

What a cell shows (``cell_codes``), first match wins:

1. a solid material (rock, dirt, sand, boulder, wood, the player): its glyph;
2. fire: its glyph, bold (a burning cell is the brightest thing on screen);
3. liquid: the *dominant* liquid's glyph family (most units; ties go to the lower fluid id),
   the glyph's shape giving the cell's liquid level (all liquids of the cell together);
4. moss: its glyph;
5. gas: the dominant gas's glyph, a light overlay on the air (no background of its own);
6. air.

NO_COLOR: every material and fluid is told apart by glyph alone (``glyph_families`` lists the
glyphs of each; tests check they are pairwise disjoint in both glyph sets).  Water keeps its
eight levels ``▁▂▃▄▅▆▇█``, so rock gives up the full block: rock is ``▓`` (textured with ``▚``),
dirt ``▒`` (textured with ``▞``), sand ``░``.  Oil and lava show two heights: a thin wave up to
half full, the full wave above.  The material and fluid tables (``core.materials``) give each
one's glyph, ascii glyph and colours; the level shapes, textures and water depth colours are
UI-side, here.

Design choices (each one is about bytes per frame over SSH, where a style change costs ~20
bytes of SGR in 256 colours and a character costs 1-3):
- rock and dirt get their texture from the *glyph*, never from colour: one style per material,
  so a rock wall is one segment however textured it looks;
- water colour depends only on the depth bucket (0..3 liquid cells above), not on the level:
  the level is carried by the glyph, so a pool's row is one run of one style; every other
  fluid has exactly one style;
- overlays (cursor, brush footprint) are extra *layers* of codes, ``layer * N + code``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from rich.style import Style

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import GAS_LAYERS, LAYER_INDEX, LIQUID_LAYERS

GLYPH_SETS = ("unicode", "ascii")

#: Background of open air and of the area outside a small world.
MAP_BG = "#0c0d14"
OUTSIDE_BG = "#05060a"

#: Glyph per liquid level 1..8, by liquid name and glyph set.  Water shows all eight levels
#: (ascii: the level-file characters themselves); oil and lava two heights (1..4, 5..8) whose
#: full form is the table's glyph.  No glyph here is used by anything else (NO_COLOR).
LIQUID_GLYPHS = {
    "water": {"unicode": "▁▂▃▄▅▆▇█", "ascii": "1234567~"},
    "oil": {"unicode": "∼∼∼∼≈≈≈≈", "ascii": "ooooOOOO"},
    "lava": {"unicode": "∽∽∽∽≋≋≋≋", "ascii": "____LLLL"},
}
WATER_GLYPHS = LIQUID_GLYPHS["water"]
#: Water foreground per depth bucket (0 = surface ... 3 = three or more liquid cells above).
WATER_DEPTH_COLORS = ("#6fb8ff", "#3f7fff", "#2d5fd0", "#1f3f9a")
DEPTH_BUCKETS = len(WATER_DEPTH_COLORS)

#: Texture: glyph per variant for cell materials (variants come from a hash of x, y).
#: Variant 3 is the rare one; only the glyph changes, never the style (see module doc).
#: Materials not listed show the table's glyph in every variant.
TEXTURE = {
    "rock": {"unicode": "▓▓▓▚", "ascii": "####"},
    "dirt": {"unicode": "▒▒▒▞", "ascii": "%%%%"},
}
VARIANTS = 4
#: Materials drawn bold (fire: the brightest thing on screen; the explorer).
BOLD = ("fire", "player")

START_GLYPH, EXIT_GLYPH = "@", ">"
START_COLOR, EXIT_COLOR = "#ffd75f", "#87ff5f"

#: Overlay layers.
LAYER_NORMAL, LAYER_BRUSH, LAYER_CURSOR, LAYER_LOOK, LAYER_POUR = range(5)
LAYERS = 5
_CURSOR_COLORS = {LAYER_CURSOR: "#ffd700", LAYER_LOOK: "#ff79ff", LAYER_POUR: "#5fd7ff"}
_BRUSH_FG, _BRUSH_BG = "#e8e070", "#3c3a16"

BLOCK_RANGE = (0x2580, 0x259F)

_MAT_LAYER = LAYER_INDEX["mat"]
_WATER_LAYER = LAYER_INDEX["water"]
#: Layers ``cell_codes`` reads are a prefix of the world's layers: copy only these per frame.
DRAWN_LAYERS = 1 + max(_MAT_LAYER, *LIQUID_LAYERS, *GAS_LAYERS)
_OTHER_LIQ_LIST = [i for i in LIQUID_LAYERS if i != _WATER_LAYER]
_GAS_LIST = list(GAS_LAYERS)
#: Per cell material: does a liquid in it show (open, not burning), does a gas (air only).
_SHOWS_LIQUID = ~M.MATERIALS["solid"].astype(bool) & (np.arange(M.NCELL) != M.FIRE)
_SHOWS_GAS = np.arange(M.NCELL) == M.AIR
_GAS_KINDS = tuple(f"fluid:{M.FLUID_NAMES[g]}" for g in M.GASES)


@dataclass(frozen=True)
class Palette:
    """Prebuilt tables for one glyph set (see module doc)."""

    glyphs: str
    n: int  # codes per layer
    cps: np.ndarray  # uint32 [LAYERS * n]
    style_id: np.ndarray  # int16 [LAYERS * n]
    styles: tuple  # rich Styles by style id
    base_code: np.ndarray  # uint16 [materials]: first code of each cell material
    #: uint16 [liquids, 8, DEPTH_BUCKETS]: code of liquid k (index into M.LIQUIDS) at level
    #: 1..8 and depth bucket d.
    liquid_code: np.ndarray
    #: uint16 [gases, 8]: code of gas k (index into M.GASES) at 1..8 units.
    gas_code: np.ndarray
    water0: int  # code of water level 1, depth 0
    start_code: int
    exit_code: int
    outside_code: int
    #: per normal code: "material:NAME", "fluid:NAME" or a marker name (what it depicts).
    kinds: tuple
    #: bool [n]: codes a start/exit marker is drawn over (air and gas cells)
    marker_ok: np.ndarray

    def glyph_of(self, code: int) -> str:
        return chr(int(self.cps[code]))

    def style_of(self, code: int) -> Style:
        return self.styles[int(self.style_id[code])]

    def glyph_families(self) -> dict[str, set[str]]:
        """Every glyph the normal layer can show, grouped by what it depicts."""
        out: dict[str, set[str]] = {}
        for code, kind in enumerate(self.kinds):
            out.setdefault(kind, set()).add(self.glyph_of(code))
        return out


def build_palette(glyphs: str = "unicode") -> Palette:
    if glyphs not in GLYPH_SETS:
        raise ValueError(f"unknown glyph set {glyphs!r}")
    chars: list[str] = []  # per normal code
    looks: list[tuple] = []  # per normal code: (fg, bg, bold) of its style
    cursor_chars: list[str] = []  # per normal code: what the cursor and brush layers show
    kinds: list[str] = []

    def add(ch: str, look: tuple, cursor: str, kind: str) -> int:
        chars.append(ch)
        looks.append(look)
        cursor_chars.append(cursor)
        kinds.append(kind)
        return len(chars) - 1

    base_code = np.zeros(M.NCELL, np.uint16)
    for m in M.CELL_MATERIALS:
        row = M.MATERIALS[m]
        name = str(row["name"])
        tex = TEXTURE.get(name, {}).get(glyphs)
        plain = str(row["glyph"] if glyphs == "unicode" else row["ascii"]) or " "
        variants = tex if tex else plain * VARIANTS
        fg = str(row["color"]) or None
        bg = str(row["bgcolor"]) or MAP_BG
        if m == M.AIR:
            fg, bg = None, MAP_BG
        # The cursor shows the cell's level-file character (the player has none: its glyph).
        cursor = str(row["char"]) or plain
        base_code[m] = len(chars)
        for v in range(VARIANTS):
            add(variants[v], (fg, bg, name in BOLD), cursor, f"material:{name}")

    liquid_code = np.zeros((len(M.LIQUIDS), M.CAPACITY, DEPTH_BUCKETS), np.uint16)
    for k, f in enumerate(M.LIQUIDS):
        row = M.FLUIDS[f]
        name = str(row["name"])
        shapes = LIQUID_GLYPHS[name][glyphs]
        for level in range(1, M.CAPACITY + 1):
            if f == M.WATER:
                cursor = str(level) if level < M.CAPACITY else "~"
            else:
                full = str(row["char"])
                cursor = full if level == M.CAPACITY and full else shapes[level - 1]
            for depth in range(DEPTH_BUCKETS):
                # Water's colour darkens with depth; a full cell is drawn with a full block, its
                # background never shows, so it shares the partial cells' style.  Other liquids
                # have one style (their table colours).
                if f == M.WATER:
                    look = (WATER_DEPTH_COLORS[depth], MAP_BG, False)
                else:
                    look = (str(row["color"]), MAP_BG, False)
                liquid_code[k, level - 1, depth] = add(shapes[level - 1], look, cursor,
                                                       f"fluid:{name}")
    gas_code = np.zeros((len(M.GASES), M.CAPACITY), np.uint16)
    for k, f in enumerate(M.GASES):
        row = M.FLUIDS[f]
        name = str(row["name"])
        g = str(row["glyph"] if glyphs == "unicode" else row["ascii"])
        for units in range(1, M.CAPACITY + 1):
            cursor = str(row["char"]) if units == M.CAPACITY and row["char"] else g
            gas_code[k, units - 1] = add(g, (str(row["color"]), MAP_BG, False), cursor,
                                         f"fluid:{name}")
    start_code = add(START_GLYPH, (START_COLOR, MAP_BG, True), START_GLYPH, "start")
    exit_code = add(EXIT_GLYPH, (EXIT_COLOR, MAP_BG, True), EXIT_GLYPH, "exit")
    outside_code = add(" ", (None, OUTSIDE_BG, False), " ", "outside")
    n = len(chars)

    # Build every layer's (char, look); then dedupe looks into style ids.
    all_chars: list[str] = []
    all_looks: list[tuple] = []
    for layer in range(LAYERS):
        for code in range(n):
            fg, bg, bold = looks[code]
            ch = chars[code]
            if layer == LAYER_BRUSH:
                # The brush footprint shows each cell's level-file character (rock '#', water
                # level digits) so what the brush will cover stays readable.
                ch = cursor_chars[code]
                look = (_BRUSH_FG, _BRUSH_BG, False, False)
            elif layer in _CURSOR_COLORS:
                # Cursor: the cell's level-file character, reversed, so it reads in every
                # colour mode (NO_COLOR strips colours but keeps reverse video).
                ch = cursor_chars[code]
                look = (_CURSOR_COLORS[layer], "#000000", True, True)
            else:
                look = (fg, bg, bold, False)
            all_chars.append(ch)
            all_looks.append(look)
    uniq: dict[tuple, int] = {}
    style_id = np.zeros(len(all_looks), np.int16)
    for i, look in enumerate(all_looks):
        style_id[i] = uniq.setdefault(look, len(uniq))
    styles = [None] * len(uniq)
    for (fg, bg, bold, rev), sid in uniq.items():
        styles[sid] = Style(color=fg, bgcolor=bg, bold=bold or None, reverse=rev or None)
    cps = np.array([ord(c) for c in all_chars], np.uint32)
    if glyphs == "ascii":
        assert all(c < 128 for c in cps.tolist()), "ascii glyph set holds a non-ascii glyph"
    return Palette(
        glyphs=glyphs,
        n=n,
        cps=cps,
        style_id=style_id,
        styles=tuple(styles),
        base_code=base_code,
        liquid_code=liquid_code,
        gas_code=gas_code,
        water0=int(liquid_code[0, 0, 0]),
        start_code=start_code,
        exit_code=exit_code,
        outside_code=outside_code,
        kinds=tuple(kinds),
        marker_ok=np.array([k in ("material:air",) or k in _GAS_KINDS for k in kinds], bool),
    )


def texture_variants(x0: int, y0: int, w: int, h: int) -> np.ndarray:
    """Deterministic per-cell texture variant 0..3 for the world cells [y0:y0+h, x0:x0+w].

    A pure function of (x, y): the same cell always looks the same, whatever the view.
    Variant 3 (the rare glyph) is one cell in eight.
    """
    xs = np.arange(x0, x0 + w, dtype=np.uint32)[None, :]
    ys = np.arange(y0, y0 + h, dtype=np.uint32)[:, None]
    with np.errstate(over="ignore"):
        v = xs * np.uint32(0x9E3779B1) + ys * np.uint32(0x85EBCA77)
        v ^= v >> np.uint32(16)
        v *= np.uint32(0x7FEB352D)
        v ^= v >> np.uint32(15)
        v *= np.uint32(0x846CA68B)
        v ^= v >> np.uint32(16)
    r = (v >> np.uint32(24)) & np.uint32(7)
    return np.where(r == 7, 3, r % 3).astype(np.uint16)


def water_depth(wet_ext: np.ndarray) -> np.ndarray:
    """Depth bucket 0..3 of each cell: how many cells directly above hold liquid (capped).

    ``wet_ext`` is bool (h + 3, w): the view's rows plus the three rows above it.
    """
    a1 = wet_ext[2:-1]
    a2 = wet_ext[1:-2] & a1
    a3 = wet_ext[:-3] & a2
    return a1.astype(np.uint16) + a2 + a3


def cell_codes(pal: Palette, cells_ext: np.ndarray, tex: np.ndarray) -> np.ndarray:
    """Normal-layer codes (uint16, h x w) for a block of world cells (see the module doc).

    ``cells_ext`` holds the block's layers (at least the first ``DRAWN_LAYERS``: the material
    and every fluid), shape (layers, h + 3, w): three extra rows on top (the rows above the
    block, zeros above the world) give the water depth colours.  Whole-array numpy only; the
    steps for oil, lava and gas are skipped when none is in view (water-only worlds cost what
    they did before there were other fluids).
    """
    mat = cells_ext[_MAT_LAYER, 3:]
    codes = pal.base_code[mat] + tex
    water_ext = cells_ext[_WATER_LAYER]
    others = [i for i in _OTHER_LIQ_LIST if cells_ext[i].any()]  # views: no copies
    if others:
        level_ext = water_ext.astype(np.uint16)
        for i in others:
            level_ext += cells_ext[i]
        base = _dominant_liquid_base(pal, cells_ext[:, 3:])
    else:
        level_ext = water_ext
        base = pal.water0
    level = level_ext[3:]
    if level.any():
        wet_ext = level_ext > 0
        depth = water_depth(wet_ext)
        if others:  # a bad world could hold more than CAPACITY in all: never index past it
            level = np.minimum(level, M.CAPACITY)
        # each liquid's codes are one block, level-major (level 1..8) then depth bucket
        lcode = base + (level.astype(np.uint16) - 1) * DEPTH_BUCKETS + depth
        codes = np.where(wet_ext[3:] & _SHOWS_LIQUID[mat], lcode, codes)
    gas_here = [i for i in _GAS_LIST if cells_ext[i, 3:].any()]
    if gas_here:
        gsum = cells_ext[gas_here[0], 3:].astype(np.uint16)
        for i in gas_here[1:]:
            gsum += cells_ext[i, 3:]
        gbase = _dominant_gas_base(pal, cells_ext[:, 3:]) if len(gas_here) > 1 else int(
            pal.gas_code[_GAS_LIST.index(gas_here[0]), 0])
        gcode = gbase + np.minimum(gsum, M.CAPACITY) - 1
        codes = np.where((gsum > 0) & (level == 0) & _SHOWS_GAS[mat], gcode, codes)
    return codes.astype(np.uint16, copy=False)


def _dominant(cells: np.ndarray, layers: list[int], bases: np.ndarray) -> np.ndarray:
    """First code of the dominant fluid of ``layers`` in each cell (most units; a tie goes to
    the lower fluid id), by pairwise comparisons (cheaper than argmax over a stacked copy)."""
    best = cells[layers[0]]
    out = np.full(best.shape, bases[0], np.uint16)
    for k in range(1, len(layers)):
        a = cells[layers[k]]
        more = a > best
        out[more] = bases[k]
        best = np.where(more, a, best)
    return out


def _dominant_liquid_base(pal: Palette, cells: np.ndarray) -> np.ndarray:
    return _dominant(cells, list(LIQUID_LAYERS), pal.liquid_code[:, 0, 0])


def _dominant_gas_base(pal: Palette, cells: np.ndarray) -> np.ndarray:
    return _dominant(cells, list(GAS_LAYERS), pal.gas_code[:, 0])


def contains_block_elements(text: str) -> bool:
    """True if ``text`` holds a character from U+2580..U+259F (block elements)."""
    lo, hi = BLOCK_RANGE
    return any(lo <= ord(c) <= hi for c in text)
