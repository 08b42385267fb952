"""The gas kernel's scan structure (simulation/gases.py): per row, branch-free lists of the
cells holding gas and steam, the condensation rolls of every steam cell drawn before the scan,
flat views.  Checked against the naive reference (tests/naive.py: a full per-cell scan, the
rolls drawn at each cell's turn) tick by tick on random worlds wider than the reference tests'
(many words a row, W a multiple of 8 or not, tails), and with a condensation chance raised so
that rolls succeed often: several units of a cell at once, units beyond the fourth (the second
hash), the liquid room capping them.  Both engines; the CI's coverage run repeats it all with
``NUMBA_DISABLE_JIT=1``."""

from __future__ import annotations

import numpy as np
import pytest

import naive
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation import gases
from inprofundis_tui.simulation import rowsleep as RS
from inprofundis_tui.simulation.engine import seed32
from inprofundis_tui.core.hashjit import PY_HASH
from inprofundis_tui.core.jitconfig import kernel, rebind

HOT = 100  # a condensation chance in 256 (the rule's is gases.CONDENSE_CHANCE)
_hot = {}


def hot_kernel(engine: str):
    """The gas kernel with condensation chance HOT: the same source, compiled or plain."""
    if engine not in _hot:
        over = dict(CONDENSE_CHANCE=HOT, CHANCE4=HOT * gases.LOW4)
        if engine == "numba":
            _hot[engine] = kernel(rebind(gases.gas_tick, "gas_tick_hot_test", int=np.int64,
                                         **over))
        else:
            _hot[engine] = rebind(gases.gas_tick, "gas_tick_hot_test_py", **PY_HASH, **over)
    return _hot[engine]


def random_world(rng, w: int, h: int, steam_share: float, wet: bool) -> World:
    world = World.empty(w, h, seed=int(rng.integers(0, 2**40)))
    world.tick = int(rng.integers(0, 2**31))
    roll = rng.random((h, w))
    world.mat[roll < 0.15] = M.ROCK
    world.mat[(roll >= 0.15) & (roll < 0.18)] = M.SAND
    world.mat[(roll >= 0.18) & (roll < 0.2)] = M.MOSS
    open_ = ~world.solid
    tot = np.where(open_ & (rng.random((h, w)) < 0.6), rng.integers(1, 9, (h, w)), 0)
    part = (rng.random((h, w)) * (tot + 1)).astype(int)
    steam = np.where(rng.random((h, w)) < steam_share, tot, part)
    world.steam[:] = np.minimum(steam, tot)
    world.gas[:] = tot - world.steam
    if wet:
        liq = np.where(open_ & (rng.random((h, w)) < 0.5), rng.integers(0, 9, (h, w)), 0)
        world.water[:] = liq // 2
        world.oil[:] = (liq - liq // 2) // 2
        world.lava[:] = np.where(open_, rng.integers(0, 2, (h, w)), 0) * (liq == 0)
    world.validate()
    return world


def run_against_reference(world: World, ticks: int, fn, engine: str) -> None:
    ref = naive.Layers.from_world(world)
    ledger = [[0, 0] for _ in range(M.NFLUID)]
    led = np.zeros((M.NFLUID, 2), np.int64)
    solid = M.SOLID.copy()
    mark = np.zeros(world.width, np.int64)
    rs = RS.RowSleep(world.height)  # all awake
    seen = rs.seen_for("gases")
    for t in range(ticks):
        seen[:] = -1
        fn(world.mat, world.steam, world.gas, world.water, world.oil, world.lava, solid,
           seed32(world.seed), world.tick, mark, led, rs.wm, rs.wl, rs.wg, seen,
           rs.begin_pass(), rs.stats)
        world.tick += 1
        naive.gas_tick(ref, ledger)
        where = np.argwhere(world.cells != ref.array())
        assert where.size == 0, (f"{engine} tick {t}: first difference (layer, y, x) "
                                 f"{where[0].tolist()}")
        assert led.tolist() == ledger, f"{engine} tick {t}"


WIDE = [8, 9, 16, 63, 64, 65, 131, 200]


@pytest.mark.parametrize("engine", ["numba", "python"])
@pytest.mark.parametrize("width", WIDE)
def test_wide_worlds_match_the_reference_every_tick(width, engine):
    rng = np.random.default_rng(1000 + width)
    fn = gases.gas_tick_jit if engine == "numba" else gases.gas_tick_py
    for k in range(3):
        world = random_world(rng, width, int(rng.integers(1, 7)), (0.0, 0.5, 1.0)[k], k > 0)
        run_against_reference(world, 6, fn, engine)


@pytest.mark.parametrize("engine", ["numba", "python"])
@pytest.mark.parametrize("width", [7, 33, 64, 97])
def test_condensing_often_matches_the_reference_every_tick(width, engine, monkeypatch):
    """A chance of HOT in 256: most steam cells condense several units a tick, up to all
    eight, and the cell's liquid room stops them (wet worlds)."""
    monkeypatch.setattr(naive, "CONDENSE_CHANCE", HOT)
    rng = np.random.default_rng(2000 + width)
    made = 0
    for k in range(3):
        world = random_world(rng, width, int(rng.integers(2, 6)), 0.8, k != 1)
        before = int(world.steam.sum())
        run_against_reference(world, 5, hot_kernel(engine), engine)
        made += before - int(world.steam.sum())
    assert made > 0  # the rolls did succeed (and matched the reference's)
