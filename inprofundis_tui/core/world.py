"""The world: a side view held as parallel numpy arrays (data-oriented, one value per cell).

Arrays, all shape (height, width), row 0 at the top, gravity towards larger rows:
- ``mat``   uint8  cell material id (rows of ``core.materials.MATERIALS``: air, rock, ...)
- ``water`` uint8  water units 0..8 in the cell (only open cells hold liquid)
- ``flags`` uint8  per-cell bit flags, see ``FLAG_*`` below

Later liquids (oil, lava) become further uint8 arrays next to ``water`` sharing one capacity of
8 units per cell; gases, boulders, sand, fire and moss are new ``mat`` rows plus rules.
The world also owns its randomness: ``seed`` and ``tick`` feed the counter-based hash
(``core.hashing``), nothing else does.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from inprofundis_tui.core import materials as M

#: The flow-direction flag is meaningful (water in this cell has moved sideways or inherited
#: a direction); without it, ties are broken by the hash.
FLAG_HAS_DIR = np.uint8(1)
#: Flow direction: set = right, clear = left (only meaningful with FLAG_HAS_DIR).
FLAG_DIR_RIGHT = np.uint8(2)


@dataclass
class World:
    mat: np.ndarray
    water: np.ndarray
    flags: np.ndarray
    seed: int = 0
    tick: int = 0
    start: tuple[int, int] | None = None  # (x, y) of the player start '@'
    exit: tuple[int, int] | None = None  # (x, y) of the exit '>'
    meta: dict = field(default_factory=dict)

    # ----------------------------------------------------------------- construction
    @classmethod
    def empty(cls, width: int, height: int, seed: int = 0) -> "World":
        return cls(
            mat=np.zeros((height, width), np.uint8),
            water=np.zeros((height, width), np.uint8),
            flags=np.zeros((height, width), np.uint8),
            seed=seed,
        )

    def copy(self) -> "World":
        return World(
            self.mat.copy(),
            self.water.copy(),
            self.flags.copy(),
            self.seed,
            self.tick,
            self.start,
            self.exit,
            dict(self.meta),
        )

    # ----------------------------------------------------------------- facts
    @property
    def width(self) -> int:
        return int(self.mat.shape[1])

    @property
    def height(self) -> int:
        return int(self.mat.shape[0])

    @property
    def solid(self) -> np.ndarray:
        """bool (H, W): cells that block liquid (looked up in the material table)."""
        return M.MATERIALS["solid"][self.mat]

    def total_water(self) -> int:
        return int(self.water.sum(dtype=np.int64))

    def same_cells(self, other: "World") -> bool:
        """True when every cell array is identical (flags included)."""
        return (
            np.array_equal(self.mat, other.mat)
            and np.array_equal(self.water, other.water)
            and np.array_equal(self.flags, other.flags)
        )

    def state_hash(self) -> str:
        """A stable digest of the cell arrays (used by golden tests and the seed catalog)."""
        import hashlib

        h = hashlib.sha256()
        h.update(np.int64([self.width, self.height]).tobytes())
        for a in (self.mat, self.water, self.flags):
            h.update(np.ascontiguousarray(a, np.uint8).tobytes())
        return h.hexdigest()[:16]

    def validate(self) -> None:
        """Raise ValueError if an invariant is broken (shapes, dtypes, levels, liquid in rock)."""
        shape = self.mat.shape
        for name in ("mat", "water", "flags"):
            a = getattr(self, name)
            if a.shape != shape or a.dtype != np.uint8:
                raise ValueError(f"{name}: shape {a.shape} dtype {a.dtype}")
        if self.water.max(initial=0) > M.CAPACITY:
            raise ValueError("water level above capacity")
        if np.any(self.water[self.solid] != 0):
            raise ValueError("liquid inside a solid cell")
        if self.mat.max(initial=0) >= len(M.MATERIALS):
            raise ValueError("unknown material id")
