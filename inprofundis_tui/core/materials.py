"""The material tables: every cell material and every fluid as one row of a structured array.

Two tables, with separate ids (SPEC 7: "liquid and cell ids are separate"):

- ``MATERIALS`` -- *cell materials*, what a world's ``mat`` layer holds (air, rock, sand, ...).
- ``FLUIDS``   -- *fluids*, amounts of which an open cell holds in the fluid layers named after
  them (``water``, ``oil``, ``lava``, ``steam``, ``gas``).  Liquids share one capacity of
  ``CAPACITY`` units per cell; gases share a second, separate capacity of ``CAPACITY`` units
  (gas fills the cell's air space and bubbles up through liquid: see ``core.world``).

Kernels never branch on a name: they index the numeric columns built at the end of this module
(``SOLID[mat]``, ``FALLS[mat]``, ``DENSITY[fluid]``...).  A new material is one new row here
(and, if it behaves, a rule in ``simulation/``); the level characters, the npz export, the UI's
glyphs, colours and look mode all read these rows.
"""

from __future__ import annotations

import numpy as np

#: Units of liquid a full cell holds (SPEC section 2); also the gas capacity of a cell.
CAPACITY = 8

# How a cell material falls (the FALLS column).
FALLS_NONE = 0
FALLS_SAND = 1  # falls, slides off slopes into piles
FALLS_BOULDER = 2  # falls, rolls off boulders (Boulder Dash)

MATERIAL_DTYPE = np.dtype(
    [
        ("name", "U12"),
        ("char", "U1"),  # level-file character ('' = none: the game places it)
        ("solid", "?"),  # blocks fluids (a solid cell holds no fluid)
        ("diggable", "?"),  # the player may dig it
        ("falls", "u1"),  # FALLS_* above
        ("fuel", "u1"),  # chance in 256 per tick that touching fire ignites it (0 = never burns)
        ("burn", "u1"),  # ticks a burning cell of it lasts
        ("glyph", "U1"),  # unicode glyph (unique: NO_COLOR tells materials apart by glyph)
        ("ascii", "U1"),  # glyph for --glyphs ascii (unique too)
        ("color", "U9"),  # foreground colour, hex
        ("bgcolor", "U9"),  # background colour, hex ('' = terminal default)
        ("describe", "U40"),  # one line for look mode and the legend
    ]
)

# name, char, solid, diggable, falls, fuel, burn, glyph, ascii, color, bgcolor, describe
_CELL_ROWS = [
    ("air", " ", False, False, FALLS_NONE, 0, 0, " ", " ", "#000000", "", "open air"),
    ("rock", "#", True, False, FALLS_NONE, 0, 0, "█", "#", "#8a7f74", "#3a332d",
     "rock: solid, never moves"),
    ("dirt", "%", True, True, FALLS_NONE, 0, 0, "▒", "%", "#9c6b3f", "#4a3320",
     "dirt: solid, diggable"),
    ("sand", "s", True, True, FALLS_SAND, 0, 0, "░", ":", "#e0c878", "#5a4a20",
     "sand: falls, slides into piles"),
    ("boulder", "b", True, False, FALLS_BOULDER, 0, 0, "●", "0", "#b0a8a0", "",
     "boulder: falls, rolls off boulders"),
    ("wood", "w", True, True, FALLS_NONE, 24, 40, "╬", "=", "#a0703a", "#3a2410",
     "wood: solid fuel"),
    ("moss", "m", False, True, FALLS_NONE, 64, 6, "♣", "\"", "#5fbf3f", "",
     "moss: grows on damp surfaces, burns"),
    ("fire", "*", False, False, FALLS_NONE, 0, 0, "▲", "^", "#ff8a1f", "#5a1a00",
     "fire: burns fuel, spreads"),
    ("player", "", True, False, FALLS_NONE, 0, 0, "@", "@", "#ffffff", "",
     "the explorer"),
]

MATERIALS = np.array(_CELL_ROWS, dtype=MATERIAL_DTYPE)
NCELL = len(MATERIALS)

AIR = 0
ROCK = 1
DIRT = 2
SAND = 3
BOULDER = 4
WOOD = 5
MOSS = 6
FIRE = 7
PLAYER = 8

FLUID_DTYPE = np.dtype(
    [
        ("name", "U8"),  # also the name of the world layer holding it
        ("char", "U1"),  # level character of a cell full of it ('' = water: digits and '~')
        ("gas", "?"),  # True: a gas (rises), False: a liquid (falls)
        ("density", "i2"),  # liquids: heavier sinks below lighter (lava > water > oil)
        ("viscosity", "u1"),  # a liquid moves sideways on 1 tick in this many (1 = water)
        ("flammable", "u1"),  # chance in 256 per tick that touching fire ignites it
        ("glyph", "U1"),
        ("ascii", "U1"),
        ("color", "U9"),
        ("bgcolor", "U9"),
        ("describe", "U40"),
    ]
)

_FLUID_ROWS = [
    ("water", "", False, 1000, 1, 0, "~", "~", "#3f7fff", "#0a2350", "water"),
    ("oil", "O", False, 800, 2, 96, "≈", "o", "#c8a040", "#2a2008", "oil: floats on water, burns"),
    ("lava", "L", False, 3000, 4, 0, "≋", "L", "#ff4a1a", "#601000",
     "lava: slow, ignites fuel, boils water"),
    ("steam", "v", True, 1, 1, 0, "∘", ",", "#d0d8e0", "", "steam: rises, condenses to water"),
    ("gas", "g", True, 2, 1, 160, "∷", "g", "#9fdf5f", "", "cave gas: rises, explodes in fire"),
]

FLUIDS = np.array(_FLUID_ROWS, dtype=FLUID_DTYPE)
NFLUID = len(FLUIDS)
FLUID_NAMES = tuple(str(n) for n in FLUIDS["name"])

WATER = 0  # fluid ids (rows of FLUIDS), never values of the ``mat`` layer
OIL = 1
LAVA = 2
STEAM = 3
GAS = 4

LIQUIDS = tuple(i for i in range(NFLUID) if not FLUIDS["gas"][i])
GASES = tuple(i for i in range(NFLUID) if FLUIDS["gas"][i])

# ---------------------------------------------------------------- numeric columns for kernels
#: "blocks fluid" per material id, uint8 (what the water kernel indexes).
SOLID = MATERIALS["solid"].astype(np.uint8)
FALLS = MATERIALS["falls"].astype(np.uint8)
FUEL = MATERIALS["fuel"].astype(np.uint8)
BURN = MATERIALS["burn"].astype(np.uint8)
DIGGABLE = MATERIALS["diggable"].astype(np.uint8)
DENSITY = FLUIDS["density"].astype(np.int64)
VISCOSITY = FLUIDS["viscosity"].astype(np.int64)
FLAMMABLE = FLUIDS["flammable"].astype(np.uint8)

#: Materials a world's ``mat`` layer may hold (every row of MATERIALS).
CELL_MATERIALS = tuple(range(NCELL))
#: Cell materials a level file can spell (the player is placed by the game, not the file).
LEVEL_MATERIALS = tuple(i for i in CELL_MATERIALS if MATERIALS["char"][i])

#: Level-file character -> cell material id (fluids and markers are handled by levelfile).
CHAR_TO_MATERIAL = {str(MATERIALS["char"][i]): i for i in LEVEL_MATERIALS}
CHAR_TO_MATERIAL["."] = AIR  # SPEC: space and '.' are both open air
#: Level-file character -> fluid id, for a cell full (8 units) of that fluid.
CHAR_TO_FLUID = {str(FLUIDS["char"][i]): i for i in range(NFLUID) if FLUIDS["char"][i]}

#: Materials whose presence makes a tick run more than the water kernel (they act on their
#: own); inert ones (rock, dirt, wood, the player) only block, until fire or lava reaches them.
ACTIVE_MATERIALS = (SAND, BOULDER, MOSS, FIRE)


def material_id(name: str) -> int:
    """The row index of the cell material called ``name`` (KeyError if there is none)."""
    hits = np.nonzero(MATERIALS["name"] == name)[0]
    if len(hits) == 0:
        raise KeyError(name)
    return int(hits[0])


def fluid_id(name: str) -> int:
    """The row index of the fluid called ``name`` (KeyError if there is none)."""
    if name not in FLUID_NAMES:
        raise KeyError(name)
    return FLUID_NAMES.index(name)


def _check_tables() -> None:
    """Glyphs must be unique (NO_COLOR tells cells apart by glyph alone), chars too."""
    chars = [c for c in MATERIALS["char"] if c] + [c for c in FLUIDS["char"] if c]
    assert len(chars) == len(set(chars)), "duplicate level characters"
    for col in ("glyph", "ascii"):
        g = list(MATERIALS[col]) + list(FLUIDS[col])
        assert len(g) == len(set(g)), f"duplicate {col} glyphs"


_check_tables()
