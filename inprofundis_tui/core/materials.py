"""The material table: every material's properties as one row of a structured numpy array.

Kernels never branch on a material's name; they look its properties up in the columns of this
table (e.g. ``SOLID[mat[y, x]]``).  A new material is a new row here plus, if it behaves, a new
rule in ``simulation/``.

Two kinds of rows live here:
- *cell materials* -- what the ``mat`` array of a world holds (air, rock, ...);
- *liquids* -- amounts held in an open cell's liquid arrays (``water`` now; oil and lava later,
  sharing one capacity of ``CAPACITY`` units per cell).  Their rows carry density, viscosity,
  glyph and colour so the UI and later liquid rules read them from the same table.
"""

from __future__ import annotations

import numpy as np

#: Units of liquid a full cell holds (SPEC section 2).
CAPACITY = 8

MATERIAL_DTYPE = np.dtype(
    [
        ("name", "U12"),
        ("char", "U1"),  # level-file character ('' for liquids: they use digits and '~')
        ("kind", "U6"),  # 'cell' or 'liquid'
        ("solid", "?"),  # blocks liquids and movement
        ("diggable", "?"),  # the player (a later issue) may dig it
        ("density", "i2"),  # liquids sink below lighter ones (later issue); 0 for cells
        ("viscosity", "i2"),  # ticks between sideways moves, 1 = water (later issue)
        ("glyph", "U1"),  # unicode glyph
        ("ascii", "U1"),  # glyph for --glyphs ascii
        ("color", "U9"),  # foreground colour, hex
        ("bgcolor", "U9"),  # background colour, hex ('' = terminal default)
    ]
)

# id, name, char, kind, solid, diggable, density, viscosity, glyph, ascii, color, bgcolor
_ROWS = [
    ("air", " ", "cell", False, False, 0, 0, " ", " ", "#000000", ""),
    ("rock", "#", "cell", True, False, 0, 0, "█", "#", "#8a7f74", "#3a332d"),
    ("dirt", "%", "cell", True, True, 0, 0, "▒", "%", "#9c6b3f", "#4a3320"),
    ("water", "", "liquid", False, False, 1000, 1, "~", "~", "#3f7fff", "#0a2350"),
]

MATERIALS = np.array(
    [
        (n, c, k, s, d, de, vi, g, a, col, bg)
        for (n, c, k, s, d, de, vi, g, a, col, bg) in _ROWS
    ],
    dtype=MATERIAL_DTYPE,
)

AIR = 0
ROCK = 1
DIRT = 2
WATER = 3  # row of the liquid; not a value of the ``mat`` array

#: Per-material "blocks liquid" column as a plain uint8 array: what the kernels index.
SOLID = MATERIALS["solid"].astype(np.uint8)

#: Materials a world's ``mat`` array may hold.
CELL_MATERIALS = tuple(int(i) for i in np.nonzero(MATERIALS["kind"] == "cell")[0])

#: Level-file character -> cell material id (liquids and markers are handled by levelfile).
CHAR_TO_MATERIAL = {str(MATERIALS["char"][i]): i for i in CELL_MATERIALS}
CHAR_TO_MATERIAL["."] = AIR  # SPEC: space and '.' are both open air


def material_id(name: str) -> int:
    """The row index of the material called ``name`` (KeyError if there is none)."""
    hits = np.nonzero(MATERIALS["name"] == name)[0]
    if len(hits) == 0:
        raise KeyError(name)
    return int(hits[0])
