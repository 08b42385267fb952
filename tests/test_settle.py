"""The pre-settling warm-up (generation/settle.py, generation/quickwater.py, progress)."""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import format_level, parse_level, read_level, write_level
from inprofundis_tui.core.world import World
from inprofundis_tui.generation.progress import Progress, TerminalProgress
from inprofundis_tui.generation.quickwater import quick_settle
from inprofundis_tui.generation.settle import (
    make_cave,
    settle_fast,
    settle_ticks,
    settle_until_rest,
)
from inprofundis_tui.simulation.engine import Simulator

from conftest import LEVEL_PATHS, WATER_LEVEL_PATHS, rest_violations

FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def worlds(draw, max_w: int = 24, max_h: int = 16):
    """Random worlds with cave-like rock (blobs and ledges) and water anywhere open."""
    w = draw(st.integers(1, max_w))
    h = draw(st.integers(1, max_h))
    n = w * h
    rock_share = draw(st.sampled_from([0.0, 0.15, 0.3, 0.5, 0.7]))
    wet_share = draw(st.sampled_from([0.05, 0.2, 0.5, 1.0]))
    rolls = np.array(draw(st.lists(st.integers(0, 999), min_size=n, max_size=n))).reshape(h, w)
    levels = np.array(draw(st.lists(st.integers(1, 8), min_size=n, max_size=n))).reshape(h, w)
    world = World.empty(w, h, seed=draw(st.integers(0, 2**32 - 1)))
    world.tick = draw(st.integers(0, 10_000))
    rock = rolls < rock_share * 1000
    if draw(st.booleans()) and h > 2:  # horizontal shelves make basins, spills and U-tubes
        rock[draw(st.integers(1, h - 1))] |= rolls[0] % 3 != 0
    world.mat[:] = np.where(rock, M.ROCK, M.AIR)
    wet = ~rock & ((rolls % 997) < wet_share * 997)
    world.water[:] = np.where(wet, levels, 0)
    return world


# ----------------------------------------------------------------------- fast settle
@settings(FAST, max_examples=400)
@given(worlds())
def test_quick_settle_conserves_mass_and_is_at_rest(world):
    total = world.total_water()
    mat = world.mat.copy()
    diag = quick_settle(world)
    assert diag["leftover"] == 0 and diag["anomalies"] == 0, diag
    assert world.total_water() == total
    assert np.array_equal(world.mat, mat)
    world.validate()
    assert rest_violations(world) == []
    # At rest whatever the tick (the hash) and with the flags a loaded file has (all clear).
    assert Simulator(world).step(1)[0] == 0
    world.flags[:] = 0
    world.tick = 0
    assert Simulator(world).step(1)[0] == 0


@settings(FAST, max_examples=150)
@given(worlds())
def test_settle_fast_report(world):
    total = world.total_water()
    report = settle_fast(world)
    assert report.method == "fast" and report.placed
    assert report.at_rest and report.rest_tick == 1 and report.stopped == "rest"
    assert report.water == total == world.total_water()


def test_fast_settle_levels_both_legs_of_a_u_tube(grid):
    # 56 units start in the narrow left leg.  The pipe (5 cells, 40 units) fills, and the other
    # 16 rise in BOTH legs together -- 4 cells, 4 units each -- as pressure would have it.
    world = grid(
        """
        #~#...#
        #~#...#
        #~#...#
        #~#...#
        #~#...#
        #~#...#
        #~#...#
        #.....#
        #######
        """
    )
    settle_fast(world)
    assert world.total_water() == 56
    assert world.water[7, 1:6].tolist() == [8] * 5
    assert world.water[6].tolist() == [0, 4, 0, 4, 4, 4, 0]
    assert world.water[:6].sum() == 0
    assert rest_violations(world) == []


def test_fast_settle_fills_a_ledge_basin_then_spills_over_its_lip(grid):
    world = grid(
        """
        ..~~~~~~..
        ..........
        .#....#...
        .######...
        ..........
        ..........
        ##########
        """
    )
    total = world.total_water()  # 48 units: the basin on the ledge holds 4 cells x 8 = 32
    settle_fast(world)
    assert world.total_water() == total
    assert world.water[2, 2:6].tolist() == [8, 8, 8, 8]  # the ledge basin, full
    assert world.water[1].sum() == 0  # nothing piles above the lip
    assert world.water[5].sum() == 16  # the rest spilled to the floor, spread level
    assert np.ptp(world.water[5]) <= 1
    assert rest_violations(world) == []


@pytest.mark.parametrize("path", WATER_LEVEL_PATHS, ids=lambda p: p.stem)
def test_fast_settle_brings_every_shipped_level_to_rest(path):
    world = read_level(path)
    total = world.total_water()
    report = settle_fast(world)
    assert report.at_rest and report.rest_tick == 1
    assert world.total_water() == total
    assert rest_violations(world) == []


# ----------------------------------------------------------------------- tick methods
def test_settle_ticks_runs_exactly_n_ticks_like_the_simulator(grid):
    picture = """
        #..~~..#
        #......#
        #..##..#
        ########
        """
    a, b = grid(picture, seed=5), grid(picture, seed=5)
    report = settle_ticks(a, 7)
    changed = Simulator(b).step(7)
    assert report.method == "ticks" and report.ticks == 7 and a.tick == 7
    assert a.same_cells(b)
    assert report.changed_last == changed[-1]
    assert report.at_rest == (changed[-1] == 0)
    assert report.water == 16


def test_settle_until_rest_stops_at_the_first_quiet_tick(grid):
    picture = """
        #~~~....#
        #~~~....#
        #.......#
        #########
        """
    world = grid(picture, seed=3)
    report = settle_until_rest(world)
    assert report.at_rest and report.stopped == "rest"
    # Replay tick by tick: the first tick that changed nothing is the reported one.
    replay = grid(picture, seed=3)
    counts = Simulator(replay).step(report.ticks)
    assert int(np.nonzero(counts == 0)[0][0]) + 1 == report.rest_tick
    assert Simulator(world).step(1)[0] == 0


def test_settle_until_rest_respects_a_tick_budget(grid):
    world = grid(
        """
        #~~~~~~~~.........#
        #.................#
        ###################
        """
    )
    report = settle_until_rest(world, max_ticks=2)
    assert report.ticks == 2 and report.stopped == "ticks" and not report.at_rest
    assert world.tick == 2


def test_settle_until_rest_respects_a_time_budget(grid):
    world = grid("#~~~~....#\n#........#\n##########")
    report = settle_until_rest(world, max_seconds=0)
    assert report.ticks == 0 and report.stopped == "seconds" and not report.at_rest


@pytest.mark.parametrize("bad", [dict(max_ticks=-1), dict(max_seconds=-0.5)])
def test_negative_budgets_are_refused(grid, bad):
    with pytest.raises(ValueError):
        settle_until_rest(grid("#~.#\n####"), **bad)


# ----------------------------------------------------------------------- make_cave + file
def test_a_settled_cave_file_is_at_rest_when_loaded(tmp_path):
    world = make_cave(4, 120, 40)
    assert world.tick == 0 and not world.flags.any()
    assert world.meta["settle"]["at_rest"]
    path = tmp_path / "cave.txt"
    write_level(world, path)
    loaded = read_level(path)
    assert loaded.tick == 0
    assert loaded.same_cells(world)
    assert loaded.start == world.start and loaded.exit == world.exit
    assert Simulator(loaded).step(1)[0] == 0  # one more tick changes nothing
    assert rest_violations(loaded) == []


def test_make_cave_without_settle_is_the_raw_generated_cave():
    from inprofundis_tui.generation.caves import generate_cave

    raw = make_cave(9, 80, 24, settle=False)
    assert raw.same_cells(generate_cave(9, 80, 24))
    assert "settle" not in raw.meta


# ----------------------------------------------------------------------- progress
def test_progress_callable_receives_progress_objects():
    seen: list[Progress] = []
    world = make_cave(2, 100, 40, progress=seen.append)
    assert seen and all(isinstance(p, Progress) for p in seen)
    phases = [p.phase for p in seen]
    assert phases[0].startswith("generate")
    assert "place water" in phases and phases[-1] == "settling"
    assert seen[-1].ticks == world.meta["settle"]["ticks"] and seen[-1].changed == 0
    assert all(b.elapsed >= a.elapsed for a, b in zip(seen, seen[1:]))


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_terminal_progress_is_silent_for_short_runs():
    stream = _Tty()
    with TerminalProgress(stream) as p:
        p(Progress("settling", ticks=3, changed=10, elapsed=0.01))
    assert stream.getvalue() == ""


def test_terminal_progress_draws_ticks_changes_and_eta_after_the_delay():
    stream = _Tty()
    with TerminalProgress(stream, delay=0.0) as p:
        p(Progress("settling", ticks=40, changed=123, elapsed=1.0, eta=5.0, fraction=0.5))
    text = stream.getvalue()
    assert "settling" in text and "ticks 40" in text and "changing 123" in text
    assert "ETA" in text and "[##########..........]" in text
    assert text.endswith("\r\x1b[2K")  # the line is cleared when done


def test_level_text_round_trip_of_a_settled_cave_keeps_markers():
    world = make_cave(11, 80, 24)
    back = parse_level(format_level(world), "<mem>")
    assert back.same_cells(world) and back.start == world.start and back.exit == world.exit


# ----------------------------------------------------------------------- the bench table
def test_warmup_table_measures_every_method(monkeypatch):
    from inprofundis_tui.bench import warmup

    monkeypatch.setattr(warmup, "QUICK_SIZES", ((96, 32),))
    records = warmup.warmup_table(quick=True)
    assert {r["method"] for r in records} == {"ticks", "until_rest", "fast"}
    assert len({r["water"] for r in records}) == 1  # every method keeps the water exactly
    reference = next(r for r in records if r["method"] == "until_rest" and r["budget"] == "none")
    assert reference["changing"] == 0 and reference["misplaced"] == 0 and reference["at_rest"]
    fast = next(r for r in records if r["method"] == "fast" and r["budget"] == "none")
    assert fast["at_rest"] and fast["changing"] == 0 and fast["rest_tick"] == 1
    few = next(r for r in records if r["method"] == "ticks" and r["budget"] == "10 ticks")
    assert few["ticks"] == 10 and few["changing"] > 0 and few["misplaced"] > 0
    table = warmup.format_table(records)
    assert table.count("\n") == len(records) + 1 and "96x32" in table
