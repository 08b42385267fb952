"""The world: a side view held as parallel uint8 layers (data-oriented, one value per cell).

The layers are declared once, in ``LAYERS``; copying, comparing, hashing, validation, the npz
export/import, the level file's exact-cell lines, undo and the UI's look mode all iterate that
declaration, so a new layer (or a new fluid in ``core.materials.FLUIDS``) is never a hand edit
of six lists.

All layers live in one array ``cells`` of shape (len(LAYERS), height, width); ``world.mat``,
``world.water``... are views of its planes (row 0 at the top, gravity towards larger rows):

- ``mat``    cell material id (rows of ``core.materials.MATERIALS``)
- one layer per fluid, named after it (``water``, ``oil``, ``lava``, ``steam``, ``gas``): whole
  units 0..8.  Only open cells hold fluid.  The liquids of a cell total at most 8 units; the
  gases of a cell total at most 8 units, a separate capacity: gas is the cell's air space and
  rises through liquid as bubbles, so a full cell of water may still hold gas on its way up.
- ``flags``  per-cell bit flags, ``FLAG_*`` below
- ``timer``  per-cell countdown used by rules that wait (burning time, ...)

The world owns its randomness: ``seed`` and ``tick`` feed the counter-based hash
(``core.hashing``); nothing else does.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from inprofundis_tui.core import materials as M


@dataclass(frozen=True)
class Layer:
    name: str
    describe: str
    fluid: int = -1  # fluid id (row of FLUIDS) for a fluid layer, else -1
    #: Part of the digest even when all zero (the three original layers, so digests of
    #: water-only worlds never changed when layers were added).
    always_hashed: bool = False


LAYERS: tuple[Layer, ...] = (
    Layer("mat", "cell material id", always_hashed=True),
    *(
        Layer(str(f["name"]), f"{f['name']} units 0..8", fluid=i, always_hashed=(i == M.WATER))
        for i, f in enumerate(M.FLUIDS)
    ),
    Layer("flags", "per-cell bit flags (flow direction, ...)", always_hashed=True),
    Layer("timer", "per-cell countdown (burning, ...)"),
)
LAYER_NAMES = tuple(layer.name for layer in LAYERS)
LAYER_INDEX = {name: i for i, name in enumerate(LAYER_NAMES)}
FLUID_LAYERS = tuple(LAYER_INDEX[n] for n in M.FLUID_NAMES)  # plane of each fluid id
LIQUID_LAYERS = tuple(FLUID_LAYERS[f] for f in M.LIQUIDS)
GAS_LAYERS = tuple(FLUID_LAYERS[f] for f in M.GASES)
#: Digest order: mat, water, flags first (as before the schema had more layers), then the rest.
_HASH_ORDER = ("mat", "water", "flags") + tuple(
    n for n in LAYER_NAMES if n not in ("mat", "water", "flags")
)

#: The flow-direction flag is meaningful (liquid in this cell has moved sideways or inherited
#: a direction); without it, ties are broken by the hash.
FLAG_HAS_DIR = np.uint8(1)
#: Flow direction: set = right, clear = left (only meaningful with FLAG_HAS_DIR).
FLAG_DIR_RIGHT = np.uint8(2)
#: Bits 6-7 (64, 128): the liquids pass's viscosity wait counter (simulation/liquids.py).


def _layer_property(index: int, doc: str):
    def get(self) -> np.ndarray:
        return self.cells[index]

    def set_(self, value) -> None:
        self.cells[index][...] = value

    return property(get, set_, doc=doc)


class World:
    """The cell layers plus seed, tick, markers and free-form metadata."""

    def __init__(
        self,
        mat: np.ndarray,
        water: np.ndarray | None = None,
        flags: np.ndarray | None = None,
        seed: int = 0,
        tick: int = 0,
        start: tuple[int, int] | None = None,
        exit: tuple[int, int] | None = None,  # noqa: A002 - the level's exit marker
        meta: dict | None = None,
        **layers: np.ndarray,
    ):
        mat = np.asarray(mat)
        self.cells = np.zeros((len(LAYERS),) + mat.shape, np.uint8)
        given = dict(layers, mat=mat, water=water, flags=flags)
        for name, value in given.items():
            if name not in LAYER_INDEX:
                raise TypeError(f"World has no layer {name!r}")
            if value is not None:
                if np.shape(value) != mat.shape:
                    raise ValueError(f"{name}: shape {np.shape(value)} differs from {mat.shape}")
                self.cells[LAYER_INDEX[name]] = value
        self.seed = seed
        self.tick = tick
        self.start = start
        self.exit = exit
        self.meta = dict(meta or {})

    # ----------------------------------------------------------------- construction
    @classmethod
    def empty(cls, width: int, height: int, seed: int = 0) -> "World":
        return cls(np.zeros((height, width), np.uint8), seed=seed)

    @classmethod
    def from_cells(cls, cells: np.ndarray, **kw) -> "World":
        w = cls(np.zeros(cells.shape[1:], np.uint8), **kw)
        w.cells[...] = cells
        return w

    def copy(self) -> "World":
        return World.from_cells(
            self.cells, seed=self.seed, tick=self.tick, start=self.start, exit=self.exit,
            meta=dict(self.meta),
        )

    # ----------------------------------------------------------------- layers
    def layer(self, name: str) -> np.ndarray:
        return self.cells[LAYER_INDEX[name]]

    def fluid(self, fluid_id: int) -> np.ndarray:
        return self.cells[FLUID_LAYERS[fluid_id]]

    def layers(self) -> dict[str, np.ndarray]:
        """Every layer by name, in declaration order (views)."""
        return {n: self.cells[i] for i, n in enumerate(LAYER_NAMES)}

    # ----------------------------------------------------------------- facts
    @property
    def width(self) -> int:
        return int(self.cells.shape[2])

    @property
    def height(self) -> int:
        return int(self.cells.shape[1])

    @property
    def solid(self) -> np.ndarray:
        """bool (H, W): cells that block fluids (looked up in the material table)."""
        return M.MATERIALS["solid"][self.mat]

    def liquid_total(self) -> np.ndarray:
        """int (H, W): units of every liquid in each cell."""
        return self.cells[list(LIQUID_LAYERS)].sum(axis=0, dtype=np.int16)

    def gas_total(self) -> np.ndarray:
        return self.cells[list(GAS_LAYERS)].sum(axis=0, dtype=np.int16)

    def total_water(self) -> int:
        return int(self.water.sum(dtype=np.int64))

    def units(self) -> dict[str, int]:
        """Total units of each fluid, by fluid name (SPEC 7 ``units``)."""
        return {n: int(self.cells[FLUID_LAYERS[i]].sum(dtype=np.int64))
                for i, n in enumerate(M.FLUID_NAMES)}

    def present(self) -> dict[str, bool]:
        """Which layers hold anything, and which cell materials occur (by name)."""
        out = {n: bool(self.cells[i].any()) for i, n in enumerate(LAYER_NAMES) if n != "mat"}
        counts = np.bincount(self.mat.ravel(), minlength=M.NCELL)
        for i in range(M.NCELL):
            out[str(M.MATERIALS["name"][i])] = bool(counts[i])
        return out

    def same_cells(self, other: "World") -> bool:
        """True when every layer is identical (flags and timers included)."""
        return self.cells.shape == other.cells.shape and np.array_equal(self.cells, other.cells)

    def state_hash(self) -> str:
        """A stable digest of the cell layers (golden tests, the seed catalog, replays).

        Layers that are all zero are left out unless ``always_hashed``, so adding a layer to
        the schema never changes the digest of a world that does not use it."""
        h = hashlib.sha256()
        h.update(np.int64([self.width, self.height]).tobytes())
        for name in _HASH_ORDER:
            a = self.layer(name)
            layer = LAYERS[LAYER_INDEX[name]]
            if not layer.always_hashed:
                if not a.any():
                    continue
                h.update(name.encode())
            h.update(np.ascontiguousarray(a, np.uint8).tobytes())
        return h.hexdigest()[:16]

    def validate(self) -> None:
        """Raise ValueError if an invariant is broken (levels, fluid in solids, ids)."""
        if self.cells.dtype != np.uint8 or self.cells.ndim != 3 or len(self.cells) != len(LAYERS):
            raise ValueError(f"cells: shape {self.cells.shape} dtype {self.cells.dtype}")
        if self.mat.max(initial=0) >= M.NCELL:
            raise ValueError("unknown material id")
        solid = self.solid
        for i, name in zip(FLUID_LAYERS, M.FLUID_NAMES):
            a = self.cells[i]
            if a.max(initial=0) > M.CAPACITY:
                raise ValueError(f"{name} level above capacity")
            if np.any(a[solid] != 0):
                raise ValueError(f"{name} inside a solid cell")
        if self.liquid_total().max(initial=0) > M.CAPACITY:
            raise ValueError("liquids of a cell total more than capacity")
        if self.gas_total().max(initial=0) > M.CAPACITY:
            raise ValueError("gases of a cell total more than capacity")

    def __repr__(self) -> str:
        return f"World({self.width}x{self.height}, seed={self.seed}, tick={self.tick})"


for _i, _layer in enumerate(LAYERS):
    setattr(World, _layer.name, _layer_property(_i, _layer.describe))
del _i, _layer
