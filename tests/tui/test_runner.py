"""The simulation clock: exact stepping, rate control, and ticks independent of frames."""

import time

import pytest

from inprofundis_tui.core.levelfile import parse_level
from inprofundis_tui.core.materials import fluid_id
import numpy as np

from inprofundis_tui.game.clock import RATES, REST_PERIOD, REST_TICKS, SimRunner

LEVEL = "#######\n#~~~  #\n#     #\n#######\n"


def test_step_now_advances_exactly():
    r = SimRunner(parse_level(LEVEL), threaded=False)
    r.step_now(1)
    assert r.world.tick == 1
    r.step_now(5)
    assert r.world.tick == 6


def test_faster_slower_walk_the_rate_table():
    r = SimRunner(parse_level(LEVEL), threaded=False, rate=30)
    assert r.faster() == RATES[RATES.index(30) + 1]
    r.slower()
    assert r.slower() == RATES[RATES.index(30) - 1]
    for _ in range(40):
        r.slower()
    assert r.rate == RATES[0]


@pytest.mark.parametrize("fluid", ["water", "oil", "gas"])
def test_pour_tops_up_every_tick_and_is_booked(fluid):
    """Before every tick the hose tops its cell up; the ledger books exactly what it added
    (the ticks themselves create and destroy nothing here), and only that fluid."""
    f = fluid_id(fluid)
    r = SimRunner(parse_level(LEVEL), threaded=False)
    start = r.world.units()
    assert start == {**dict.fromkeys(start, 0), "water": 24}
    r.pour_at = (5, 1, 1)
    r.pour_fluid = fluid
    increments = []
    for _ in range(10):
        units, booked = r.world.units()[fluid], int(r.sandbox.ledger.added[f])
        r.step_now(1)
        increments.append(int(r.sandbox.ledger.added[f]) - booked)
        assert r.world.units()[fluid] - units == increments[-1]
    assert increments[0] == 8  # the hose's cell started empty: a full cell's worth
    assert r.sandbox.ledger.added.sum() == r.sandbox.ledger.added[f] == sum(increments)
    assert r.world.units() == {**start, fluid: start[fluid] + sum(increments)}
    assert r.sandbox.check()
    # One call of 10 ticks pours tick by tick too: the same world, the same booking.
    r10 = SimRunner(parse_level(LEVEL), threaded=False)
    r10.pour_at = (5, 1, 1)
    r10.pour_fluid = fluid
    r10.step_now(10)
    assert int(r10.sandbox.ledger.added[f]) == sum(increments)
    assert r10.world.same_cells(r.world)


def test_clock_thread_runs_the_ticks_due_not_the_frames():
    """At 200 ticks/s for ~0.5 s the thread runs about 100 ticks, whatever else happens."""
    r = SimRunner(parse_level(LEVEL), threaded=True, rate=200)
    r.start()
    try:
        r.set_paused(False)
        t0 = time.monotonic()
        time.sleep(0.5)
        with r.lock:
            ticks, elapsed = r.world.tick, time.monotonic() - t0
        r.set_paused(True)
    finally:
        r.stop()
    expected = 200 * elapsed
    # loose: a loaded 2-core CI machine; what matters is that it is the tick rate that drives.
    # This little pond settles at once, so rest mode may hold up to REST_PERIOD of ticks back.
    lag = 200 * REST_PERIOD
    assert 0.5 * (expected - lag) <= ticks + r.dropped <= 1.1 * expected + 2, (ticks, expected)
    paused_at = r.world.tick
    time.sleep(0.1)
    assert r.world.tick == paused_at


@pytest.mark.parametrize("region", ["off", "on"])
def test_fluid_books_stay_exact_whichever_simulator_runs(region):
    """Reactions counted by region mode's simulators are in the runner's books too."""
    r = SimRunner(parse_level("#######\n#LL   #\n#~~~  #\n#######\n"), threaded=False,
                  region=region)
    r.set_view(0, 0, 7, 4)
    r.sandbox.paint(4, 1, 1, "oil")
    r.step_now(20)
    assert r.reactions().any()  # lava met water
    assert r.sandbox.check()


def test_rest_mode_batches_ticks_and_gives_the_same_world():
    """A settled world: the thread runs its ticks in batches (one step() call each), and the
    world after them is the world of the same number of single steps."""
    level = "#########\n#  ~~   #\n#  ##   #\n#       #\n#########\n"
    r = SimRunner(parse_level(level), threaded=True, rate=200)
    r.start()
    try:
        r.set_paused(False)
        deadline = time.monotonic() + 10
        while r.rest_batches < 3 and time.monotonic() < deadline:
            time.sleep(0.02)
        r.set_paused(True)
        time.sleep(0.05)
    finally:
        r.stop()
    assert r.rest_batches >= 3 and r.resting
    ref = SimRunner(parse_level(level), threaded=False)
    for _ in range(r.world.tick):
        ref.step_now(1)
    assert np.array_equal(ref.world.cells, r.world.cells)
    r.poke()  # an edit: rest mode ends until REST_TICKS quiet ticks again
    assert not r.resting and r.quiet_ticks == 0 < REST_TICKS
