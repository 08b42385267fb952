"""Pressure (the default ``pressure`` ruleset, ``simulation/pressure.py``).

Every scene of the issue is a level in ``levels/`` and must end at rest with each connected
body's surface level to within one unit (1 unit = 1/8 cell), mass exact, within 3000 ticks.
``level`` and ``classic`` keep the article's flaw (the same scenes stay far from level).
"""

from __future__ import annotations

from collections import deque
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from inprofundis_tui.bench.scenes import flowing_cave
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import read_level
from inprofundis_tui.simulation.engine import DEFAULT_RULES, RULESETS, Simulator

from test_properties import worlds

LEVELS = Path(__file__).resolve().parents[1] / "levels"
BUDGET = 3000
CAP = M.CAPACITY

#: level -> groups of columns that are one connected body at rest (legs, vessels, shafts).
SCENES = {
    "u_tube.txt": [[4, 5, 14, 15]],
    "vessels.txt": [list(range(3, 11)) + [14, 15, 16, 21]],
    "tall_u_tube.txt": [[4, 5, 7, 8]],
    "pipes.txt": [[2, 3, 4, 5, 16, 17], [22, 23, 24, 25, 26, 29]],
    "reservoir_drain.txt": [list(range(3, 13)) + [20, 21, 22]],
    "waterfall_pool.txt": [list(range(1, 39))],
}


def column_surface(world, x: int) -> int:
    """SPEC section 2 surface height of column x (units above the floor)."""
    wet = np.nonzero(world.water[:, x])[0]
    assert len(wet), f"column {x} is dry"
    top = int(wet[0])
    under = slice(top + 1, world.height)
    assert np.all(world.solid[under, x] | (world.water[under, x] == CAP)), (
        f"column {x}: a cell under the surface is neither solid nor full"
    )
    return CAP * (world.height - 1 - top) + int(world.water[top, x])


def run_to_rest(world, rules: str = "pressure", engine: str = "numba", budget: int = BUDGET):
    changed = Simulator(world, rules=rules, engine=engine).step(budget)
    quiet = np.nonzero(changed == 0)[0]
    return int(quiet[0]) + 1 if len(quiet) else None


def body_spreads(world) -> list[int]:
    """For each body (4-connected full cells), max - min surface over the open, not-full cells
    resting on it (SPEC surface heights; an empty cell over a full one counts as its top).
    Written independently of the kernel: a plain BFS."""
    water = world.water
    solid = world.solid
    h, w = water.shape
    seen = np.zeros((h, w), bool)
    out = []
    for y0, x0 in zip(*np.nonzero(water == CAP)):
        if seen[y0, x0]:
            continue
        seen[y0, x0] = True
        queue = deque([(y0, x0)])
        tops = []
        while queue:
            y, x = queue.popleft()
            if y > 0 and not solid[y - 1, x] and water[y - 1, x] < CAP:
                tops.append(CAP * (h - y) + int(water[y - 1, x]))
            for yy, xx in ((y - 1, x), (y + 1, x), (y, x - 1), (y, x + 1)):
                if 0 <= yy < h and 0 <= xx < w and not seen[yy, xx] and water[yy, xx] == CAP:
                    seen[yy, xx] = True
                    queue.append((yy, xx))
        if tops:
            out.append(max(tops) - min(tops))
    return out


def test_pressure_is_the_default_and_the_old_rules_remain():
    assert DEFAULT_RULES == "pressure"
    assert set(RULESETS) == {"classic", "level", "pressure"}


@pytest.mark.parametrize("name", sorted(SCENES))
def test_scene_ends_at_rest_level_within_one_unit(name, level_check):
    world = read_level(LEVELS / name)
    total = world.total_water()
    rest = run_to_rest(world)
    assert rest is not None, f"{name}: not at rest within {BUDGET} ticks"
    assert world.total_water() == total
    for cols in SCENES[name]:
        s = [column_surface(world, x) for x in cols]
        assert max(s) - min(s) <= 1, (name, cols, s)
    assert all(d <= 1 for d in body_spreads(world)), body_spreads(world)
    assert level_check(world) == []
    before = world.copy()
    assert Simulator(world).step(3).tolist() == [0, 0, 0] and world.same_cells(before)


@pytest.mark.parametrize("rules", ["level", "classic"])
@pytest.mark.parametrize("name", ["u_tube.txt", "vessels.txt", "tall_u_tube.txt"])
def test_old_rules_keep_the_flaw(name, rules):
    """Without pressure the legs end far apart (what the pressure ruleset fixes)."""
    world = read_level(LEVELS / name)
    Simulator(world, rules=rules).step(1500)
    cols = SCENES[name][0]
    heights = [CAP * (world.height - 1 - int(np.nonzero(world.water[:, x])[0][0]))
               if world.water[:, x].any() else 0 for x in cols]
    assert max(heights) - min(heights) >= 4 * CAP, heights


def test_pipes_do_not_siphon():
    """Tank C's outlet rises to a crest above its surface: tank D (below the crest) stays dry."""
    world = read_level(LEVELS / "pipes.txt")
    sim = Simulator(world)
    for _ in range(60):
        sim.step(10)
        assert not world.water[14:20, 32:39].any()
        assert not world.water[5, 30:34].any()  # never over the crest
    assert column_surface(world, 29) == column_surface(world, 24)  # the riser levels with C


def _pool_surface(world, x: int, floor: int = 27) -> int:
    y, h = floor, 0
    while y >= 0 and world.water[y, x] == CAP:
        h += CAP
        y -= 1
    return h + int(world.water[y, x])


def waterfall_mound(world, step):
    """(worst spread in units of the pool's surface outside the stream's column after the
    first splash, tick 120, while the tank above still holds water; the tick it emptied) for
    ``levels/waterfall_pool.txt`` stepped one tick at a time by ``step``."""
    worst = 0
    for t in range(1, 400):
        step(1)
        if world.water[2:10].sum() == 0:
            break
        if t >= 120:
            s = [_pool_surface(world, x) for x in range(1, 39) if x != 12]
            worst = max(worst, max(s) - min(s))
    return worst, t


@pytest.mark.parametrize("rules, limit", [("pressure", CAP), ("level", None)])
def test_waterfall_builds_no_standing_mound(rules, limit):
    """While the stream still falls (the tank is not empty), after the first splash (tick 120)
    the pool's surface stays within one cell's worth (8 units) everywhere but under the stream.
    Without pressure a mound of three cells stands under it at the same time."""
    world = read_level(LEVELS / "waterfall_pool.txt")
    worst, t = waterfall_mound(world, Simulator(world, rules=rules).step)
    assert t > 130, "the stream must still flow after tick 120 for this test to mean anything"
    if limit is None:
        assert worst > 2 * CAP
    else:
        assert worst <= limit, worst


def test_falling_slab_is_not_pushed(grid):
    """A full slab in free fall (open space under it) is left to the ordinary rules."""
    picture = """
        #......#
        #.~~~~.#
        #.~~~~.#
        #......#
        #......#
        #......#
        ########
        """
    a, b = grid(picture), grid(picture)
    Simulator(a, rules="pressure", engine="python").step(2)
    Simulator(b, rules="level", engine="python").step(2)
    assert a.same_cells(b)


def test_u_tube_in_miniature(grid):
    w = grid(
        """
        #~#.#
        #~#.#
        #~#.#
        #...#
        #####
        """
    )
    assert run_to_rest(w, engine="python", budget=200) is not None
    assert column_surface(w, 1) - column_surface(w, 3) in (-1, 0, 1)
    assert w.total_water() == 24


@pytest.mark.parametrize("name", ["u_tube.txt", "tall_u_tube.txt", "pipes.txt",
                                  "reservoir_drain.txt", "vessels.txt"])
def test_numba_equals_python(name):
    a, b = read_level(LEVELS / name), read_level(LEVELS / name)
    ca = Simulator(a, engine="numba").step(120)
    cb = Simulator(b, engine="python").step(120)
    assert ca.tolist() == cb.tolist()
    assert a.state_hash() == b.state_hash()


def _sleep_equal(world, engine, ticks):
    a, b = world.copy(), world.copy()
    ca = Simulator(a, "pressure", engine).step(ticks)
    sb = Simulator(b, "pressure", engine)
    cb = np.concatenate([sb.step(1) for _ in range(ticks)])
    assert a.same_cells(b)
    assert np.array_equal(ca, cb)
    return ca


@pytest.mark.parametrize("size,seed", [((97, 41), 1), pytest.param((130, 64), 2, marks=pytest.mark.needs_jit),
                                       ((33, 9), 3)])
def test_sleeping_with_pressure_matches_full_scan(size, seed):
    _sleep_equal(flowing_cave(*size, seed=seed), "numba", 300)


@pytest.mark.parametrize("name", ["u_tube.txt", "reservoir_drain.txt"])
def test_sleeping_with_pressure_on_levels(name):
    changed = _sleep_equal(read_level(LEVELS / name), "numba", 400)
    assert changed[-1] == 0  # at rest, and the skipped passes stayed exact on the way


def test_sleeping_with_pressure_python():
    _sleep_equal(flowing_cave(60, 20, seed=5), "python", 25)


FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


@settings(FAST, max_examples=200)
@given(worlds())
def test_random_closed_worlds_come_to_rest_level(level_check, world):
    total = world.total_water()
    sim = Simulator(world, rules="pressure", engine="numba")
    changed = sim.step(2000)
    quiet = np.nonzero(changed == 0)[0]
    assert len(quiet), "not at rest within the budget"
    assert (changed[quiet[0]:] == 0).all()
    before = world.copy()
    assert sim.step(1)[0] == 0 and world.same_cells(before)
    assert world.total_water() == total
    assert level_check(world) == []
    assert all(d <= 1 for d in body_spreads(world)), body_spreads(world)


def test_quiet_certificate_between_calls_sees_every_edit():
    """A world at rest skips its first pass on the next call only while it still equals the
    saved quiet state: digging rock or adding water between calls (reported with
    ``invalidate``, as every outside writer must since sleep lasts across calls) is seen."""
    world = read_level(LEVELS / "u_tube.txt")
    sim = Simulator(world)
    assert run_to_rest(world) is not None
    sim.step(2)  # at rest: saves the certificate
    assert sim.step(5).tolist() == [0] * 5
    # Dig a side pocket beside the full pipe (rock -> air): pressure must push into it.
    world.mat[15, 16] = M.AIR
    sim.invalidate(16, 15, 17, 16)
    fresh = world.copy()
    got = sim.step(30)
    want = Simulator(fresh).step(30)
    assert got.tolist() == want.tolist() and world.same_cells(fresh)
    assert got[0] > 0
    # Water added into the right leg (the same rock): seen too.
    sim.step(500)
    world.water[5, 14] = CAP
    sim.invalidate(14, 5, 15, 6)
    fresh = world.copy()
    assert sim.step(40).tolist() == Simulator(fresh).step(40).tolist()
    assert world.same_cells(fresh)


# ------------------------------------------------------------------ the bench's runner and plots
def test_bench_runner_with_default_parameters_is_the_default_ruleset():
    from inprofundis_tui.bench.pressure import ParamSim

    a, b = read_level(LEVELS / "vessels.txt"), read_level(LEVELS / "vessels.txt")
    ca = ParamSim(a, "pressure", 8, 1).step(150)
    cb = Simulator(b).step(150)
    assert ca.tolist() == cb.tolist() and a.same_cells(b)
    c = read_level(LEVELS / "vessels.txt")
    ParamSim(c, "pressure", 8, 4).step(150)  # a pass every 4th tick: a different path
    assert not c.same_cells(b) and c.total_water() == b.total_water()


def test_bench_plots_from_records(tmp_path):
    from inprofundis_tui.bench import pressure as BP

    start = read_level(LEVELS / "tall_u_tube.txt")
    recs = [BP._run("tall_u_tube", "14x30", start, m,
                    lambda w: BP.leg_difference(w, SCENES["tall_u_tube.txt"]), 400, 10, 10.0)
            for m in BP.METHODS[:2]]
    assert recs[0]["difference"] > 100 and recs[1]["difference"] <= 1 and recs[1]["at_rest"]
    text = BP.text_plot(recs)
    assert "tall U-tube" in text and "L=level" in text
    svg = BP.write_svg(recs, tmp_path / "p.svg").read_text()
    assert svg.startswith("<svg") and svg.count("<polyline") == 2
    assert "| tall_u_tube | 14x30 | level |" in BP.format_table(recs)


def test_bench_plot_dir_that_is_a_file_is_refused(tmp_path, cli_error):
    f = tmp_path / "file"
    f.write_text("x")
    cli_error("bench", "--plot", str(f), match="not a directory")


@pytest.mark.parametrize("engine", ["numba", "python"])
def test_tick_pipeline_runs_pressure_too(engine):
    """With other passes on (``force_pipeline``), the water pass is the pressure tick: the same
    world and counts as the water-only loop."""
    a, b = read_level(LEVELS / "u_tube.txt"), read_level(LEVELS / "u_tube.txt")
    ca = Simulator(a, engine=engine).step(90)
    sb = Simulator(b, engine=engine)
    sb.force_pipeline = True
    cb = sb.step(90)
    assert ca.tolist() == cb.tolist() and a.same_cells(b)
    assert ca[-1] == 0 and column_surface(b, 4) == column_surface(b, 14)


def test_tick_pipeline_certificate_sees_edits():
    """The pipeline's pressure tick keeps a quiet certificate across ticks and calls; an edit
    between calls (other passes write water and rock too) is seen, exactly."""
    w = read_level(LEVELS / "u_tube.txt")
    sim = Simulator(w)
    sim.force_pipeline = True
    assert sim.step(120)[-1] == 0
    assert sim.step(5).tolist() == [0] * 5  # certified: passes skipped, still at rest
    w.mat[15, 16] = M.AIR  # dig beside the full pipe
    sim.invalidate(16, 15, 17, 16)  # (sleep lasts across calls: edits are reported)
    fresh = w.copy()
    got = sim.step(40)
    want = Simulator(fresh).step(40)
    assert got.tolist() == want.tolist() and w.same_cells(fresh)
