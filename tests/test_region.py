"""Region mode (simulation/region.py): the view plus a margin simulated, the rest frozen."""

from __future__ import annotations

import numpy as np
import pytest

from inprofundis_tui.bench.warmup import misplaced_units
from inprofundis_tui.generation.caves import generate_cave
from inprofundis_tui.generation.settle import settle_fast
from inprofundis_tui.simulation.engine import RULESETS, Simulator
from inprofundis_tui.simulation.region import (
    ALIGN_X,
    ALIGN_Y,
    Rect,
    RegionSimulator,
    region_for,
    stale_boxes,
)

W, H = 160, 80


@pytest.fixture(scope="module")
def cave():
    return generate_cave(3, W, H)  # water released, not settled: it flows


def _path(rng, n):
    """A random walk of views (x, y, w, h), some partly outside the world, with step sizes."""
    x, y = 40, 20
    out = []
    for _ in range(n):
        x += int(rng.integers(-12, 13))
        y += int(rng.integers(-6, 7))
        out.append(((x, y, 48, 24), int(rng.integers(1, 6))))
    return out


def _run_path(world, path, margin, strategy, engine="numba", check=None):
    rs = RegionSimulator(world, margin=margin, catch_up=strategy, catch_ticks=30,
                         settle=settle_fast, engine=engine)
    for view, n in path:
        rs.set_view(*view)
        before = world.cells.copy()
        rs.stamp_before = rs.stamp.copy()
        rs.tick_before = world.tick
        r = rs.region
        k = len(rs.catchups)
        rs.step(n)
        rs.step_boxes = [Rect(*c["box"]) for c in rs.catchups[k:]]
        if check is not None:
            check(before, r, rs)
    return rs


@pytest.mark.parametrize("rules", RULESETS)
def test_region_over_the_whole_world_is_the_full_simulation(cave, rules):
    full = cave.copy()
    reg = cave.copy()
    rs = RegionSimulator(reg, margin=0, rules=rules)
    rs.set_view(0, 0, W, H)
    assert rs.region == Rect(0, 0, W, H)
    sim = Simulator(full, rules=rules)
    for n in (1, 7, 1, 30, 2):
        c_full = sim.step(n)
        c_reg = rs.step(n)
        assert np.array_equal(c_full, c_reg)
        assert reg.same_cells(full) and reg.tick == full.tick
    assert rs.catchups == []


def test_margin_covering_the_world_has_no_error_and_small_margins_do(cave):
    full = cave.copy()
    Simulator(full).step(120)
    errors = {}
    for margin in (0, 8, max(W, H)):
        w = cave.copy()
        rs = RegionSimulator(w, margin=margin)
        rs.set_view(56, 28, 48, 24)
        rs.step(120)
        errors[margin] = misplaced_units(w.water, full.water)
    assert errors[max(W, H)] == 0
    assert errors[0] > 0  # a flowing cave frozen outside a small region differs
    assert errors[0] >= errors[8]


@pytest.mark.parametrize("strategy", ["none", "ticks", "settle", "auto"])
def test_mass_exact_frozen_part_untouched_world_valid(cave, strategy):
    total = cave.total_water()

    def check(before, r, rs):
        w = rs.world
        assert w.total_water() == total
        w.validate()
        # Outside this step's region and its catch-up boxes nothing changed.
        mask = np.ones((H, W), bool)
        for b in [r] + rs.step_boxes:
            mask[b.y0:b.y1, b.x0:b.x1] = False
        for b in rs.step_boxes:  # a catch-up only rewrites tiles that were behind
            ty = slice(b.y0 // ALIGN_Y, -(-b.y1 // ALIGN_Y))
            tx = slice(b.x0 // ALIGN_X, -(-b.x1 // ALIGN_X))
            assert (rs.stamp_before[ty, tx] < rs.tick_before).all()
        assert np.array_equal(w.cells[:, mask], before[:, mask])

    path = _path(np.random.default_rng(5), 40)
    rs = _run_path(cave.copy(), path, 8, strategy, check=check)
    assert len(rs.catchups) > 0
    if strategy != "none":
        assert all(c["strategy"] in ("ticks", "settle") for c in rs.catchups)
    assert not rs.total_ledger().any()  # water only: no reaction made or used up fluid


@pytest.mark.needs_jit
def test_moving_view_is_deterministic_and_engines_agree(cave):
    path = _path(np.random.default_rng(11), 25)
    a = cave.copy()
    b = cave.copy()
    _run_path(a, path, 8, "ticks")
    _run_path(b, path, 8, "ticks")
    assert a.same_cells(b)
    assert not a.same_cells(cave)
    small = generate_cave(4, 80, 24)
    p = [((x, 4, 24, 12), 2) for x in range(0, 60, 6)]
    c, d = small.copy(), small.copy()
    _run_path(c, p, 4, "auto")
    _run_path(d, p, 4, "auto", engine="python")
    assert c.same_cells(d)


def test_catch_up_runs_on_what_comes_into_view(cave):
    w = cave.copy()
    rs = RegionSimulator(w, margin=0, catch_up="ticks", catch_ticks=10, catch_margin=0)
    rs.set_view(0, 0, 64, 32)
    rs.step(20)
    rs.set_view(32, 0, 64, 32)  # 32 new columns come into view, 20 ticks behind
    rs.step(1)
    assert [c["box"] for c in rs.catchups] == [(64, 0, 96, 32)]
    assert rs.catchups[0]["lag"] == 20 and rs.catchups[0]["ticks"] == 10
    # Only the region is current; the columns left behind (0..32) are 1 tick behind now.
    assert rs.stale_tiles() == rs.stamp.size - (64 // ALIGN_X) * (32 // ALIGN_Y)
    # Grown by catch_margin over tiles that are stale too, never over current ones nor past
    # the world's edge: region 40..104, stale 96..104, grown right to 120 and down to 48.
    rs.catch_margin = 16
    rs.set_view(40, 0, 64, 32)
    rs.step(1)
    assert rs.catchups[-1]["box"] == (96, 0, 120, 48)
    # Back left: 0..40 is behind (0..32 by 21 ticks, 32..40 by 1), 40..56 is current.
    rs.set_view(0, 0, 64, 32)
    rs.step(1)
    assert rs.catchups[-1]["box"] == (0, 0, 40, 48)


def test_region_alignment_and_clipping():
    assert region_for(100, 50, (13, 7, 10, 10), 0) == Rect(8, 6, 24, 18)
    assert region_for(100, 50, (-20, -20, 30, 30), 4) == Rect(0, 0, 16, 14)
    assert region_for(100, 50, (90, 45, 30, 30), 4) == Rect(80, 40, 100, 50)
    assert region_for(100, 50, (300, 300, 5, 5), 0).empty()
    r = region_for(1024, 512, (412, 227, 200, 60), 16)
    assert r.x0 % ALIGN_X == 0 and r.y0 % ALIGN_Y == 0


def test_stale_boxes_cover_exactly_the_stale_tiles():
    rng = np.random.default_rng(2)
    for _ in range(200):
        th, tw = int(rng.integers(1, 9)), int(rng.integers(1, 9))
        stale = np.ones((th, tw), bool)
        y0, x0 = int(rng.integers(0, th + 1)), int(rng.integers(0, tw + 1))
        y1, x1 = int(rng.integers(y0, th + 1)), int(rng.integers(x0, tw + 1))
        stale[y0:y1, x0:x1] = False
        cover = np.zeros_like(stale, int)
        for a, b, c, d in stale_boxes(stale):
            cover[a:c, b:d] += 1
        assert np.array_equal(cover, stale.astype(int))
    for _ in range(200):  # any mask: the boxes cover exactly the stale tiles, once each
        stale = rng.random((int(rng.integers(1, 9)), int(rng.integers(1, 9)))) < 0.5
        cover = np.zeros_like(stale, int)
        for a, b, c, d in stale_boxes(stale):
            cover[a:c, b:d] += 1
        assert np.array_equal(cover, stale.astype(int))


def test_bad_arguments():
    w = generate_cave(1, 80, 24)
    with pytest.raises(ValueError):
        RegionSimulator(w, catch_up="sometimes")
    with pytest.raises(ValueError):
        RegionSimulator(w, catch_up="settle")  # needs settle=
    with pytest.raises(ValueError):
        RegionSimulator(w, rules="nope")


@pytest.mark.needs_jit
def test_bench_table_plot_and_svg(tmp_path):
    import xml.dom.minidom

    from inprofundis_tui.bench import region as B

    cases = [("flowing", 256, 128, 20, "moving", B.MOVING), ("settled", 256, 128, 10, "static",
                                                             B.STATIC)]
    records = B.region_table(cases=cases)
    # Per case: the frozen row, then one row per strategy and margin.
    assert len(records) == 2 + len(B.MARGINS) * (len(B.MOVING) + len(B.STATIC))
    for r in records:
        assert 0 <= r["misplaced_view"] <= r["misplaced_world"]
        if r["margin"] is not None:
            assert r["ms_tick"] > 0 and r["catchups"] >= 0
    moving = [r for r in records if r["path"] == "moving" and r["margin"] is not None]
    assert {r["strategy"] for r in moving} == {label for label, _, _ in B.MOVING}
    assert all(r["catchups"] > 0 for r in moving if r["margin"] == 0)  # moved onto frozen tiles
    text = B.format_table(records)
    assert text.count("\n| ") == len(records)  # a row per record after the header and rule
    assert "m= 64" in text
    svg = B.write_svg(tmp_path / "region.svg", records)
    doc = xml.dom.minidom.parse(svg)
    assert len(doc.getElementsByTagName("polyline")) == len(B.MOVING) + len(B.STATIC)


@pytest.mark.needs_jit
def test_runner_region_mode_on_steps_only_the_view():
    from inprofundis_tui.game.clock import REGION_MARGIN, SimRunner

    world = generate_cave(3, W, H)
    r = SimRunner(world, threaded=False, region="on")
    assert r.region_parts((0, 0, 40, 20)) == [f"simulating view \u00b1 {REGION_MARGIN}"]
    before = world.cells.copy()
    total = world.total_water()
    r.step_now(30)
    reg = r.regional.region
    mask = np.ones((H, W), bool)
    mask[reg.y0:reg.y1, reg.x0:reg.x1] = False
    assert np.array_equal(world.cells[:, mask], before[:, mask])
    assert world.tick == 30 and world.total_water() == total
    assert not world.same_cells(generate_cave(3, W, H))  # the region did run


@pytest.mark.needs_jit
def test_runner_switches_to_region_mode_when_the_world_does_not_fit_the_rate():
    from inprofundis_tui.game.clock import REGION_SAMPLES, REGION_SHARE, SimRunner

    r = SimRunner(generate_cave(3, W, H), threaded=False, rate=30)
    assert r.region_parts((0, 0, 40, 20)) == []
    fits = 0.5 * REGION_SHARE / 30
    for _ in range(REGION_SAMPLES):
        r._judge(fits)  # what the clock thread does after each batch, with its measured cost
    assert not r.region_active
    for _ in range(20):
        r._judge(4 * REGION_SHARE / 30)  # the whole world takes 4x its share: too big
    assert r.region_active and r.region_parts((0, 0, 40, 20)) != []
    r.step_now(3)
    assert r.regional.catchups == []  # switching on marked the whole world current
    r.set_rate(1)  # the last measured cost fits one tick a second: the whole world again
    assert not r.region_active and r.region_label == ""
    off = SimRunner(generate_cave(3, W, H), threaded=False, region="off")
    for _ in range(20):
        off._judge(1.0)
    assert not off.region_active


@pytest.mark.parametrize("strategy", ["ticks", "settle"])
@pytest.mark.parametrize("name", ["lava_fall", "torch_gas", "wood_bridge"])
def test_every_phenomenon_in_region_mode_keeps_each_fluids_ledger(name, strategy):
    """Levels with fire, lava, gas and growth (the tick pipeline, not the water-only path):
    the whole-world region is the full simulation, ledger included; a small moving region
    keeps every fluid's books exact (start + created - destroyed == end) and the world valid."""
    from pathlib import Path

    from inprofundis_tui.core.levelfile import read_level

    level = read_level(Path(__file__).resolve().parents[1] / "levels" / f"{name}.txt")
    full, reg = level.copy(), level.copy()
    sim = Simulator(full)
    rs = RegionSimulator(reg, margin=0)
    rs.set_view(0, 0, level.width, level.height)
    for n in (1, 5, 20):
        sim.step(n)
        rs.step(n)
    assert reg.same_cells(full)
    assert np.array_equal(rs.total_ledger(), sim.ledger)
    w = level.copy()
    start = w.units()
    rs = RegionSimulator(w, margin=2, catch_up=strategy, catch_ticks=8, settle=settle_fast)
    for k in range(30):
        rs.set_view(k % max(level.width - 8, 1), 1, 12, 6)
        rs.step(2)
        w.validate()
        made = rs.total_ledger()
        end = w.units()
        for f, fname in enumerate(start):
            assert start[fname] + made[f, 0] - made[f, 1] == end[fname], fname
