"""Sandbox edits and the water ledger (no Textual involved)."""

import numpy as np
import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import parse_level
from inprofundis_tui.simulation.engine import Simulator
from inprofundis_tui.game.sandbox import DAM_REACH, Sandbox

BOX = """\
##########
#@      >#
#        #
#  ~~~   #
#        #
##########
"""


def box():
    return parse_level(BOX)


def test_paint_water_books_added_units():
    w = box()
    sb = Sandbox(w)
    before = w.total_water()
    res = sb.paint(5, 1, 1, "water")
    assert res.cells == 1 and res.water_delta == M.CAPACITY
    assert w.water[1, 5] == M.CAPACITY and w.mat[1, 5] == M.AIR
    assert sb.ledger.added == M.CAPACITY and sb.ledger.removed == 0
    assert w.total_water() == before + M.CAPACITY == sb.ledger.expected


def test_paint_rock_over_water_books_removed_units_and_keeps_markers():
    w = box()
    sb = Sandbox(w)
    sb.paint(4, 3, 1, "rock")
    assert w.mat[3, 4] == M.ROCK and w.water[3, 4] == 0
    assert sb.ledger.removed == M.CAPACITY
    # a big rock brush over the start leaves the start cell open
    sb.paint(1, 1, 3, "rock")
    assert w.mat[1, 1] == M.AIR
    assert sb.check()


def test_brush_size_covers_a_round_area_clipped_to_the_world():
    w = box()
    sb = Sandbox(w)
    res = sb.paint(0, 0, 3, "air")  # corner: clipped
    y0, y1, x0, x1, mask = sb.brush_box(0, 0, 3)
    assert (y0, y1, x0, x1) == (0, 3, 0, 3)
    assert res.cells == int((M.SOLID[parse_level(BOX).mat[0:3, 0:3]] * mask).sum()) - 0
    assert w.mat[0, 0] == M.AIR


def test_erase_and_undo_restore_cells_and_ledger_stays_true():
    w = box()
    original = w.copy()
    sb = Sandbox(w)
    sb.paint(4, 3, 2, "air")  # erase some of the pool
    assert w.total_water() < original.total_water()
    sb.undo()
    assert w.same_cells(original)
    assert sb.check() and sb.ledger.added == sb.ledger.removed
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


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_ledger_invariant_holds_through_simulation_and_edits(seed):
    rng = np.random.Generator(np.random.PCG64(seed))
    w = box()
    sb = Sandbox(w)
    sim = Simulator(w)
    for _ in range(30):
        x, y = int(rng.integers(0, w.width)), int(rng.integers(0, w.height))
        op = rng.integers(0, 5)
        if op == 0:
            sb.paint(x, y, int(rng.integers(1, 4)), ["rock", "air", "water", "dirt"][rng.integers(0, 4)])
        elif op == 1:
            sb.pour(x, y, 2)
        elif op == 2:
            sb.open_dam(x, y, 1)
        elif op == 3:
            sb.undo()
        sim.step(int(rng.integers(1, 5)))
        w.validate()
        assert w.total_water() == sb.ledger.expected
