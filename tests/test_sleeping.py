"""Exact sleeping: skipping settled segments never changes a result.

Quiet segments sleep within a ``Simulator.step(n)`` call and across calls (writers outside
the kernels report through ``Simulator.invalidate``).  The oracle is ``always_awake``: every
tick starts with every segment awake (a full scan).  One long call, n calls of ``step(1)``
and the oracle must give bit-identical worlds and per-tick changed counts, on every ruleset
and both engines -- also with random edits (reported) between calls.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import naive

from inprofundis_tui.bench.scenes import flowing_cave
from inprofundis_tui.simulation.engine import Simulator


def _run_both(world, rules, engine, ticks):
    a, b, c = world.copy(), world.copy(), world.copy()
    ca = Simulator(a, rules, engine).step(ticks)
    sb = Simulator(b, rules, engine)
    sb.always_awake = True
    cb = np.concatenate([sb.step(1) for _ in range(ticks)])
    sc = Simulator(c, rules, engine)  # sleep lasting across one-tick calls, as in the app
    cc = np.concatenate([sc.step(1) for _ in range(ticks)])
    assert a.same_cells(c) and np.array_equal(ca, cc)
    return a, b, ca, cb


@pytest.mark.parametrize("rules", ["pressure", "level", "classic"])
@pytest.mark.parametrize("size,seed", [
    pytest.param((97, 41), 1, marks=pytest.mark.needs_jit),  # uncompiled: the small ones cover it
    pytest.param((130, 64), 2, marks=pytest.mark.needs_jit), ((33, 9), 3), ((8, 5), 4)])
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
    """Painting between step calls, reported with ``invalidate`` (as the app's sandbox does),
    wakes exactly what it must."""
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
    sim.invalidate(x, y, x + 1, y + 1)
    ref = naive.Grid.from_world(world)
    assert naive.tick(ref, "level") == 2
    assert sim.step(1).tolist() == [2]
    assert world.water[y, x] == 0 and world.water[y + 1, x] == 8
    assert np.array_equal(world.water, ref.arrays()[0])
    assert np.array_equal(world.flags, ref.arrays()[1])


def test_unreported_edit_is_not_seen_by_a_sleeping_world():
    """The contract is real: sleep lasts across calls, so an edit nobody reports can be missed
    by a sleeping segment that holds water (this is why every writer goes through
    ``invalidate``).  (A sleeping segment that holds no water is re-checked cheaply every tick,
    so water painted into dry air is always seen.)"""
    from inprofundis_tui.core.levelfile import parse_level

    world = parse_level("#" * 66 + "\n" + ("#" + "~" * 64 + "#\n") * 6 + "#" * 66 + "\n")
    sim = Simulator(world, "level")
    assert sim.step(5).tolist() == [0] * 5  # full and closed: at rest, every segment quiet
    world.water[6, 40] = 0  # a hole in the bottom row: the column above would fall into it
    oracle = world.copy()
    truth = Simulator(oracle, "level")
    truth.always_awake = True
    expect = truth.step(1).tolist()
    assert expect[0] > 0 and oracle.water[6, 40] == 8  # the column above does fall in
    before = world.copy()
    assert sim.step(1).tolist() == [0] and world.same_cells(before)  # unreported: unseen
    world.tick -= 1  # replay the same tick, reported this time
    sim.invalidate(40, 6, 41, 7)
    assert sim.step(1).tolist() == expect and world.same_cells(oracle)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**16), rules=st.sampled_from(["pressure", "level", "classic"]),
       edits=st.lists(st.tuples(st.integers(1, 30), st.integers(0, 10**6), st.integers(0, 3)),
                      min_size=1, max_size=8))
def test_random_edits_between_calls_match_the_always_awake_oracle(seed, rules, edits):
    """Calls of random lengths with random reported edits between them (water poured, rock
    painted or removed, a whole-world invalidate) against the oracle, tick by tick."""
    base = flowing_cave(70, 33, seed=seed % 50)
    a, b = base.copy(), base.copy()
    sa, sb = Simulator(a, rules), Simulator(b, rules)
    sb.always_awake = True
    h, w = base.height, base.width
    for ticks, where, kind in edits:
        ca = sa.step(ticks)
        cb = np.concatenate([sb.step(1) for _ in range(ticks)])
        assert np.array_equal(ca, cb) and a.same_cells(b)
        y, x = divmod(where % (h * w), w)
        x0, x1, y0, y1 = max(0, x - 2), min(w, x + 3), max(0, y - 1), min(h, y + 2)
        for wd in (a, b):
            if kind == 0:  # pour into open cells
                box = wd.mat[y0:y1, x0:x1] == 0
                wd.water[y0:y1, x0:x1][box] = 8
            elif kind == 1:  # paint rock (no water inside it)
                wd.mat[y0:y1, x0:x1] = 1
                wd.water[y0:y1, x0:x1] = 0
                wd.flags[y0:y1, x0:x1] = 0
            elif kind == 2:  # open a hole in the rock
                box = wd.mat[y0:y1, x0:x1] == 1
                wd.mat[y0:y1, x0:x1][box] = 0
        if kind == 3:
            sa.invalidate()
        else:
            sa.invalidate(x0, y0, x1, y1)
    assert a.same_cells(b)
