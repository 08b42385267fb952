"""Seeded procedural caves (SPEC section 4, ``inprofundis generate``).

``generate_cave(seed, width, height, depth)`` builds an *unsettled* cave: rock, open space,
water where it starts (not yet where it rests), one start '@' and one exit '>' that can be
reached from the start on foot once the water has settled (``generation.walkable``).
``generation.settle.make_cave`` adds
the warm-up.

Pipeline (each stage in its own module):
1. Terrain, on a half-width grid then doubled across (terminal cells are about twice as tall as
   wide, so a round chamber on the half-width grid looks round on screen):
   - a random fill whose open share follows a smooth *zone* field: some zones grow big caverns,
     others stay solid rock that only tunnels cross (``noise``);
   - five rounds of the classic 4-5 rule (B5678/S45678, ``cellular``);
   - regions by flood fill; specks (< ``SPECK`` cells) become rock, small cavities stay as sealed
     pockets, every larger region is joined to the biggest by a tree of *winding tunnels*: a
     Dijkstra search through rock whose cost follows noise "veins" (``regions``).
2. Features at full resolution: vertical shafts between chambers, ledges (some with a lip that
   holds a pool) (``features``).
3. Content passes: water blobs and water-filled sealed pockets; the hooks for later materials
   are there (``contents``).
4. Start and exit on dry floor, judged on the water's settled positions (``markers``), the exit
   reached from the start on foot by the game's walker (``walkable``), with wood rungs and
   planks where the cave alone does not allow it (``ladders``).
Every stage's randomness is the counter hash of a key drawn from ``PCG64(seed)``; integer
arithmetic only, so a seed and size give the same cave on every machine.  An attempt that misses
its targets (too little connected cave, start and exit too close) is rejected and the next
attempt's keys are used: still a pure function of the seed.

``depth`` changes the mix (``mix_for_depth``): deeper caves are tighter, with fewer caverns,
more water and more shafts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from inprofundis_tui.core import hashing
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.generation import contents, ladders
from inprofundis_tui.generation.cellular import RULE_45, random_fill, smooth
from inprofundis_tui.generation.features import add_ledges, carve_shafts
from inprofundis_tui.generation.markers import far_floor, place_start
from inprofundis_tui.generation.noise import blur_noise, white_noise
from inprofundis_tui.generation.regions import label_regions, tunnel_tree

MIN_WIDTH, MIN_HEIGHT = 80, 24
MAX_WIDTH, MAX_HEIGHT = 4096, 2048
MAX_DEPTH = 50

#: Version of the generator.  Bump it (and regenerate tests/data/seed_catalog.json with
#: tests/regen_seed_catalog.py) whenever a change alters any generated cave.
GENERATOR_VERSION = 3  # 3: the exit is reached on foot (walkable, ladders); 2: the living cave

ATTEMPTS = 12
SPECK = 3  # regions smaller than this (half-width cells) become rock
JOIN = 12  # regions at least this big are joined to the cave by tunnels; smaller stay sealed

# Key slots: one independent hash stream per stage.
K_ZONE, K_FILL, K_VEIN, K_SHAFT, K_LEDGE, K_CONTENT, K_MARK = range(7)
N_KEYS = 7


@dataclass(frozen=True)
class DepthMix:
    """What a cave at one depth is made of (shares in per mille / 65536ths, counts per area)."""

    depth: int
    open_base: int  # random-fill open threshold, of 65536 (about the open share before smoothing)
    zone_amp: int  # how far cavern zones and solid zones move that threshold
    min_open_permille: int  # reject a cave whose connected part is smaller than this share
    vein_cost: int  # digging-cost contrast of the tunnel veins (higher: more winding)
    water_permille: int  # share of the connected cave's open cells that start as water
    pocket_water_percent: int  # chance that a sealed pocket starts full of water
    shafts_per_10k: int  # shaft attempts per 10 000 cells
    shaft_max_rock: int  # thickest rock a shaft digs through
    ledges_per_10k: int  # ledge attempts per 10 000 cells
    ledge_lip_percent: int  # chance a ledge has a lip that holds a pool


def mix_for_depth(depth: int) -> DepthMix:
    """The generation mix at ``depth`` (1 = the surface caves)."""
    d = depth - 1
    return DepthMix(
        depth=depth,
        open_base=max(34800 - 600 * d, 30500),  # narrower passages deeper down
        zone_amp=max(40000 - 2500 * d, 15000),  # fewer big caverns deeper down
        min_open_permille=max(300 - 8 * d, 200),
        vein_cost=30,
        water_permille=min(120 + 30 * d, 350),  # more water deeper down
        pocket_water_percent=min(50 + 5 * d, 90),
        shafts_per_10k=6 + d,
        shaft_max_rock=12,
        ledges_per_10k=10,
        ledge_lip_percent=40,
    )


def check_size(width: int, height: int) -> None:
    """Raise ValueError unless width x height is a size the generator makes."""
    for name, v, lo, hi in (("width", width, MIN_WIDTH, MAX_WIDTH),
                            ("height", height, MIN_HEIGHT, MAX_HEIGHT)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise ValueError(f"{name} must be a whole number, got {v!r}")
        if not lo <= v <= hi:
            raise ValueError(f"{name} must be between {lo} and {hi}, got {v}")


def check_seed(seed: int) -> None:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a whole number 0 or more, got {seed!r}")


def check_depth(depth: int) -> None:
    if isinstance(depth, bool) or not isinstance(depth, (int, np.integer)):
        raise ValueError(f"depth must be a whole number, got {depth!r}")
    if not 1 <= depth <= MAX_DEPTH:
        raise ValueError(f"depth must be between 1 and {MAX_DEPTH}, got {depth}")


def attempt_keys(seed: int) -> np.ndarray:
    """uint32 keys [attempt, stage] drawn from PCG64(seed) (seeded through SeedSequence, so
    every bit of an arbitrarily large seed counts)."""
    rng = np.random.Generator(np.random.PCG64(int(seed)))
    return rng.integers(0, 2**32, size=(ATTEMPTS, N_KEYS), dtype=np.uint64)


# --------------------------------------------------------------------------- terrain
def terrain(width: int, height: int, mix: DepthMix, keys) -> np.ndarray:
    """uint8 (H, W) open mask: smoothed caverns joined by tunnels, rock border, features."""
    wc = (width + 1) // 2
    # Zone blobs scale with the world (blur radius a tenth of the smaller side, 3..14 half-width
    # cells): small worlds get several zones too, large ones many caverns, not a few giants.
    zr = max(3, min(14, min(wc, height) // 10))
    zone = blur_noise(height, wc, int(keys[K_ZONE]), 1, zr, zr)
    threshold = np.clip(mix.open_base + (zone - 32768) * mix.zone_amp // 32768, 0, 65535)
    fill = white_noise(height, wc, int(keys[K_FILL]), 2).astype(np.int32)
    cells = random_fill(threshold.astype(np.int32), fill)
    _rock_border(cells)
    cells = smooth(cells, RULE_45, 5)
    _rock_border(cells)

    labels, sizes = label_regions(cells)
    if len(sizes) == 0:
        return np.zeros((height, width), np.uint8)
    main = int(np.argmax(sizes))  # ties: the first region in scan order
    keep = (sizes >= JOIN).astype(np.uint8)
    # Regions not joined are rock to the tunnel search (a tunnel may cut into a pocket).
    lab = labels.copy()
    inside = lab >= 0
    drop = np.zeros_like(inside)
    drop[inside] = keep[lab[inside]] == 0
    lab[drop] = -1
    vein = blur_noise(height, wc, int(keys[K_VEIN]), 3, 6, 6)
    cost = (np.abs(vein - 32768) * mix.vein_cost // 32768).astype(np.int32)
    dug = tunnel_tree(lab, keep, main, cost)
    speck = np.zeros_like(inside)
    speck[inside] = sizes[labels[inside]] < SPECK
    cells[speck] = 0
    cells[dug != 0] = 1

    full = np.repeat(cells, 2, axis=1)[:, :width].copy()
    # Tunnels two rows high: a one-row crawlway looks like a crack at terminal proportions.
    tunnel = np.repeat(dug, 2, axis=1)[:, :width]
    full[1:][tunnel[:-1] != 0] = 1
    _rock_border(full)

    area = width * height
    carve_shafts(full, int(keys[K_SHAFT]), area * mix.shafts_per_10k // 10000, mix.shaft_max_rock)
    add_ledges(full, int(keys[K_LEDGE]), area * mix.ledges_per_10k // 10000, 10,
               mix.ledge_lip_percent)
    _rock_border(full)
    return full


def _rock_border(cells: np.ndarray) -> None:
    cells[0, :] = 0
    cells[-1, :] = 0
    cells[:, 0] = 0
    cells[:, -1] = 0


# --------------------------------------------------------------------------- the cave
def generate_cave(seed: int, width: int, height: int, depth: int = 1, on_stage=None,
                  first_attempt: int = 0) -> World:
    """An unsettled cave: same seed, size and depth -> identical arrays on every machine.

    ``on_stage(name)``, if given, is told when each stage starts (for progress displays).
    ``first_attempt`` skips the attempts before it (``settle.make_cave`` moves on this way
    when a settled attempt fails its checks).
    Raises ValueError for a seed, size or depth outside the documented ranges.
    """
    return generate_with_settled_water(seed, width, height, depth, on_stage, first_attempt)[0]


def generate_with_settled_water(seed: int, width: int, height: int, depth: int = 1,
                                on_stage=None, first_attempt: int = 0):
    """``(world, water)``: the cave of ``generate_cave`` and its water once fast-settled (what
    ``quickwater.quick_settle`` makes of it; the markers were placed on it), so the warm-up
    need not compute it again."""
    check_seed(seed)
    check_size(width, height)
    check_depth(depth)
    from inprofundis_tui.generation.drypath import passable
    from inprofundis_tui.generation.quickwater import quick_settle
    from inprofundis_tui.generation.solids import SOLID_PASSES
    from inprofundis_tui.generation.strata import strata_for_depth

    mix = mix_for_depth(depth)
    strata = strata_for_depth(depth)
    keys_all = attempt_keys(seed)
    min_distance = (width + height) // 4
    stage = on_stage if on_stage is not None else (lambda name: None)
    for attempt in range(first_attempt, ATTEMPTS):
        keys = keys_all[attempt]
        stage("terrain" if attempt == 0 else f"terrain (attempt {attempt + 1})")
        open_ = terrain(width, height, mix, keys)
        labels, sizes = label_regions(open_)
        if len(sizes) == 0:
            continue
        main = int(np.argmax(sizes))
        if sizes[main] * 1000 < width * height * mix.min_open_permille:
            continue
        stage("contents")
        draft = contents.Draft(open_, np.zeros_like(open_), labels, sizes, main, strata=strata)
        for i, pass_ in enumerate(contents.CONTENT_PASSES):
            # Each pass its own stream, so adding a pass never changes what earlier ones place.
            pass_(draft, mix, hashing.hash4(int(keys[K_CONTENT]), i, 0, 0))
        # The solid passes place things on floor that stays dry once the water has settled.
        draft.settled = _settled_water(_world(draft, seed))
        for i, pass_ in enumerate(SOLID_PASSES):
            pass_(draft, hashing.hash4(int(keys[K_CONTENT]), 100 + i, 0, 0))
        world = _world(draft, seed)
        stage("start and exit")
        # Markers stand on floor that stays dry once the water has found its basins.
        settled = world.copy()
        if quick_settle(settled)["leftover"] != 0:  # never expected; keep the old water then
            settled = world.copy()
        dry = passable(settled)
        start, stand, rank = place_start(dry, settled.solid, draft.labels == draft.main,
                                         int(keys[K_MARK]))
        if start is None:
            continue
        far, dist = far_floor(dry, stand, start, min_distance)
        if far is None:
            continue
        # The exit is reached on foot (the game's walker, ``walkable``), not only along a dry
        # path: the far floor the cheapest way reaches, with rungs and planks of wood where
        # the cave alone does not allow it (``ladders``).
        world.start = start
        wood = ladders.place_exit(world, settled, far, rank)
        if wood is None:
            continue
        walk = int(dist[world.exit[1], world.exit[0]])
        world.meta.update(generator=GENERATOR_VERSION, depth=depth, attempt=attempt, walk=walk,
                          ladder_wood=wood)
        return world, settled.water
    raise RuntimeError(f"no cave met the targets for seed {seed} at {width}x{height} "
                       f"after {ATTEMPTS} attempts")


def attempt_key(seed: int, attempt: int, slot: int = K_CONTENT, purpose: int = 0) -> int:
    """A hash key of one attempt's stage (``purpose`` picks an independent stream)."""
    return hashing.hash4(int(attempt_keys(seed)[attempt][slot]), 200 + purpose, 0, 0)


def _settled_water(world: World) -> np.ndarray:
    from inprofundis_tui.generation.quickwater import quick_settle

    w = World(world.mat, world.water.copy())  # the fast settle reads only mat and water
    if quick_settle(w)["leftover"] != 0:
        return world.water.copy()
    return w.water.copy()


def _world(draft: contents.Draft, seed: int) -> World:
    mat = draft.mat.copy()
    solid = M.SOLID[mat] != 0
    fluids = {}
    for name in ("water", "oil", "lava", "gas"):
        a = getattr(draft, name).copy()
        a[solid] = 0  # content passes place fluids in open cells only; make it certain
        fluids[name] = a
    water = fluids.pop("water")
    return World(mat, water, np.zeros_like(mat), seed=int(seed), **fluids)
