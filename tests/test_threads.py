"""Several ticks at once (``simulation/wavefront.py``): ``step(n)`` on T threads equals one thread.

Water-only worlds under the classic, level and pressure rules: the worlds (water and flags), every
tick's changed count and the sleep state left for the next call (a second call, threaded or
not, must agree too) are those of one thread, for 2 and 3 threads, random band sizes, widths
that are not multiples of 8 or 64, one-row worlds and worlds shorter than the ticks' distance.
``Wavefront.interleaved`` replays the same band operations in random orders that obey the lag
(orders real threads rarely take), and with the lag set below the bound the results change:
the bound is what makes it exact.  Everything else runs one thread and says so.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inprofundis_tui.bench.scenes import flowing_cave
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.npzfile import write_npz
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation import pressure as P
from inprofundis_tui.simulation import water as W
from inprofundis_tui.simulation import wavefront as WF
from inprofundis_tui.simulation.engine import Simulator

FAST = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


def random_world(seed: int, w: int, h: int, wet: float = 0.4) -> World:
    """Random rock (a 4-5 cave when big enough), a share of the open cells holding 1..8."""
    if w >= 16 and h >= 8:
        world = flowing_cave(w, h, seed=seed % 97)
    else:
        world = World.empty(w, h, seed=seed)
    rng = np.random.default_rng(seed)
    world.mat[(rng.random((h, w)) < 0.2) & (world.water == 0)] = M.ROCK
    fill = (world.mat == M.AIR) & (rng.random((h, w)) < wet)
    world.water[fill] = rng.integers(1, M.CAPACITY + 1, int(fill.sum()))
    world.seed = seed
    return world


def threaded(world: World, rules: str, threads: int, band=None) -> Simulator:
    sim = Simulator(world, rules, threads=threads)
    sim.thread_min_cells = 0  # small worlds too (the default keeps them on one thread)
    sim.thread_band = band
    sim.thread_quiet = 0.0  # no thread retires (small worlds' ticks are all "quiet")
    return sim


def check_calls(base: World, rules: str, threads: int, calls, band=None) -> None:
    """Calls of the given lengths on one thread and on ``threads``: same worlds and counts
    after every call; the threaded simulator used its threads whenever a call allowed."""
    a, b = base.copy(), base.copy()
    sa, sb = Simulator(a, rules), threaded(b, rules, threads, band)
    for n in calls:
        ca, cb = sa.step(n), sb.step(n)
        assert np.array_equal(ca, cb), (n, ca, cb)
        assert a.same_cells(b) and a.tick == b.tick
        assert sa.threads_used == 1
        fast = sb._path == "fast"
        assert sb.threads_used == (min(threads, n) if fast and n >= 2 else 1)
    # The sleep state left behind is the same: a next call on one thread agrees as well.
    sb.threads = 1
    assert np.array_equal(sa.step(5), sb.step(5)) and a.same_cells(b)


@pytest.mark.parametrize("rules", ["level", "classic", "pressure"])
@pytest.mark.parametrize("threads", [2, 3])
@pytest.mark.parametrize("size", [(97, 41), (130, 64), (64, 20), (200, 1), (71, 2), (9, 3)])
def test_threads_equal_one_thread(rules, threads, size):
    world = flowing_cave(*size, seed=size[0])
    if not world.water.any():
        world = random_world(size[0], *size)
    check_calls(world, rules, threads, [7, 1, 12, 2, 30], band=[None, 1, 5][size[1] % 3])


@settings(FAST, max_examples=40)
@given(seed=st.integers(0, 2**16), w=st.integers(1, 150), h=st.integers(1, 24),
       rules=st.sampled_from(["level", "classic", "pressure"]), threads=st.sampled_from([2, 3]),
       band=st.integers(1, 9), calls=st.lists(st.integers(1, 12), min_size=1, max_size=4))
def test_random_worlds_threads_equal_one_thread(seed, w, h, rules, threads, band, calls):
    check_calls(random_world(seed, w, h), rules, threads, calls, band)


def interleaved(base, sw, rules, ticks, order, slots=3, band=2, lag=WF.LAG, mixed=False):
    """``ticks`` ticks of a copy of ``base`` by ``Wavefront.interleaved`` (one thread, a random
    order the bounds allow), with ``sw``'s rock and seed: (the world, its changed counts)."""
    got = base.copy()
    out = np.zeros(ticks, np.int64)
    WF.Wavefront(W.rows_function(W.RULESET_NAMES[rules], "numba"), got.mat, got.water,
                 got.flags, sw._solid, sw.seed32, 0, np.zeros_like(sw._segstate), out,
                 [WF.Scratch(base.width) for _ in range(slots)], 1, band=band, lag=lag,
                 pressure=P.open_mask_and_bits(got.mat, sw._solid) if rules == "pressure"
                 else None).interleaved(np.random.default_rng(order), mixed)
    return got, out


@settings(FAST, max_examples=25)
@given(seed=st.integers(0, 2**16), w=st.integers(1, 90), h=st.integers(1, 16),
       rules=st.sampled_from(["level", "classic", "pressure"]), slots=st.integers(1, 4),
       band=st.integers(1, 4), order=st.integers(0, 2**32), mixed=st.booleans())
def test_any_order_the_lag_allows_is_exact(seed, w, h, rules, slots, band, order, mixed):
    """The band operations in a random order obeying the bound (the exact lag 1 and the
    lag used, 2), with the same bands every tick or random bands per tick, give one
    thread's worlds and counts."""
    base = random_world(seed, w, h)
    want = base.copy()
    sw = Simulator(want, rules)
    c_want = sw.step(10)
    for lag in (1, WF.LAG):
        got, out = interleaved(base, sw, rules, 10, order, slots, band, lag, mixed)
        assert np.array_equal(out, c_want), lag
        assert got.same_cells(want), lag


def test_a_lag_below_the_bound_is_caught():
    """Not vacuous: letting the next tick run right behind (lag 0: it processes row a while
    the tick ahead still has to process row a - 1, which writes row a) changes the results."""
    base = flowing_cave(97, 41, seed=97)
    want = base.copy()
    sw = Simulator(want, "level")
    c_want = sw.step(12)
    wrong = 0
    for order in range(5):
        got, out = interleaved(base, sw, "level", 12, order, lag=0)
        wrong += not (np.array_equal(out, c_want) and got.same_cells(want))
    assert wrong > 0


def test_the_pressure_pass_bound_is_not_vacuous(monkeypatch):
    """Under pressure a tick's scan waits for its own pass (``Wavefront.pass_bound``): let it
    run as far as the tick before allows while the pass is still taking rows above it, and the
    results change."""
    base = flowing_cave(97, 41, seed=5)
    want = base.copy()
    sw = Simulator(want, "pressure")
    c_want = sw.step(8)
    real = WF.Wavefront.pass_bound

    def careless(self, i, slot, before, most=None):
        real(self, i, slot, before, most)  # the pass goes on, but its bound is ignored
        return self.lowest(before) if before else 0

    monkeypatch.setattr(WF.Wavefront, "pass_bound", careless)
    wrong = 0
    for order in range(5):
        got, out = interleaved(base, sw, "pressure", 8, order)
        wrong += not (np.array_equal(out, c_want) and got.same_cells(want))
    assert wrong > 0


def test_edits_between_threaded_calls_are_seen():
    """Sleep lasts across threaded calls exactly as across one-thread calls: a reported edit
    wakes what it must (the always-awake oracle agrees tick by tick)."""
    base = flowing_cave(130, 64, seed=4)
    a, b = base.copy(), base.copy()
    sa = threaded(a, "level", 2, band=7)
    sb = Simulator(b, "level")
    sb.always_awake = True
    rng = np.random.default_rng(1)
    for n in (40, 3, 25, 60):
        assert np.array_equal(sa.step(n), np.concatenate([sb.step(1) for _ in range(n)]))
        assert a.same_cells(b) and sa.threads_used == 2
        y, x = int(rng.integers(0, 60)), int(rng.integers(0, 125))
        for wd in (a, b):
            box = wd.mat[y:y + 3, x:x + 5] == M.AIR
            wd.water[y:y + 3, x:x + 5][box] = M.CAPACITY
        sa.invalidate(x, y, x + 5, y + 3)


@pytest.mark.parametrize("crowded", [True, False])
def test_pressure_threads_without_a_free_core_hand_the_rest_to_one_thread(monkeypatch, crowded):
    """Under pressure the helpers retire when the process does not get two cores (forced here
    by asking for more cores than there are, or for none): the same worlds and counts."""
    monkeypatch.setattr(WF, "CROWDED_CORES", 99.0 if crowded else 0.0)
    base = flowing_cave(130, 64, seed=9)
    a, b = base.copy(), base.copy()
    sa, sb = Simulator(a, "pressure"), threaded(b, "pressure", 2, band=4)
    for n in (3, 17, 40):
        assert np.array_equal(sa.step(n), sb.step(n))
        assert a.same_cells(b) and sb.threads_used == 2


@pytest.mark.parametrize("rules", ["level", "classic"])
def test_quiet_ticks_hand_the_rest_to_one_thread(rules):
    """A helper thread retires after a quiet tick and the caller's thread runs the ticks left
    in one call of the one-thread loop: still the same worlds and counts (every tick is
    "quiet" here: the retiring is forced)."""
    base = flowing_cave(130, 64, seed=9)
    for quiet in (float("inf"), None):
        a, b = base.copy(), base.copy()
        sa, sb = Simulator(a, rules), threaded(b, rules, 3, band=4)
        sb.thread_quiet = quiet
        for n in (2, 17, 40):
            assert np.array_equal(sa.step(n), sb.step(n))
            assert a.same_cells(b) and 1 <= sb.threads_used <= 3


def test_fallbacks_run_one_thread_and_say_so():
    base = flowing_cave(97, 41, seed=3)
    sim = threaded(base.copy(), "pressure", 2)
    sim.step(5)
    assert sim.threads_used == 2  # (not a fallback any more: the pass is built bottom-up)
    sim = Simulator(base.copy(), "level", engine="python", threads=2)
    sim.thread_min_cells = 0
    sim.step(3)
    assert sim.threads_used == 1  # the interpreter holds the GIL
    sim = threaded(base.copy(), "level", 2)
    sim.step(1)
    assert sim.threads_used == 1  # one tick: nothing to overlap
    sim.step(4)
    assert sim.threads_used == 2
    sim.force_pipeline = True
    sim.step(4)
    assert sim.threads_used == 1  # the pipeline of passes
    sim = Simulator(base.copy(), "level", threads=2)  # below thread_min_cells
    sim.step(4)
    assert sim.threads_used == 1
    oily = base.copy()
    ys, xs = np.nonzero((oily.mat == M.AIR) & (oily.water == 0))
    oily.oil[ys[0], xs[0]] = 1
    sim = threaded(oily, "level", 2)
    sim.step(4)
    assert sim.threads_used == 1  # another material: the pipeline
    with pytest.raises(ValueError, match="threads"):
        Simulator(base.copy(), "level", threads=0)


def test_a_failing_band_stops_every_thread_and_raises():
    world = flowing_cave(64, 20, seed=2)
    sim = Simulator(world, "level")
    calls = []

    def fn(*args):
        calls.append(args[5])
        if args[10] == 3:  # tc 3: the third tick
            raise RuntimeError("boom")
        return 0

    wf = WF.Wavefront(fn, world.mat, world.water, world.flags, sim._solid, 0, 0,
                      sim._segstate, np.zeros(6, np.int64), [WF.Scratch(64) for _ in range(2)],
                      1, band=4)
    with pytest.raises(RuntimeError, match="boom"):
        wf.run(quiet=0.0)
    assert 2 in calls and max(calls) == 2  # no tick after the failed one ran a band


def test_sim_threads_json(cli, tmp_path):
    """``sim --threads``: a water-only world under level and under pressure (the default)
    uses its threads and says so, with the hash of one thread; the python engine and one-tick
    runs say 1."""
    world = flowing_cave(256, 256, seed=6)  # thread_min_cells: the smallest that threads
    path = tmp_path / "flood.npz"
    write_npz(world, path)
    for rules in ("level", "pressure"):
        runs = {}
        for n in ("1", "2", "3"):
            rc, out, err = cli("sim", path, "--ticks", "6", "--rules", rules, "--threads", n)
            assert rc == 0, err
            runs[n] = json.loads(out)
            assert runs[n]["threads"] == int(n) and runs[n]["threads_used"] == int(n)
        assert runs["1"]["hash"] == runs["2"]["hash"] == runs["3"]["hash"]
        assert runs["1"]["changed"] == runs["2"]["changed"] > 0
    for extra in (["--rules", "level", "--engine", "python", "--ticks", "2"],
                  ["--rules", "level", "--ticks", "1"]):
        rc, out, err = cli("sim", path, "--threads", "2", *extra)
        assert rc == 0, err
        assert json.loads(out)["threads_used"] == 1, extra
    rc, out, err = cli("sim", path, "--ticks", "3", "--rules", "classic")
    s = json.loads(out)
    assert rc == 0 and s["threads_used"] == min(s["threads"], 3)  # default: every core


def test_the_sandbox_runner_steps_its_batches_on_threads(monkeypatch):
    """``play``/``sandbox --threads`` reach the runner's simulator: a batch of ticks of a
    water-only world under the level rules runs on two threads, with one thread's results."""
    from inprofundis_tui.game.clock import SimRunner

    monkeypatch.setattr(Simulator, "thread_min_cells", 0)
    monkeypatch.setattr(Simulator, "thread_quiet", 0)
    base = flowing_cave(96, 48, seed=5)
    runs = []
    for n in (1, 2):
        r = SimRunner(base.copy(), rules="level", threaded=False, region="off", partial="off",
                      threads=n)
        r.step_now(12)
        runs.append(r)
    assert runs[0].sim.threads_used == 1 and runs[1].sim.threads_used == 2
    assert runs[1].world.same_cells(runs[0].world)
    assert runs[1].last_changed == runs[0].last_changed
