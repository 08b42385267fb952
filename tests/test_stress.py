"""``inprofundis stress`` and the per-tick invariant checks behind it."""

from __future__ import annotations

import itertools
import json
import re

import numba
import numpy as np
import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation import invariants as I
from inprofundis_tui.simulation import stress as S
from inprofundis_tui.simulation import stress_materials as SM
from inprofundis_tui.simulation.engine import RULESETS
from inprofundis_tui.simulation.invariants import CheckedSimulator


def test_short_stress_run_passes(cli):
    if numba.config.DISABLE_JIT:  # coverage run: plain-Python kernels, big worlds take hours
        summary = S.stress(2, seed=5, kinds=("tiny",))
    else:
        rc, out, err = cli("stress", "--seconds", "2", "--seed", "5")
        assert rc == 0, (out, err)
        summary = json.loads(out)
    assert summary["violations"] == 0 and summary["first_violation"] is None
    assert summary["fault"] is None
    # Every world of the rotation so far was run; both rulesets, every kind of shape.
    assert summary["worlds"] >= 8
    assert set(summary["worlds_by_rules"]) == set(RULESETS)
    assert sum(summary["cell_ticks_by_layout"].values()) == summary["cell_ticks"]
    assert summary["rerun_cell_ticks"] == summary["cell_ticks"]  # every world was rerun
    assert summary["rest"]["worlds"] >= 1 and summary["rest"]["budget_share_max"] <= 1


def test_injected_fault_is_reported_and_exits_1(cli):
    rc, out, err = cli("stress", "--seconds", "0", "--inject-fault")
    assert rc == 1, (out, err)
    summary = json.loads(out)
    fault, first = summary["fault"], summary["first_violation"]
    assert summary["violations"] == 1  # the faulty world stops at its first violation
    assert first["check"] == "ledger"
    assert first["world"]["index"] == fault["world"]
    assert first["tick"] == fault["tick"]
    spec = S.world_spec(0, fault["world"])
    units = int(S.make_world(spec).water.sum())
    assert first["detail"] == f"got {units + 1}, want {units}"
    assert first["world"]["seed"] == spec.seed
    assert [first["world"]["width"], first["world"]["height"]] == [spec.width, spec.height]


@pytest.mark.parametrize("argv", [["--seconds", "-1"], ["--seconds", "abc"], ["--seed", "-3"],
                                  ["--seconds", "nan"]])
def test_bad_arguments(cli_error, argv):
    cli_error("stress", *argv, match=r"--(seconds|seed)")


def test_worlds_are_a_pure_function_of_seed_and_index():
    for i in range(24):
        a, b = S.world_spec(7, i), S.world_spec(7, i)
        assert a == b
        assert S.make_world(a).state_hash() == S.make_world(b).state_hash()
    assert S.world_spec(7, 3) != S.world_spec(8, 3)


def test_rotation_meets_the_awkward_shapes_early():
    specs = [S.world_spec(0, i) for i in range(len(S.KINDS) * 8 * len(RULESETS))]
    shapes = {(s.width, s.height) for s in specs}
    assert (1, 1) in shapes
    assert any(w == 1 and h > 1 for w, h in shapes) and any(h == 1 and w > 1 for w, h in shapes)
    assert any(w % 8 for w, h in shapes if w > 32)
    combos = {(s.kind, s.layout, s.rules) for s in specs}
    for kind in ("tiny", "small", "big"):
        assert {(lay, r) for k, lay, r in combos if k == kind} == {
            (lay, r) for lay in S.LAYOUTS for r in RULESETS}
    for kind in S.MATERIAL_KINDS:  # every material layout on every ruleset, at every size
        assert {(lay, r) for k, lay, r in combos if k == kind} == {
            (lay, r) for lay in S.MATERIAL_LAYOUTS for r in RULESETS}
    shapes = {(s.width, s.height) for s in specs if s.kind == "mtiny"}
    assert (1, 1) in shapes
    assert any(w == 1 and h > 1 for w, h in shapes) and any(h == 1 and w > 1 for w, h in shapes)


def test_material_worlds_hold_every_material_and_fluid():
    mats, fluids, mixed = set(), set(), False
    for i in range(len(S.KINDS) * 8):
        spec = S.world_spec(0, i)
        if spec.kind != "msmall":
            continue
        w = S.make_world(spec)
        w.validate()
        mats |= set(np.unique(w.mat).tolist())
        fluids |= {f for f in range(M.NFLUID) if w.fluid(f).any()}
        mixed |= bool(((w.cells[[1, 2, 3]] > 0).sum(axis=0) >= 2).any())
        if spec.layout == "mix_full":
            assert (w.liquid_total() == 8).all() and (w.gas_total() == 8).all()
        if spec.layout == "mix_solid":
            assert w.solid.all()
    assert mats == set(M.CELL_MATERIALS) and fluids == set(range(M.NFLUID)) and mixed


# ------------------------------------------------------------------ each invariant fires
def pool() -> World:
    w = World.empty(11, 4, seed=3)
    w.mat[3, :] = M.ROCK
    w.water[0, 2] = 5
    w.water[2, 4:9] = 8
    return w


def run_one(world: World, ticks: int = 3, fault=None):
    return CheckedSimulator(world, "level").run(ticks, fault=fault)


def test_clean_world_has_no_violation_and_matches_the_engine():
    from inprofundis_tui.simulation.engine import Simulator

    a, b = pool(), pool()
    changed, bad, _ = run_one(a, 5)
    assert bad is None
    assert changed.tolist() == Simulator(b, "level").step(5).tolist()
    assert a.same_cells(b) and a.tick == b.tick


def test_fault_breaks_the_ledger():
    changed, bad, _ = run_one(pool(), 5, fault=(2, 0, 0))
    assert bad == {"invariant": "ledger", "tick": 2, "x": None, "y": None, "got": 46, "want": 45}
    assert len(changed) == 3  # stops at the violating tick


def test_water_in_rock_is_reported_at_its_cell():
    w = pool()
    sim = CheckedSimulator(w, "level")
    w.water[3, 1] = 2  # in the rock floor under open air, after the ledger was taken
    sim.start[0] += 2  # the hand-made water is booked
    _, bad, _ = sim.run(1)
    assert (bad["invariant"], bad["x"], bad["y"], bad["got"]) == ("in_solid", 1, 3, 2)


def test_overfull_cell_is_reported():
    w = World.empty(1, 1)
    w.water[0, 0] = 9  # nowhere to go: the kernel leaves it alone
    _, bad, _ = run_one(w, 1)
    assert (bad["invariant"], bad["x"], bad["y"], bad["got"], bad["want"]) == ("amount", 0, 0, 9, 8)


def test_flags_on_a_dry_cell_are_reported():
    w = pool()
    sim = CheckedSimulator(w, "level")
    w.flags[1, 10] = 3
    _, bad, _ = sim.run(1)
    assert (bad["invariant"], bad["x"], bad["y"], bad["got"]) == ("dry_flags", 10, 1, 3)


def test_a_wrong_changed_count_is_reported():
    w = pool()
    prev = w.cells.copy()
    report = np.zeros(I.REPORT_LEN, np.int64)
    scratch = [np.zeros(w.width, np.int32) for _ in range(3)]
    expect = np.zeros(M.NFLUID, np.int64)
    expect[M.WATER] = 45
    w.water[0, 2], w.water[1, 2] = 0, 5  # two cells changed by hand; claim one
    code = I.check_tick(w.cells, I.FLUID_PLANES, I.IS_GAS, I.SOLID_BITS, prev, expect, 1,
                        *scratch, report)
    assert I.INVARIANTS[code - 1] == "changed_count"
    assert report[4:].tolist() == [1, 2]
    code = I.check_tick(w.cells, I.FLUID_PLANES, I.IS_GAS, I.SOLID_BITS, prev, expect, 0,
                        *scratch, report)
    assert code == 0  # prev was brought up to date: nothing changed since


def test_gases_have_their_own_capacity():
    """A full cell of water may also hold gas (core.world); 9 units of gas may not."""
    w = World.empty(2, 1)
    prev = w.cells.copy()
    report = np.zeros(I.REPORT_LEN, np.int64)
    scratch = [np.zeros(w.width, np.int32) for _ in range(3)]
    w.water[0, 0] = 8
    w.fluid(M.GAS)[0, 0] = 8
    expect = np.array([w.fluid(f).sum() for f in range(M.NFLUID)], np.int64)
    args = (I.FLUID_PLANES, I.IS_GAS, I.SOLID_BITS, prev, expect, 1, *scratch, report)
    assert I.check_tick(w.cells, *args) == 0
    w.fluid(M.GAS)[0, 1] = 9
    expect[M.GAS] += 9
    args = (I.FLUID_PLANES, I.IS_GAS, I.SOLID_BITS, prev, expect, 1, *scratch, report)
    assert I.INVARIANTS[I.check_tick(w.cells, *args) - 1] == "amount"
    assert report[2:].tolist() == [1, 0, 9, 8]


def test_rest_must_be_kept():
    w = pool()
    sim = CheckedSimulator(w, "level")
    sim.rest = True  # pretend an earlier tick changed nothing: the falling water breaks it
    changed, bad, _ = sim.run(3)
    assert bad["invariant"] == "rest_kept" and bad["tick"] == 0 and bad["got"] == changed[0]


def test_history_records_every_tick():
    from inprofundis_tui.simulation.engine import Simulator

    a, b = pool(), pool()
    _, _, hist = CheckedSimulator(a, "classic").run(4, record=True)
    sim = Simulator(b, "classic")
    for t in range(4):
        sim.step(1)
        assert np.array_equal(hist[t], b.cells)


# ------------------------------------------------------------ each cross-check fires
def _spec(kind: str, rules: str, layout: str = "random"):
    """The first world of the default run of that kind, ruleset and layout."""
    for i in range(1000):
        spec = S.world_spec(0, i)
        if (spec.kind, spec.rules, spec.layout) == (kind, rules, layout):
            return spec
    raise AssertionError("no such world in the rotation")


def _checks(spec):
    totals = S.Totals()
    S.check_world(spec, totals)
    return [v.describe() for v in totals.violations]


def test_a_rerun_that_differs_is_reported(monkeypatch):
    class Drifting(S.Simulator):
        def step(self, ticks=1):
            out = super().step(ticks)
            self.world.water[0, 0] = (int(self.world.water[0, 0]) + 1) % 9  # a stray write
            self.world.flags[0, 0] = 0
            return out

    monkeypatch.setattr(S, "Simulator", Drifting)
    spec = _spec("tiny", "classic")
    [v] = _checks(spec)
    assert v["check"] == "rerun" and v["cell"] == [0, 0]
    assert v["world"]["index"] == spec.index


def test_another_engine_that_differs_is_reported(monkeypatch):
    class Python(S.Simulator):
        def step(self, ticks=1):
            out = super().step(ticks)
            if self.engine == "python" and self.world.tick % 5 == 0:
                out[-1] += 1  # a wrong count on the python engine only
            return out

    monkeypatch.setattr(S, "Simulator", Python)
    spec = _spec("tiny", "classic", "full")
    world = S.make_world(spec)
    first = next(t for t in range(1, 41) if (world.tick + t) % 5 == 0)  # 1-based tick count
    [v] = _checks(spec)
    assert v["check"] == "other_engine" and v["tick"] == world.tick + first - 1
    assert "python step(1)" in v["detail"]


def test_no_rest_within_the_budget_is_reported(monkeypatch):
    monkeypatch.setattr(S, "rest_budget", lambda w, h: 1)
    spec = _spec("small", "level", "rain")  # falling water: the first tick changes cells
    [v] = _checks(spec)
    assert v["check"] == "rest_reached" and "within 1 ticks" in v["detail"]


def test_a_crash_is_a_violation_not_the_end_of_the_run(monkeypatch):
    real = S.check_world

    def flaky(spec, totals, fault=None):
        if spec.index == 2:
            raise IndexError("boom")
        return real(spec, totals, fault)

    monkeypatch.setattr(S, "check_world", flaky)
    # A clock that advances a second per reading: the loop visits worlds 0..8, and of those
    # runs the tiny ones, 0-3.
    summary = S.stress(10, kinds=("tiny",), clock=iter(range(10**6)).__next__)
    assert summary["worlds"] == 4 and summary["violations"] == 1
    assert summary["first_violation"]["check"] == "exception"
    assert summary["first_violation"]["world"]["index"] == 2
    assert summary["first_violation"]["detail"] == "IndexError('boom')"


# ------------------------------------------------------------------ material worlds
def test_short_material_run_passes(cli):
    if numba.config.DISABLE_JIT:  # coverage run: plain-Python kernels
        # A counting clock (each read 5 ms on), so the run's length does not depend on how
        # fast plain Python is on a loaded machine: the same 36 tiny worlds every time.
        reads = itertools.count()
        summary = S.stress(1, seed=3, kinds=("mtiny",), clock=lambda: next(reads) * 0.005)
    else:
        rc, out, err = cli("stress", "--seconds", "3", "--seed", "3", "--kinds", "mtiny,msmall")
        assert rc == 0, (out, err)
        summary = json.loads(out)
        assert summary["cell_ticks_by_kind"]["msmall"] > 0
    assert summary["violations"] == 0 and summary["first_violation"] is None
    assert set(summary["cell_ticks_by_kind"]) <= {"mtiny", "msmall"}
    assert set(summary["cell_ticks_by_layout"]) <= set(S.MATERIAL_LAYOUTS)
    assert len(summary["cell_ticks_by_layout"]) >= 3
    assert summary["rerun_cell_ticks"] == summary["cell_ticks"]  # step(n) rerun of each
    assert summary["other_engine_cell_ticks"] > 0  # tiny ones on the python engine too
    assert summary["rest"]["worlds"] >= 1


def test_injected_fault_on_a_material_world_exits_1(cli):
    rc, out, err = cli("stress", "--seconds", "0", "--inject-fault", "--kinds", "msmall")
    assert rc == 1, (out, err)
    summary = json.loads(out)
    fault, first = summary["fault"], summary["first_violation"]
    assert summary["violations"] == 1
    assert first["check"] == "ledger" and first["tick"] == fault["tick"]
    spec = S.world_spec(0, fault["world"])
    assert spec.kind == "msmall" and first["world"]["index"] == spec.index
    got, want = map(int, re.fullmatch(r"oil: got (\d+), want (\d+)", first["detail"]).groups())
    assert got == want + 1  # (fire may have burnt oil before: want is the ledger's figure)


def test_bad_kinds(cli_error):
    cli_error("stress", "--kinds", "huge", match=r"--kinds")


def _material_world():
    w = World.empty(6, 4, seed=9)
    w.mat[3, :] = M.ROCK
    w.mat[0, 1] = M.SAND
    w.mat[2, 4] = M.PLAYER
    w.oil[2, 0] = 3
    w.fluid(M.GAS)[2, 2] = 4
    return w


def test_material_run_checks_fire():
    from inprofundis_tui.simulation.stress_materials import MaterialRun

    clean = MaterialRun(_material_world(), "level", record=False)
    assert all(clean.tick()[1] is None for _ in range(6))

    run = MaterialRun(_material_world(), "level", record=False)
    run.world.mat[2, 4] = M.AIR  # the player vanishes (not by the simulation)
    run.prev[...] = run.world.cells  # (an edit before the tick: not the tick's change)
    c, bad = run.tick()
    assert (bad["invariant"], bad["x"], bad["y"]) == ("player", 4, 2)

    # An unknown material id (checked directly: no pass may be run on such a world, they
    # index their material tables by it).
    w = _material_world()
    player0 = (w.mat == M.PLAYER).astype(np.uint8)
    report = np.zeros(I.REPORT_LEN, np.int64)
    assert SM.check_mats(w.mat, player0, M.NCELL, M.PLAYER, report) == 0
    w.mat[0, 5] = M.NCELL
    assert SM.check_mats(w.mat, player0, M.NCELL, M.PLAYER, report) == SM.MATERIAL
    assert report[2:5].tolist() == [5, 0, M.NCELL]

    run = MaterialRun(_material_world(), "level", record=False)
    _, bad = run.tick(fault=(0, 3, 1))  # one oil unit from nowhere
    assert bad["invariant"] == "ledger" and bad["fluid"] == "oil"

    run = MaterialRun(_material_world(), "level", record=False, rest_promised=True)
    run.rest = True  # pretend an earlier tick changed nothing: the falling sand breaks it
    _, bad = run.tick()
    assert bad["invariant"] == "rest_kept"


@pytest.mark.parametrize("index", [10, 13])
def test_stress_findings_stay_fixed(index):
    """Two worlds of the default rotation that found dry cells left with flow flags: the fire
    pass boiling a cell's last water (index 10), and the liquids pass's one-unit move emptying
    its giver (index 13; the same fix main made in the water kernel)."""
    spec = S.world_spec(0, index)
    assert spec.kind in S.MATERIAL_KINDS
    totals = S.Totals()
    S.check_world(spec, totals)
    assert [v.describe() for v in totals.violations] == []


@pytest.mark.parametrize("kinds", ["tiny", "big", "mtiny", "tiny,big,mtiny"])
def test_inject_fault_needs_a_kind_that_can_take_one(cli_error, kinds):
    """Only small, msmall and mbig worlds take the fault (``fault_for``): with --kinds
    limited to others, 'until the fault was injected' looped forever."""
    cli_error("stress", "--seconds", "0", "--inject-fault", "--kinds", kinds,
              match=r"--inject-fault needs one of the kinds small, msmall, mbig in --kinds")


def test_fault_kinds_are_the_ones_fault_for_serves():
    from inprofundis_tui.cli.stress import FAULT_KINDS

    seen: dict = {}
    for index in range(4 * len(S.KINDS)):
        spec = S.world_spec(0, index)
        if spec.kind == "mbig":
            continue  # (fault_for builds the world: an mbig one is slow; its branch is msmall's)
        seen.setdefault(spec.kind, []).append(S.fault_for(spec) is not None)
    for kind, got in seen.items():
        assert any(got) == (kind in FAULT_KINDS), kind
