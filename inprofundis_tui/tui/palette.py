"""What each cell looks like: glyph sets, a prebuilt palette of styles, and cell codes.

Every visible cell is reduced to one small integer, its *code*, by vectorised numpy over the
whole view (no per-cell Python).  A code indexes three prebuilt tables:

- ``cps[code]``       the glyph's code point (the row's text is one ``bytes.decode``),
- ``style_id[code]``  which of the few distinct styles it uses (runs merge on equal ids),
- ``styles[sid]``     the rich ``Style`` itself, built once.

Design choices (each one is about bytes per frame over SSH, where a style change costs ~20
bytes of SGR in 256 colours and a character costs 1-3):
- rock and dirt get their texture from the *glyph* (█/▓, ▒/░), never from colour: one style per
  material, so a rock wall is one segment however textured it looks;
- water colour depends only on the depth bucket (0..3 water cells above), not on the level:
  the level is carried by the glyph (▁▂▃▄▅▆▇█), so a pool's row is one run of one style;
- overlays (cursor, brush footprint) are extra *layers* of codes, ``layer * N + code``.

Material glyphs and colours come from the material table (``core.materials.MATERIALS``, its
``glyph``/``ascii``/``color``/``bgcolor`` columns).  The texture variants and the water depth
colours are UI-side, keyed by material id here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from rich.style import Style

from inprofundis_tui.core import materials as M

GLYPH_SETS = ("unicode", "ascii")

#: Background of open air and of the area outside a small world.
MAP_BG = "#0c0d14"
OUTSIDE_BG = "#05060a"

#: Water glyph per level 1..8.  The ascii set uses the level-file characters themselves.
WATER_GLYPHS = {"unicode": "▁▂▃▄▅▆▇█", "ascii": "1234567~"}
#: Water foreground per depth bucket (0 = surface ... 3 = three or more water cells above).
WATER_DEPTH_COLORS = ("#6fb8ff", "#3f7fff", "#2d5fd0", "#1f3f9a")
DEPTH_BUCKETS = len(WATER_DEPTH_COLORS)

#: Texture: glyph per variant for cell materials (variants come from a hash of x, y).
#: Variant 3 is the rare one; only the glyph changes, never the style (see module doc).
TEXTURE = {
    "rock": {"unicode": "███▓", "ascii": "####"},
    "dirt": {"unicode": "▒▒▒░", "ascii": "%%%%"},
}
VARIANTS = 4

START_GLYPH, EXIT_GLYPH = "@", ">"
START_COLOR, EXIT_COLOR = "#ffd75f", "#87ff5f"

#: Overlay layers.
LAYER_NORMAL, LAYER_BRUSH, LAYER_CURSOR, LAYER_LOOK, LAYER_POUR = range(5)
LAYERS = 5
_CURSOR_COLORS = {LAYER_CURSOR: "#ffd700", LAYER_LOOK: "#ff79ff", LAYER_POUR: "#5fd7ff"}
_BRUSH_FG, _BRUSH_BG = "#e8e070", "#3c3a16"

#: Legend lines for the side panel / help: (what, material id or key).
BLOCK_RANGE = (0x2580, 0x259F)


@dataclass(frozen=True)
class Palette:
    """Prebuilt tables for one glyph set (see module doc)."""

    glyphs: str
    n: int  # codes per layer
    cps: np.ndarray  # uint32 [LAYERS * n]
    style_id: np.ndarray  # int16 [LAYERS * n]
    styles: tuple  # rich Styles by style id
    base_code: np.ndarray  # uint16 [materials]: first code of each cell material
    water0: int  # code of water level 1, depth 0
    start_code: int
    exit_code: int
    outside_code: int

    def glyph_of(self, code: int) -> str:
        return chr(int(self.cps[code]))


def build_palette(glyphs: str = "unicode") -> Palette:
    if glyphs not in GLYPH_SETS:
        raise ValueError(f"unknown glyph set {glyphs!r}")
    chars: list[str] = []  # per normal code
    looks: list[tuple] = []  # per normal code: (fg, bg, bold) of its style
    solid_like: list[bool] = []  # whether the cursor layer should show the ascii char
    cursor_chars: list[str] = []

    base_code = np.zeros(len(M.MATERIALS), np.uint16)
    for m in M.CELL_MATERIALS:
        row = M.MATERIALS[m]
        base_code[m] = len(chars)
        name = str(row["name"])
        tex = TEXTURE.get(name, {}).get(glyphs)
        plain = str(row["glyph"] if glyphs == "unicode" else row["ascii"]) or " "
        variants = tex if tex else plain * VARIANTS
        fg = str(row["color"]) or None
        bg = str(row["bgcolor"]) or MAP_BG
        if m == M.AIR:
            fg, bg = None, MAP_BG
        for v in range(VARIANTS):
            chars.append(variants[v])
            looks.append((fg, bg, False))
            solid_like.append(bool(row["solid"]))
            cursor_chars.append(str(row["ascii"]) or " ")
    water0 = len(chars)
    wglyphs = WATER_GLYPHS[glyphs]
    for level in range(1, M.CAPACITY + 1):
        for depth in range(DEPTH_BUCKETS):
            chars.append(wglyphs[level - 1])
            color = WATER_DEPTH_COLORS[depth]
            # A full cell is drawn with a full block: its background never shows, so it shares
            # the partial cells' style (one style per depth bucket -> long runs).
            looks.append((color, MAP_BG, False))
            solid_like.append(False)
            cursor_chars.append(str(level) if level < M.CAPACITY else "~")
    start_code = len(chars)
    chars.append(START_GLYPH)
    looks.append((START_COLOR, MAP_BG, True))
    solid_like.append(False)
    cursor_chars.append(START_GLYPH)
    exit_code = len(chars)
    chars.append(EXIT_GLYPH)
    looks.append((EXIT_COLOR, MAP_BG, True))
    solid_like.append(False)
    cursor_chars.append(EXIT_GLYPH)
    outside_code = len(chars)
    chars.append(" ")
    looks.append((None, OUTSIDE_BG, False))
    solid_like.append(False)
    cursor_chars.append(" ")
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
                # Cursor: the cell's ascii/level character, reversed, so it reads in every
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
        water0=water0,
        start_code=start_code,
        exit_code=exit_code,
        outside_code=outside_code,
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
    """Depth bucket 0..3 of each cell: how many cells directly above hold water (capped).

    ``wet_ext`` is bool (h + 3, w): the view's rows plus the three rows above it.
    """
    a1 = wet_ext[2:-1]
    a2 = wet_ext[1:-2] & a1
    a3 = wet_ext[:-3] & a2
    return a1.astype(np.uint16) + a2 + a3


def cell_codes(pal: Palette, mat: np.ndarray, water_ext: np.ndarray, tex: np.ndarray) -> np.ndarray:
    """Normal-layer codes (uint16, shape of ``mat``) for a block of world cells.

    ``water_ext`` has three extra rows on top (the rows above the block, zeros above the world).
    """
    codes = pal.base_code[mat] + tex
    water = water_ext[3:]
    wet = water > 0
    if wet.any():
        depth = water_depth(water_ext > 0)
        wcode = pal.water0 + (water.astype(np.uint16) - 1) * DEPTH_BUCKETS + depth
        codes = np.where(wet, wcode, codes)
    return codes.astype(np.uint16, copy=False)


def contains_block_elements(text: str) -> bool:
    """True if ``text`` holds a character from U+2580..U+259F (block elements)."""
    lo, hi = BLOCK_RANGE
    return any(lo <= ord(c) <= hi for c in text)
