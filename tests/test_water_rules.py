"""The water automaton's rules (SPEC section 5) on small hand-built worlds.

Pictures use the level-file legend ('.' air, '#' rock, digits and '~' water); the scan of row y
at tick t runs right-to-left when (y + t) is odd.  Flags: 1 = has a direction (left), 3 = has a
direction, right.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import read_level
from inprofundis_tui.core.world import FLAG_DIR_RIGHT, FLAG_HAS_DIR, World
from inprofundis_tui.simulation.engine import Simulator

LEVELS_DIR = Path(__file__).resolve().parents[1] / "levels"

LEFT = int(FLAG_HAS_DIR)
RIGHT = int(FLAG_HAS_DIR | FLAG_DIR_RIGHT)
RULES = ["classic", "level"]
ENGINES = ["python", "numba"]


def step(world: World, rules: str, n: int = 1, engine: str = "python") -> np.ndarray:
    return Simulator(world, rules=rules, engine=engine).step(n)


def surface_heights(world: World, columns) -> list[int]:
    """SPEC section 2 surface height of each column (units above the world's floor)."""
    h = world.height
    out = []
    for x in columns:
        wet = np.nonzero(world.water[:, x])[0]
        assert len(wet), f"column {x} is dry"
        top = int(wet[0])
        under = slice(top + 1, h)
        assert np.all(world.solid[under, x] | (world.water[under, x] == M.CAPACITY)), (
            f"column {x}: a cell under the surface is neither solid nor full"
        )
        out.append(M.CAPACITY * (h - 1 - top) + int(world.water[top, x]))
    return out


# ------------------------------------------------------------------ steps 1 and 2: falling
@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("rules", RULES)
def test_falls_whole_one_row_per_tick_keeping_its_flag(grid, rules, engine):
    w = grid(
        """
        #5#
        #.#
        #.#
        #.#
        ###
        """
    )
    w.flags[0, 1] = RIGHT
    for t in range(1, 4):
        changed = step(w, rules, 1, engine)
        assert w.water[:, 1].tolist() == [5 if y == t else 0 for y in range(5)], t
        assert w.flags[t, 1] == RIGHT  # a falling body keeps its flow direction
        assert w.flags[t - 1, 1] == 0  # an empty cell carries no flags
        assert changed.tolist() == [2]
    assert step(w, rules, 1, engine).tolist() == [0]  # landed on the floor: at rest


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("rules", RULES)
def test_pours_into_a_partly_filled_cell_what_fits(grid, rules, engine):
    # Everything fits: the upper cell empties, the lower one keeps its own flag.
    w = grid(
        """
        #3#
        #4#
        ###
        """
    )
    w.flags[:2, 1] = [RIGHT, LEFT]
    step(w, rules, 1, engine)
    assert w.water[:2, 1].tolist() == [0, 7]
    assert w.flags[:2, 1].tolist() == [0, LEFT]
    # Not everything fits: the lower cell fills, the rest (3 units) spreads sideways (step 3).
    w = grid(
        """
        #.5.#
        ##6##
        #####
        """
    )
    step(w, rules, 1, engine)
    assert w.water[1, 2] == M.CAPACITY
    assert w.water[0].tolist() == [0, 1, 1, 1, 0]
    assert w.total_water() == 11


@pytest.mark.parametrize("rules", RULES)
def test_a_falling_column_moves_one_row_per_tick(grid, rules):
    w = grid("#~#\n#~#\n#.#\n#.#\n#.#\n###")
    step(w, rules)
    assert w.water[:, 1].tolist() == [0, 8, 8, 0, 0, 0]  # bottom-up rows: no row is skipped
    step(w, rules)
    assert w.water[:, 1].tolist() == [0, 0, 8, 8, 0, 0]


# ------------------------------------------------------------------ nocalc
@pytest.mark.parametrize("tick", [0, 1])
@pytest.mark.parametrize("rules", RULES)
def test_nocalc_a_cell_that_received_water_is_not_processed_again(grid, rules, tick):
    w = grid("#8..#\n#####")
    w.tick = tick
    step(w, rules)
    # In a left-to-right scan the cell at x=2 is visited right after it received 4 units; were
    # it processed, 2 of them would run on to x=3 in the same tick.
    assert w.water[0].tolist() == [0, 4, 4, 0, 0]


def test_classic_water_spreads_at_most_one_cell_per_tick(grid):
    w = grid("~" + "." * 15 + "\n" + "#" * 16)
    for t in range(1, 12):
        step(w, "classic")
        wet = np.nonzero(w.water[0])[0]
        assert wet.max() <= t, (t, w.water[0].tolist())
    assert w.total_water() == 8


# ------------------------------------------------------------------ scan direction
@pytest.mark.parametrize("rules", RULES)
@pytest.mark.parametrize(
    "above, tick, expect",
    [
        (0, 0, [4, 6, 6]),  # row 0, tick 0: left to right
        (0, 1, [6, 6, 4]),  # row 0, tick 1: right to left
        (1, 0, [6, 6, 4]),  # row 1, tick 0: right to left
        (1, 1, [4, 6, 6]),  # row 1, tick 1: left to right
        (2, 0, [4, 6, 6]),
    ],
)
def test_scan_direction_alternates_per_row_and_per_tick(grid, rules, above, tick, expect):
    # Two full cells share the gap between them: whichever the scan visits first gives 4.
    w = grid("#...#\n" * above + "#8.8#\n#####")
    w.tick = tick
    step(w, rules)
    assert w.water[above, 1:4].tolist() == expect


def mirrored(world: World) -> World:
    m = world.copy()
    m.mat = world.mat[:, ::-1].copy()
    m.water = world.water[:, ::-1].copy()
    f = world.flags[:, ::-1].copy()
    has = (f & FLAG_HAS_DIR) != 0
    m.flags = np.where(has, f ^ FLAG_DIR_RIGHT, f).astype(np.uint8)  # left <-> right
    return m


@pytest.mark.parametrize("rules", RULES)
def test_no_left_right_bias_mirror_world_with_flipped_scan(rules):
    """With every water cell carrying a direction (so the tie hash is never needed), a world
    run from tick 0 and its mirror image run from tick 1 (every scan reversed) stay exact
    mirror images of each other: the rules themselves favour no side."""
    rng = np.random.Generator(np.random.PCG64(20240501))
    for _ in range(40):
        w_, h_ = int(rng.integers(3, 14)), int(rng.integers(2, 9))
        a = World.empty(w_, h_, seed=int(rng.integers(0, 2**32)))
        a.mat[:] = np.where(rng.random((h_, w_)) < 0.25, M.ROCK, M.AIR)
        a.water[:] = np.where(a.mat == M.AIR, rng.integers(0, 9, (h_, w_)), 0)
        a.flags[:] = np.where(a.water > 0, rng.choice([LEFT, RIGHT], (h_, w_)), 0)
        b = mirrored(a)
        b.tick = 1
        for _ in range(25):
            ca = step(a, rules, 1, "numba")
            cb = step(b, rules, 1, "numba")
            assert ca.tolist() == cb.tolist()
            m = mirrored(b)
            assert np.array_equal(m.water, a.water) and np.array_equal(m.flags, a.flags)


@pytest.mark.parametrize("rules", RULES)
def test_a_symmetric_drop_spreads_symmetrically_on_average(grid, rules):
    """A column of water dropped in the middle of a flat floor: averaged over seeds and over
    both parities of the starting tick, the centre of mass stays in the middle."""
    picture = ("#" + "." * 10 + "~" + "." * 10 + "#\n") * 3 + "#" * 23
    moments = []
    for seed in range(100):
        for tick in (0, 1):
            w = grid(picture, seed=seed)
            w.tick = tick
            step(w, rules, 6, "numba")
            x = np.arange(w.width) - 11
            moments.append(float((w.water.sum(axis=0) * x).sum()) / w.total_water())
    moments = np.array(moments)
    assert abs(moments.mean()) <= 3 * moments.std() / np.sqrt(len(moments)) + 1e-9
    assert np.any(moments != 0)  # the test does see the runs differ


# ------------------------------------------------------------------ step 3 and flow flags
def test_one_lower_side_gets_half_the_difference(grid):
    # classic rounds the half up (5 -> 3 move), level moves while the gradient is >= 2.
    w = grid("#5.#\n####")
    step(w, "classic")
    assert w.water[0, 1:3].tolist() == [2, 3]
    assert w.flags[0, 1:3].tolist() == [RIGHT, RIGHT]
    w = grid("#5.#\n####")
    step(w, "level")
    assert w.water[0, 1:3].tolist() == [3, 2]
    w = grid("#.6#\n####")
    step(w, "classic")
    assert w.water[0, 1:3].tolist() == [3, 3]
    assert w.flags[0, 1:3].tolist() == [LEFT, LEFT]


def test_a_higher_side_never_takes_water(grid):
    w = grid("#753#\n#####")
    w.tick = 1  # right to left: the 5 is visited before the 7 changes it
    step(w, "level")
    assert w.water[0, 1:4].tolist() == [6, 5, 4]
    assert w.total_water() == 15


@pytest.mark.parametrize("rules, expect", [("classic", [3, 2, 3]), ("level", None)])
def test_both_sides_lower_spreads_and_flags_both_sides(grid, rules, expect):
    w = grid("#.8.#\n#####")
    step(w, rules)
    row = w.water[0, 1:4].tolist()
    assert sum(row) == 8 and max(row) - min(row) <= 1
    if expect:
        assert row == expect
    else:
        assert row in ([2, 3, 3], [3, 3, 2])
    assert w.flags[0, 1] == LEFT and w.flags[0, 3] == RIGHT
    assert w.flags[0, 2] == 0  # a fork keeps the cell's own flag


@pytest.mark.parametrize(
    "rules, v, right_first, left_first",
    [("level", 2, [0, 1, 1], [1, 1, 0]), ("classic", 4, [1, 1, 2], [2, 1, 1])],
)
def test_the_flow_flag_breaks_ties_whatever_the_seed(grid, rules, v, right_first, left_first):
    for seed in range(16):
        for flag, expect in ((RIGHT, right_first), (LEFT, left_first)):
            w = grid(f"#.{v}.#\n#####", seed=seed)
            w.flags[0, 2] = flag
            step(w, rules)
            assert w.water[0, 1:4].tolist() == expect, (seed, flag)


def test_without_a_flag_the_seeded_hash_breaks_ties(grid):
    seen = set()
    for seed in range(32):
        runs = []
        for _ in range(2):
            w = grid("#.2.#\n#####", seed=seed)
            step(w, "level")
            runs.append(tuple(w.water[0, 1:4].tolist()))
        assert runs[0] == runs[1]  # same seed, same choice
        seen.add(runs[0])
    assert seen == {(0, 1, 1), (1, 1, 0)}  # and both sides get chosen


@pytest.mark.parametrize("rules", RULES)
def test_rock_never_changes_and_never_holds_water(water_level_paths, rules):
    for p in water_level_paths:
        w = read_level(p)
        mat = w.mat.copy()
        for _ in range(4):
            step(w, rules, 25, "numba")
            assert np.array_equal(w.mat, mat), p.name
            assert not w.water[w.solid].any(), p.name


# ------------------------------------------------------------------ classic: the two flaws
def test_classic_u_tube_never_lifts_the_second_leg_above_the_pipe():
    w = read_level(LEVELS_DIR / "u_tube.txt")
    # The picture: legs at x=4..5 (full) and x=14..15 (dry), rows 3..14; pipe along row 15.
    pipe = 15
    right_leg = (slice(3, pipe), slice(14, 16))
    left_leg = (slice(3, pipe), slice(4, 6))
    assert not w.solid[right_leg].any() and not w.water[right_leg].any()
    assert (w.water[left_leg] == M.CAPACITY).all() and not w.solid[pipe, 4:16].any()
    sim = Simulator(w, rules="classic", engine="numba")
    for _ in range(1500):
        sim.step(1)
        assert not w.water[right_leg].any()
    assert w.water[pipe, 14:16].min() > 0  # water did reach the second leg, through the pipe
    left = surface_heights(w, [4, 5])
    assert min(left) >= M.CAPACITY * 4  # the first leg still stands >= 4 rows above the pipe
    assert sim.step(1)[0] > 0  # ...and the water is still restless


def test_classic_single_units_hop_forever(grid):
    w = grid("#1.#\n####")
    states = []
    sim = Simulator(w, rules="classic", engine="python")
    for _ in range(100):
        assert sim.step(1)[0] == 2
        states.append(tuple(w.water[0].tolist()))
    assert set(states) == {(0, 1, 0, 0), (0, 0, 1, 0)}


def test_classic_restless_level_never_settles():
    w = read_level(LEVELS_DIR / "restless.txt")
    total = w.total_water()
    changed = step(w, "classic", 3000, "numba")
    assert (changed[-200:] > 0).all()
    assert w.total_water() == total


def test_level_single_units_stay_put(grid):
    w = grid("#1.1..1#\n########")
    assert step(w, "level", 5).tolist() == [0] * 5


# ------------------------------------------------------------------ level: rest and level
def ticks_to_rest(world: World, rules: str, budget: int) -> int:
    changed = step(world, rules, budget, "numba")
    quiet = np.nonzero(changed == 0)[0]
    assert len(quiet), f"not at rest after {budget} ticks (last changed {changed[-1]})"
    return int(quiet[0])


def random_pools(grid, count: int = 20):
    """Closed 12x9 boxes, each with a random blob of 100..300 units in its upper part."""
    rng = np.random.Generator(np.random.PCG64(7))
    for seed in range(count):
        w = grid("#" * 14 + "\n" + ("#" + "." * 12 + "#\n") * 9 + "#" * 14, seed=seed)
        units = int(rng.integers(100, 300))
        cells = rng.choice(12 * 5, size=units // 8, replace=False)
        w.water[1 + cells // 12, 1 + cells % 12] = M.CAPACITY
        w.water[1, 1 + int(rng.integers(12))] = units % 8 or 8
        yield w


def test_level_brings_a_closed_pool_to_rest(grid, level_check):
    for w in random_pools(grid):
        total = w.total_water()
        ticks_to_rest(w, "level", 500)
        before = w.copy()
        assert step(w, "level", 1).tolist() == [0]
        assert w.same_cells(before)  # one more tick changes nothing, flags included
        assert w.total_water() == total
        assert level_check(w) == []  # every supported run of a row is level within one unit


def test_level_closed_pool_surface_is_level_within_one_unit(grid):
    """SPEC: a closed pool comes to rest "with a level surface".  Measured with the SPEC's own
    surface height (section 2) in every column of a flat-bottomed box, the resting surface must
    span at most one unit (the case that once failed is pinned down below)."""
    spans = []
    for w in random_pools(grid):
        ticks_to_rest(w, "level", 500)
        heights = surface_heights(w, range(1, 13))
        spans.append((w.seed, max(heights) - min(heights), heights))
    assert [s for s in spans if s[1] > 1] == []


def test_level_moves_a_lone_unit_down_into_the_gap_beside_it(grid):
    """16 units in a 2-wide box belong in the two bottom cells.  A v=1 cell never moves sideways
    and an 8 never gives to a 7, so only the plateau transfer's "unsupported cell drains" case
    moves the lone unit: it steps right into the gap over the 7 (tick 0, left-to-right), then
    falls into it.  The cell it left is empty and carries no flags."""
    w = grid(
        """
        #1.#
        #~7#
        ####
        """
    )
    assert step(w, "level", 1).tolist() == [2]
    assert w.water[0].tolist() == [0, 0, 1, 0]
    assert w.flags[0].tolist() == [0, 0, RIGHT, 0]
    assert step(w, "level", 1).tolist() == [2]
    assert w.water[:2, 1:3].tolist() == [[0, 0], [8, 8]]
    assert not w.flags.any()  # the 7 kept its (clear) flag when the unit poured in
    assert step(w, "level", 3).tolist() == [0, 0, 0]
    heights = surface_heights(w, [1, 2])
    assert heights == [16, 16]


def test_classic_settles_the_lone_unit_box(grid):
    w = grid("#1.#\n#~7#\n####")
    changed = step(w, "classic", 20)
    assert w.water[1, 1:3].tolist() == [8, 8] and changed[-1] == 0


def test_level_brings_the_bumpy_basin_to_rest(level_check):
    w = read_level(LEVELS_DIR / "bumpy_basin.txt")
    total = w.total_water()
    n = ticks_to_rest(w, "level", 1000)
    assert n > 10  # the slab really had to fall and spread
    assert w.total_water() == total
    assert level_check(w) == []
    # the slab landed: nothing is left in the air above the humps
    assert not w.water[:10].any()


def test_level_brings_the_big_cave_to_rest(level_check):
    w = read_level(LEVELS_DIR / "big_cave.txt")
    assert w.width >= 200 and w.height >= 60
    total = w.total_water()
    ticks_to_rest(w, "level", 3000)
    assert w.total_water() == total
    assert level_check(w) == []
    before = w.copy()
    assert step(w, "level", 5, "numba").tolist() == [0] * 5
    assert w.same_cells(before)
