"""What a generated cave holds besides rock: the content passes.

A *content pass* is a function ``pass_(draft, mix, key) -> None`` that edits the draft's arrays
in place, placing things in open cells only.  ``CONTENT_PASSES`` runs in order: the water.
The other materials come in two later stages, each placing its material at rest:

- ``generation.solids.SOLID_PASSES`` (still in the draft, knowing where the water will rest):
  gas, oil and lava in sealed pockets, wood roots, wooden bridges, sand piles, boulders;
- ``generation.wetcontents`` (in ``settle.make_cave``, on the fast-settled water): oil layers on
  lakes, lava pools on dry chamber floors, moss grown to saturation near water.

Water starts as *blobs* in open space (some on floors, many in mid-air): the warm-up then moves
it into the basins, which is the point of the warm-up.  Sealed pockets (cavities the tunnels do
not reach) may start full of water: reservoirs behind rock.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.generation.noise import blur_noise


@dataclass
class Draft:
    """A cave being built: the arrays every pass edits, and what the terrain stage found."""

    open_: np.ndarray  # uint8 (H, W): 1 open, 0 rock
    water: np.ndarray  # uint8 (H, W): units 0..8
    labels: np.ndarray  # int32 (H, W): open region of each cell, -1 in rock
    sizes: np.ndarray  # int64: cells per region
    main: int  # the connected cave network's region
    strata: object = None  # generation.strata.Strata of this depth
    mat: np.ndarray | None = None  # uint8 (H, W) cell materials (AIR/ROCK from open_ at first)
    oil: np.ndarray | None = None  # uint8 (H, W) units, like water
    lava: np.ndarray | None = None
    gas: np.ndarray | None = None
    settled: np.ndarray | None = None  # the water once fast-settled (set before SOLID_PASSES)

    def __post_init__(self) -> None:
        if self.mat is None:
            self.mat = np.where(self.open_ != 0, M.AIR, M.ROCK).astype(np.uint8)
        for name in ("oil", "lava", "gas"):
            if getattr(self, name) is None:
                setattr(self, name, np.zeros_like(self.open_))

    @property
    def height(self) -> int:
        return int(self.open_.shape[0])

    @property
    def width(self) -> int:
        return int(self.open_.shape[1])

    def main_cells(self) -> np.ndarray:
        return self.labels == self.main


def water_blobs(draft: Draft, mix, key: int) -> None:
    """Fill the highest-noise share ``mix.water_permille`` of the main cave's open cells."""
    main = draft.main_cells()
    n_open = int(main.sum())
    n_water = n_open * mix.water_permille // 1000
    if n_water <= 0:
        return
    # Blobs about 20x10 cells; integer noise, so the same on every machine.
    noise = blur_noise(draft.height, draft.width, key, 1, 6, 3)
    vals = noise[main]
    k = n_open - n_water
    threshold = np.partition(vals, k)[k]
    draft.water[main & (noise >= threshold)] = M.CAPACITY


def sealed_pockets(draft: Draft, mix, key: int) -> None:
    """Fill some of the cavities that no tunnel reaches, whole, with water."""
    from inprofundis_tui.core.hashing import hash4  # plain Python: one call per region

    chosen = np.zeros(len(draft.sizes), bool)
    for r in range(len(draft.sizes)):
        if r != draft.main and draft.sizes[r] > 0:
            chosen[r] = hash4(key, r, 7, 0) % 100 < mix.pocket_water_percent
    if chosen.any():
        inside = draft.labels >= 0
        mask = np.zeros_like(inside)
        mask[inside] = chosen[draft.labels[inside]]
        draft.water[mask] = M.CAPACITY

#: The passes, in order (see the module doc for the ones later materials add).
CONTENT_PASSES = (water_blobs, sealed_pockets)
