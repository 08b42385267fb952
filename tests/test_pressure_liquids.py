"""Pressure for every liquid, by density (``simulation/pressure_liquids.py``).

The U-tube levels of oil, of lava, and of oil over water end at rest within one unit of the
hydrostatic balance (each leg's head: its surface plus the lighter liquid above it weighed by
density), mass exact; ``level`` and ``classic`` keep no pressure.  Properties: every pass
lowers the potential (the termination argument), a world at rest has every resting body
level within one unit of its liquid, and on water-only worlds the pass moves exactly what the
water pass (``simulation/pressure.py``) moves.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import naive
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import parse_level, read_level
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation import liquids
from inprofundis_tui.simulation import pressure as PR
from inprofundis_tui.simulation import pressure_liquids as PL
from inprofundis_tui.simulation.engine import Simulator

from test_liquids import FAST, LiquidsOnly, potential, units, worlds
from test_naive_materials import first_difference

LEVELS = Path(__file__).resolve().parents[1] / "levels"
CAP = M.CAPACITY
BUDGET = 3000
LEFT, RIGHT = (4, 5), (14, 15)  # the legs of the U-tube levels


def surface_of(world, fluid: int, x: int) -> int:
    """Units above the floor of the top of ``fluid`` (and the heavier liquids under it) in
    column x: the cell holding its topmost unit, counted as its floor plus what lies in it at or
    under ``fluid`` in the stack; every cell below must be solid or hold 8 units of liquid."""
    wet = np.nonzero(world.fluid(fluid)[:, x])[0]
    assert len(wet), f"column {x} holds no {M.FLUID_NAMES[fluid]}"
    y = int(wet[0])
    total = world.liquid_total()
    assert np.all(world.solid[y + 1:, x] | (total[y + 1:, x] == CAP)), f"column {x}: a gap"
    under = sum(int(world.fluid(f)[y, x]) for f in M.LIQUIDS
                if M.DENSITY[f] >= M.DENSITY[fluid])
    return CAP * (world.height - 1 - y) + under


def lighter_above(world, fluid: int, x: int) -> int:
    """Density-weighted units of the liquids lighter than ``fluid`` in column x (all above it:
    see ``column_layered``)."""
    return sum(int(M.DENSITY[f]) * int(world.fluid(f)[:, x].sum()) for f in M.LIQUIDS
               if M.DENSITY[f] < M.DENSITY[fluid])


def column_layered(world, x: int) -> bool:
    """In column x no unit of a liquid lies under a unit of a heavier one."""
    stack = []
    for y in range(world.height):  # top down: the units from the top, lightest first per cell
        for f in sorted(M.LIQUIDS, key=lambda f: int(M.DENSITY[f])):
            stack += [int(M.DENSITY[f])] * int(world.fluid(f)[y, x])
    return stack == sorted(stack)


def run_to_rest(world, rules="pressure", engine="numba", budget=BUDGET):
    changed = Simulator(world, rules=rules, engine=engine).step(budget)
    quiet = np.nonzero(changed == 0)[0]
    return int(quiet[0]) + 1 if len(quiet) else None


def heads(world, fluid, cols):
    d = int(M.DENSITY[fluid])
    return [d * surface_of(world, fluid, x) + lighter_above(world, fluid, x) for x in cols]


@pytest.mark.parametrize("name,fluid", [("oil_u_tube.txt", M.OIL), ("lava_u_tube.txt", M.LAVA)])
def test_one_liquid_u_tube_ends_level_within_one_unit(name, fluid):
    world = read_level(LEVELS / name)
    before = units(world)
    assert run_to_rest(world) is not None, f"{name}: not at rest within {BUDGET} ticks"
    assert units(world) == before
    s = [surface_of(world, fluid, x) for x in LEFT + RIGHT]
    assert max(s) - min(s) <= 1, s
    assert min(s) > CAP * 2  # both legs stand above the pipe (row 15 of 17)
    still = world.copy()
    assert Simulator(world).step(3).tolist() == [0, 0, 0] and world.same_cells(still)


def test_oil_over_water_u_tube_balances_by_density():
    """At rest the water in the oil leg stands lower than in the open leg by the oil's height
    x 800/1000, within one unit: 1000 a + 800 h_oil == 1000 b within 1000."""
    world = read_level(LEVELS / "oil_over_water_u_tube.txt")
    before = units(world)
    assert run_to_rest(world) is not None
    assert units(world) == before
    assert world.oil[:, RIGHT].sum() == 0  # no oil crossed to the open leg
    h_oil = [int(world.oil[:, x].sum()) for x in LEFT]
    assert min(h_oil) >= 40  # the oil stands five cells deep: a real test of the weight
    hl = heads(world, M.WATER, LEFT)
    hr = heads(world, M.WATER, RIGHT)
    assert max(hl + hr) - min(hl + hr) <= int(M.DENSITY[M.WATER]), (hl, hr)
    a = surface_of(world, M.WATER, LEFT[0])
    b = surface_of(world, M.WATER, RIGHT[0])
    assert abs((b - a) - 0.8 * h_oil[0]) <= 1, (a, b, h_oil)
    assert all(column_layered(world, x) for x in range(world.width))


def test_oil_on_both_legs_lifts_the_lighter_column():
    """Oil on both legs (the target's column is lifted: water goes in under the oil)."""
    rows = ["######", "#....#", "#O##O#", "#O##O#", "#O##~#", "#O##~#", "#~##~#",
            "#~~~~#", "######"]
    world = parse_level("\n".join(rows) + "\n", "<test>")
    before = units(world)
    assert run_to_rest(world) is not None
    assert units(world) == before
    hl, hr = heads(world, M.WATER, [1]), heads(world, M.WATER, [4])
    assert abs(hl[0] - hr[0]) <= int(M.DENSITY[M.WATER]), (hl, hr)
    assert world.oil[:, 4].sum() > 0 and world.oil[:, 1].sum() > 0
    assert surface_of(world, M.WATER, 4) > surface_of(world, M.WATER, 1)
    assert all(column_layered(world, x) for x in range(world.width))


def test_three_liquids_in_a_u_tube_pass_alone():
    """Lava under water under oil (the liquids pass alone: no reactions): the lava balances
    under the weight of both lighter liquids."""
    rows = ["######", "#....#", "#O##.#", "#~##.#", "#~##.#", "#L##L#", "#L##L#",
            "#LLLL#", "######"]
    world = parse_level("\n".join(rows) + "\n", "<test>")
    before = units(world)
    sim = LiquidsOnly(world, rules="pressure")
    for _ in range(BUDGET):
        if sim.step(1)[0] == 0:
            break
    else:
        raise AssertionError("not at rest")
    assert units(world) == before
    hl, hr = heads(world, M.LAVA, [1]), heads(world, M.LAVA, [4])
    assert abs(hl[0] - hr[0]) <= int(M.DENSITY[M.LAVA]), (hl, hr)
    assert surface_of(world, M.LAVA, 4) > surface_of(world, M.LAVA, 1)
    assert all(column_layered(world, x) for x in range(world.width))


@pytest.mark.parametrize("rules", ["level", "classic"])
@pytest.mark.parametrize("name,fluid", [("oil_u_tube.txt", M.OIL), ("lava_u_tube.txt", M.LAVA),
                                        ("oil_over_water_u_tube.txt", M.WATER)])
def test_old_rules_keep_no_pressure(name, fluid, rules):
    world = read_level(LEVELS / name)
    Simulator(world, rules=rules).step(1500)
    tops = [CAP * (world.height - 1 - int(np.nonzero(world.liquid_total()[:, x])[0][0]))
            if world.liquid_total()[:, x].any() else 0 for x in LEFT + RIGHT]
    if fluid == M.WATER:  # the oil leg's water never rises on the other side
        assert surface_of(world, M.WATER, RIGHT[0]) == surface_of(
            read_level(LEVELS / name), M.WATER, RIGHT[0])
    else:
        assert max(tops) - min(tops) >= 4 * CAP, tops


@pytest.mark.parametrize("name", ["oil_u_tube.txt", "lava_u_tube.txt",
                                  "oil_over_water_u_tube.txt"])
def test_python_engine_reaches_the_same_rest(name):
    a, b = read_level(LEVELS / name), read_level(LEVELS / name)
    ca = Simulator(a, engine="numba").step(120)
    cb = Simulator(b, engine="python").step(120)
    assert a.same_cells(b) and ca.tolist() == cb.tolist()


# ---------------------------------------------------------------- properties
@settings(FAST, max_examples=300)
@given(worlds())
def test_every_pass_lowers_the_potential_and_keeps_every_unit(world):
    liq = liquids.liquid_layers(world)
    for _ in range(10):
        pe, before = potential(world), units(world)
        written = PL.pressure_liquids(world.mat, liq, world.flags, M.SOLID, "numba")
        world.validate()
        assert units(world) == before
        if written:
            assert potential(world) < pe
        else:
            assert potential(world) == pe
            break


@settings(FAST, max_examples=150)
@given(worlds(max_w=8, max_h=6))
def test_at_rest_every_resting_body_is_level_within_one_unit(world):
    """The rest claim: once the liquids pass (pressure rules) changes nothing, every body that
    is not falling has its highest source within one unit of its liquid over its lowest
    target (heads weighed by density; naive.pressure_candidates finds them by BFS)."""
    sim = LiquidsOnly(world, rules="pressure")
    for _ in range(4000):
        if sim.step(1)[0] == 0:
            break
    else:
        raise AssertionError("no rest within 4000 ticks")
    g = naive.Layers.from_world(world)
    for f in naive.STACK:
        for src, tgt in naive.pressure_candidates(g, f):
            if src is None or tgt is None:
                continue
            if src[0] - tgt[0] > naive.dens(f):  # only a pair sharing a column cell may stay
                (sx, sy), (tx, ty) = src[1], tgt[1]
                _, stop, _ = naive.head(g, f, sx, sy)
                _, ttop, _ = naive.head(g, f, tx, ty)
                assert sx == tx and stop <= ty and ttop <= sy, (M.FLUID_NAMES[f], src, tgt)


@settings(FAST, max_examples=400)
@given(worlds(max_w=41, max_h=9))
def test_on_water_only_worlds_it_is_the_water_pass(world):
    """No oil, no lava: exactly ``pressure.pass_fresh`` (the water pass), pass after pass."""
    world.oil[...] = 0
    world.lava[...] = 0
    world.flags[...] &= 3
    a, b = world.copy(), world.copy()
    opn = np.zeros(a.water.shape, np.uint8)
    PR.open_mask(a.mat, M.SOLID, opn)
    seg = np.zeros((7, a.height + 1, (a.width + 31) // 32), np.int64)
    for _ in range(6):
        PR.pass_fresh_jit(opn, a.water, a.flags, seg, np.empty((5, 2), np.int64),
                          np.zeros(a.water.shape, np.uint8))
        PL.pressure_liquids(b.mat, liquids.liquid_layers(b), b.flags, M.SOLID, "numba")
        assert a.same_cells(b)


@settings(FAST, max_examples=80)
@given(st.sampled_from([63, 64, 65, 95, 96, 127, 128, 129, 200]), st.integers(1, 5),
       st.integers(0, 2**32 - 1), st.sampled_from([0.0, 0.02, 0.1]),
       st.sampled_from(["numba", "python"]))
def test_wide_rows_runs_over_whole_chunks_match_the_reference(w, h, seed, rock, engine):
    """Rows wider than the 32-cell chunks the pass reads its runs of full cells from: long runs
    (whole chunks full, runs ending on and across chunk edges), broken by rock and by cells
    holding less; pass after pass, the same as the naive reference (tests/naive.py)."""
    rng = np.random.default_rng(seed)
    world = World.empty(w, h, seed=1)
    world.mat[rng.random((h, w)) < rock] = M.ROCK
    open_ = ~world.solid
    main = rng.choice([M.WATER, M.WATER, M.OIL, M.LAVA], (h, 1))  # each row mostly one liquid
    full = open_ & (rng.random((h, w)) < rng.choice([0.5, 0.9, 1.0]))
    for f in M.LIQUIDS:
        world.fluid(f)[:] = np.where(full & (main == f), CAP, 0)
    part = open_ & ~full & (rng.random((h, w)) < 0.7)
    world.fluid(int(rng.choice(M.LIQUIDS)))[part] = rng.integers(1, CAP, (h, w))[part]
    world.validate()
    ref = naive.Layers.from_world(world)
    liq = liquids.liquid_layers(world)
    for t in range(4):
        PL.pressure_liquids(world.mat, liq, world.flags, M.SOLID, engine)
        naive.pressure_liquids_pass(ref)
        assert not first_difference(world, ref), f"pass {t}: {first_difference(world, ref)}"


def test_scratch_grows_when_the_runs_do_not_fit():
    """A checkerboard of full cells: more runs than the first buffer holds."""
    world = parse_level("\n".join(["~#" * 20] * 40) + "\n", "<test>")
    s = PL.Scratch(world.height, world.width)
    cap = s.cap
    PL.pressure_liquids(world.mat, liquids.liquid_layers(world), world.flags, M.SOLID, "numba",
                        s)
    assert s.cap > cap


@pytest.mark.parametrize("engine", ["numba", "python"])
def test_quiet_certificate_skips_at_rest_and_sees_every_edit(engine):
    """At rest the pass is skipped (its quiet copy matches); an edit, reported as every writer
    outside the kernels must (``invalidate``: sleep lasts across calls), makes the next ticks
    exactly what a fresh simulator computes."""
    world = read_level(LEVELS / "oil_u_tube.txt")
    sim = Simulator(world, engine=engine)
    sim.step(200 if engine == "numba" else 60)
    if engine == "numba":
        assert sim.step(2).tolist() == [0, 0]
        assert sim.scratch["pressure_liquids"].quiet is not None
    for x, y in ((14, 3), (4, 12), (15, 8)):
        world.oil[y, x] = 8 - int(world.liquid_total()[y, x]) + int(world.oil[y, x])
        sim.invalidate(x, y, x + 1, y + 1)
        fresh = world.copy()
        a = sim.step(3)
        b = Simulator(fresh, engine=engine).step(3)
        assert world.same_cells(fresh) and a.tolist() == b.tolist()
