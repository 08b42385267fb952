"""Sandbox edits and the fluid ledger (no Textual involved)."""

import numpy as np
import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import parse_level
from inprofundis_tui.simulation.engine import Simulator
from inprofundis_tui.game.sandbox import (
    DAM_REACH,
    FLUID_TOOLS,
    PAINT_MATERIALS,
    TOOLS,
    Sandbox,
)

BOX = """\
##########
#@      >#
#        #
#  ~~~   #
#        #
##########
"""

WATER, OIL, GAS = M.WATER, M.OIL, M.GAS


def box():
    return parse_level(BOX)


def test_tools_are_every_level_material_air_and_every_fluid():
    level_mats = {str(M.MATERIALS["name"][m]) for m in M.LEVEL_MATERIALS}
    assert set(PAINT_MATERIALS) | {"air"} == level_mats
    assert "player" not in TOOLS
    assert FLUID_TOOLS == M.FLUID_NAMES
    assert len(set(TOOLS)) == len(TOOLS) == len(level_mats) + M.NFLUID


def test_paint_water_books_added_units():
    w = box()
    sb = Sandbox(w)
    before = w.total_water()
    res = sb.paint(5, 1, 1, "water")
    assert res.cells == 1 and res.water_delta == M.CAPACITY
    assert w.water[1, 5] == M.CAPACITY and w.mat[1, 5] == M.AIR
    assert sb.ledger.added[WATER] == M.CAPACITY and sb.ledger.removed.sum() == 0
    assert w.total_water() == before + M.CAPACITY == sb.expected()[WATER]


@pytest.mark.parametrize("tool", PAINT_MATERIALS)
def test_paint_each_material_into_air(tool):
    w = box()
    sb = Sandbox(w)
    res = sb.paint(5, 2, 1, tool)
    assert res.cells == 1 and w.mat[2, 5] == M.material_id(tool)
    w.validate()
    assert sb.check()


@pytest.mark.parametrize("tool", FLUID_TOOLS)
def test_paint_and_pour_each_fluid_respect_the_capacities(tool):
    w = box()
    f = M.fluid_id(tool)
    gas = bool(M.FLUIDS["gas"][f])
    # a cell with 3 oil and 2 steam already, and a rock cell
    w.oil[2, 5], w.steam[2, 5] = 3, 2
    sb = Sandbox(w)
    sb.pour(5, 2, 1, tool)
    liquids = int(w.water[2, 5]) + int(w.oil[2, 5]) + int(w.lava[2, 5])
    gases = int(w.steam[2, 5]) + int(w.gas[2, 5])
    assert (gases if gas else liquids) == M.CAPACITY  # topped up to its kind's capacity
    assert (liquids if gas else gases) == (3 if gas else 2)  # the other kind untouched
    assert sb.pour(0, 0, 1, tool).cells == 0  # nothing into solids
    res = sb.paint(0, 2, 1, tool)  # painting a fluid opens the wall cell
    assert res.cells == 1 and w.mat[2, 0] == M.AIR and w.fluid(f)[2, 0] == M.CAPACITY
    w.validate()
    assert sb.check() and sb.ledger.added[f] > 0


def test_painting_a_solid_pushes_the_fluid_aside_and_keeps_every_unit():
    w = box()
    w.gas[3, 4] = 5  # gas bubbling in the pool
    units = Sandbox(w).units()
    sb = Sandbox(w)
    res = sb.paint(4, 3, 2, "sand")  # covers the pool's middle and the cells around it
    assert res.cells > 0 and w.mat[3, 4] == M.SAND
    w.validate()
    assert np.array_equal(sb.units(), units)  # nothing destroyed, nothing booked
    assert sb.ledger.added.sum() == sb.ledger.removed.sum() == 0
    # it went up first: the row above the brush holds water now
    assert w.water[1].sum() > 0
    sb.undo()
    assert w.mat[3, 4] == M.AIR and w.water[3, 4] == M.CAPACITY and w.gas[3, 4] == 5
    assert sb.check()


def test_a_solid_that_would_need_more_room_than_there_is_is_refused():
    w = parse_level("#####\n#~~~#\n#~~~#\n#####\n")  # a sealed, full pool
    before = w.copy()
    sb = Sandbox(w)
    res = sb.paint(2, 1, 1, "rock")
    assert res.cells == 0 and "no room" in res.message
    assert w.same_cells(before) and not sb.can_undo()
    # open cells keep the fluid: moss and fire
    assert sb.paint(2, 1, 1, "moss").cells == 1
    assert w.mat[1, 2] == M.MOSS and w.water[1, 2] == M.CAPACITY
    w.validate()


def test_erase_removes_every_fluid_and_books_it():
    w = box()
    w.oil[2, 4], w.gas[2, 4] = 2, 6
    sb = Sandbox(w)
    sb.paint(4, 2, 1, "air")
    assert w.cells[1:6, 2, 4].sum() == 0
    assert sb.ledger.removed[OIL] == 2 and sb.ledger.removed[GAS] == 6
    assert sb.check()


def test_paint_rock_keeps_markers_and_never_covers_the_player():
    w = box()
    w.mat[2, 2] = M.PLAYER
    sb = Sandbox(w)
    sb.paint(1, 1, 3, "rock")
    assert w.mat[1, 1] == M.AIR  # the start stays open
    assert w.mat[2, 2] == M.PLAYER  # the explorer is never painted over
    sb.paint(2, 2, 1, "water")
    assert w.mat[2, 2] == M.PLAYER and w.water[2, 2] == 0
    w.validate()
    assert sb.check()


def test_brush_size_covers_a_round_area_clipped_to_the_world():
    w = box()
    sb = Sandbox(w)
    res = sb.paint(0, 0, 3, "air")  # corner: clipped
    y0, y1, x0, x1, mask = sb.brush_box(0, 0, 3)
    assert (y0, y1, x0, x1) == (0, 3, 0, 3)
    assert res.cells == int((M.SOLID[parse_level(BOX).mat[0:3, 0:3]] * mask).sum())
    assert w.mat[0, 0] == M.AIR


def test_undo_restores_every_layer():
    w = box()
    w.oil[2, 3], w.steam[1, 6], w.lava[4, 3] = 2, 4, 8
    w.flags[3, 3:6] = 3
    w.timer[2, 5] = 9
    original = w.copy()
    sb = Sandbox(w)
    for tool in TOOLS:  # every tool over the same cells, one undo step each
        sb.paint(4, 3, 3, tool)
        w.validate()
    assert sb.check()
    for _ in TOOLS:
        sb.undo()
    assert w.same_cells(original)  # mat, every fluid, flags and timer
    assert sb.check()
    assert sb.undo().message == "nothing to undo"


def test_stroke_groups_edits_into_one_undo():
    w = box()
    original = w.copy()
    sb = Sandbox(w)
    sb.begin_stroke()
    for x in range(2, 8):
        sb.paint(x, 2, 1, "rock")
    sb.end_stroke()
    sb.paint(2, 4, 1, "rock")  # a separate edit
    sb.undo()
    assert w.mat[4, 2] == M.AIR and w.mat[2, 5] == M.ROCK
    sb.undo()
    assert w.same_cells(original)


def test_pour_fills_open_cells_only():
    w = box()
    sb = Sandbox(w)
    sb.pour(1, 4, 2)
    assert (w.water[M.SOLID[w.mat] == 1] == 0).all()
    assert w.water[4, 1] == M.CAPACITY
    assert sb.check()


def test_open_dam_cuts_the_wall_run_through_the_cursor():
    level = parse_level("""\
#########
#~~~#   #
#~~~#   #
#########
""")
    sb = Sandbox(level)
    assert sb.open_dam(2, 1, 1).cells == 0  # not on a wall
    res = sb.open_dam(4, 1, 1)
    assert res.cells == 1 and level.mat[1, 4] == M.AIR and level.mat[2, 4] == M.ROCK
    # the outer wall run is cut at most DAM_REACH cells each way
    wide = parse_level("#" * (3 * DAM_REACH) + "\n" + " " * (3 * DAM_REACH) + "\n")
    res = Sandbox(wide).open_dam(DAM_REACH + 5, 0, 1)
    assert res.cells == 2 * DAM_REACH + 1


def _valid(w) -> bool:
    try:
        w.validate()
    except ValueError:
        return False
    return True


@pytest.mark.parametrize("with_sim", [False, True], ids=["edits", "edits+ticks"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_ledger_invariant_holds_through_simulation_and_edits(seed, with_sim):
    """Every tool, pours of every fluid, dams and undos (between ticks): for every fluid,
    units == start + added - removed + created - destroyed (the simulator's reactions).

    Without ticks every edit must keep the world valid.  With ticks the world's validity is
    the kernels' business (on a branch without the liquids pass, the water kernel ignores
    oil and lava), so it is checked only while the kernels kept it."""
    rng = np.random.Generator(np.random.PCG64(seed))
    w = box()
    sim = Simulator(w)
    # (edits are reported, as the app's clock does: the simulator's sleep lasts across calls)
    sb = Sandbox(w, reactions=sim.ledger, on_write=sim.invalidate_cells)
    valid = True
    for _ in range(40):
        x, y = int(rng.integers(0, w.width)), int(rng.integers(0, w.height))
        op = rng.integers(0, 5)
        if op == 0:
            sb.paint(x, y, int(rng.integers(1, 4)), TOOLS[rng.integers(0, len(TOOLS))])
        elif op == 1:
            sb.pour(x, y, 2, FLUID_TOOLS[rng.integers(0, len(FLUID_TOOLS))])
        elif op == 2:
            sb.open_dam(x, y, 1)
        elif op == 3:
            sb.undo()
        if valid:
            w.validate()  # the edit kept every invariant
        if with_sim:
            sim.step(int(rng.integers(1, 5)))
            valid = _valid(w)
        assert np.array_equal(sb.units(), sb.expected())
    assert w.units() == dict(zip(M.FLUID_NAMES, sb.units().tolist()))
    if with_sim:  # painted fire, lava and fuel did react: the check covered the reactions too
        assert sim.ledger.any()


def test_a_solid_painted_deep_in_a_lake_raises_its_surface():
    """The displaced water rises through the full pool to the surface (not into the depths)."""
    from inprofundis_tui.core.world import World

    w = World.empty(60, 40)
    w.water[20:, :] = M.CAPACITY  # a deep lake under air
    sb = Sandbox(w)
    res = sb.paint(30, 34, 8, "boulder")
    assert res.cells > 0 and w.mat[34, 30] == M.BOULDER
    w.validate()
    assert sb.check() and sb.ledger.added.sum() == sb.ledger.removed.sum() == 0
    covered = int((w.mat == M.BOULDER).sum())
    # the pool below was full: every displaced unit is now above its old surface
    assert int(w.water[:20].sum()) == covered * M.CAPACITY
    assert w.water[:15].sum() == 0  # it stays near the surface, just above row 20
