"""What a generated cave holds besides rock and water, by depth: the one table of shares.

Depth 1 is gentle (sand, wood, moss, boulders); cave gas and oil appear from depth 2, lava from
depth 3, and every dangerous share grows with depth (water grows too, in
``caves.mix_for_depth``).  Below the last row the last row holds.  ``docs/generation.md``
prints this table; a test checks that the materials appear by depth as it says.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Strata:
    depth: int
    sand_piles_per_10k: int  # sand pile tries per 10 000 cells (hashed dry floor cells)
    boulders_per_10k: int  # boulder tries per 10 000 cells (ledges first, then floors)
    wood_permille: int  # share of the rock within 2 cells of the cave turned to wood (roots)
    bridges: int  # wooden bridge attempts per cave (planks across pits)
    moss_seeds_per_10k: int  # moss seeds per 10 000 cells, then grown to saturation
    gas_dome_permille: int  # share of the cave's cells released as gas (rests under ceilings)
    gas_pocket_percent: int  # chance a sealed pocket without water holds cave gas
    oil_pocket_percent: int  # ... is full of oil
    lava_pocket_percent: int  # ... is full of lava
    oil_lake_percent: int  # chance a lake of the cave gets a layer of oil on its surface
    oil_extra_rows: int  # full rows of oil over that layer (where the rows hold them)
    lava_pools_per_100k: int  # lava pools on dry chamber floors per 100 000 cells (min 1 if > 0),
    #                           and as many lava pits dug into dry rock floors
    lava_pit_rows: int  # how deep a lava pit is dug (rows, 1 to this)


# depth, sand, boulders, wood, bridges, moss, gas dome, gas%, oil%, lava%, oil lake%, oil rows,
# lava pools, lava pit rows
_TABLE = (
    Strata(1, 8, 5, 60, 3, 20, 0, 0, 0, 0, 0, 0, 0, 0),
    Strata(2, 8, 5, 50, 3, 20, 6, 35, 20, 0, 25, 0, 0, 0),
    Strata(3, 7, 6, 40, 2, 16, 10, 40, 25, 15, 35, 1, 4, 1),
    Strata(4, 6, 6, 30, 2, 14, 14, 45, 25, 25, 45, 1, 6, 2),
    Strata(5, 6, 7, 25, 1, 12, 18, 50, 25, 25, 55, 2, 9, 2),
    Strata(6, 5, 7, 20, 1, 10, 22, 50, 25, 25, 65, 2, 12, 3),
)


def strata_for_depth(depth: int) -> Strata:
    """The material shares at ``depth`` (1 = the surface caves)."""
    row = _TABLE[min(max(depth, 1), len(_TABLE)) - 1]
    return row if row.depth == depth else Strata(depth, *_fields(row)[1:])


def _fields(row: Strata) -> tuple:
    return tuple(row.__dict__[k] for k in Strata.__dataclass_fields__)


def table() -> tuple[Strata, ...]:
    return _TABLE
