"""Exact sleeping: skipping settled segments never changes a result.

``Simulator.step(n)`` lets quiet segments sleep within the call; ``n`` calls of ``step(1)``
start every tick all-awake (a full scan).  Both must give bit-identical worlds and identical
per-tick changed counts, on both rulesets and both engines.
"""

import numpy as np
import pytest

import naive

from inprofundis_tui.bench.scenes import flowing_cave
from inprofundis_tui.simulation.engine import Simulator


def _run_both(world, rules, engine, ticks):
    a, b = world.copy(), world.copy()
    ca = Simulator(a, rules, engine).step(ticks)
    sb = Simulator(b, rules, engine)
    cb = np.concatenate([sb.step(1) for _ in range(ticks)])
    return a, b, ca, cb


@pytest.mark.parametrize("rules", ["level", "classic"])
@pytest.mark.parametrize("size,seed", [((97, 41), 1), ((130, 64), 2), ((33, 9), 3), ((8, 5), 4)])
def test_sleeping_matches_full_scan_numba(rules, size, seed):
    world = flowing_cave(*size, seed=seed)
    a, b, ca, cb = _run_both(world, rules, "numba", 300)
    assert a.same_cells(b)
    assert np.array_equal(ca, cb)


@pytest.mark.parametrize("rules", ["level", "classic"])
def test_sleeping_matches_full_scan_python(rules):
    world = flowing_cave(70, 20, seed=5)
    a, b, ca, cb = _run_both(world, rules, "python", 25)
    assert a.same_cells(b)
    assert np.array_equal(ca, cb)


def test_resting_world_sleeps_and_stays_put():
    """A world at rest reports 0 changed cells on every tick of a long call."""
    world = flowing_cave(64, 32, seed=7)
    sim = Simulator(world)
    for _ in range(200):
        if sim.step(50)[-1] == 0:
            break
    before = world.copy()
    changed = sim.step(100)
    assert changed.max() == 0
    assert world.same_cells(before)


def test_edit_between_calls_is_seen():
    """Painting between step calls (as the app does) wakes the world: no stale sleep state."""
    world = flowing_cave(64, 32, seed=8)
    sim = Simulator(world)
    for _ in range(200):
        if sim.step(50)[-1] == 0:
            break
    assert sim.step(1)[0] == 0  # at rest
    # An empty air cell over an empty air cell: a full cell painted there falls next tick, and
    # nothing else moves -- exactly two cells change (the naive full scan agrees).
    air = (world.mat == 0) & (world.water == 0)
    y, x = np.argwhere(air[:-1] & air[1:])[0]
    world.water[y, x] = 8
    ref = naive.Grid.from_world(world)
    assert naive.tick(ref, "level") == 2
    assert sim.step(1).tolist() == [2]
    assert world.water[y, x] == 0 and world.water[y + 1, x] == 8
    assert np.array_equal(world.water, ref.arrays()[0])
    assert np.array_equal(world.flags, ref.arrays()[1])
