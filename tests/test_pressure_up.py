"""The bottom-up pressure pass (``simulation/pressure_up.py``) equals ``pressure.pressure_pass``:
the same water, flags, write counters and log, however its rows are cut into pieces."""

from __future__ import annotations

import numpy as np
import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.simulation import pressure as P
from inprofundis_tui.simulation import pressure_up as U

SEG = P.SEG


def random_world(rng, h, w):
    """Rock, open cells and water biased towards full cells (so bodies form): shelves, pools,
    columns, the awkward widths."""
    solid = rng.random((h, w)) < rng.uniform(0.0, 0.45)
    water = np.zeros((h, w), np.uint8)
    roll = rng.random((h, w))
    full_share = rng.uniform(0.1, 0.7)
    water[roll < full_share] = 8
    part = (roll >= full_share) & (roll < full_share + rng.uniform(0.0, 0.3))
    if rng.random() < 0.5:
        water[part] = rng.integers(0, 8, size=int(part.sum()), dtype=np.uint8)
    else:  # few distinct levels: many equal heads, so the tie rules decide
        water[part] = rng.choice(np.array([0, 2, 5], np.uint8), size=int(part.sum()))
    if rng.random() < 0.3:  # pools: full below a line, rock shelves above
        line = int(rng.integers(0, h + 1))
        water[line:][~solid[line:]] = 8
    water[solid] = 0
    flags = (rng.integers(0, 4, size=(h, w)) * (water > 0)).astype(np.uint8)
    mat = np.where(solid, M.ROCK, M.AIR).astype(np.uint8)
    return mat, water, flags


def reference(mat, water, flags, units=P.UNITS):
    h, w = water.shape
    opn = P.open_mask_and_bits(mat, M.SOLID)[0]
    seg = np.zeros((7, h + 1, (w + SEG - 1) // SEG), np.int64)
    cap = h * ((w + 1) // 2) + 64
    runs = np.empty((P.RUN_ROWS, cap), np.int64)
    best = np.empty((P.BEST_ROWS, cap), np.int64)
    plog = np.empty((5, 2 * cap), np.int64)
    pmark = np.zeros((h, w), np.uint8)
    seen = np.full((h, seg.shape[2]), -1, np.int64)
    wa, fa = water.copy(), flags.copy()
    n = P.pressure_pass_jit(opn, np.empty((1, 1), np.int64), wa, fa, seg, runs, best, plog,
                            pmark, units, seen)
    log = sorted(tuple(int(v) for v in plog[:, i]) for i in range(n))
    return wa, fa, seg, log, pmark


def bottom_up(mat, water, flags, cuts, rng=None, units=P.UNITS):
    """The pass in pieces: rows taken down to each of ``cuts`` (decreasing), then to 0.  With
    ``rng``, after each piece the rows at and below the bound it returned are saved and then
    overwritten with garbage, as a scan running there would change them; they are put back at
    the end.  The result can only equal the whole pass's if the pass never reads or writes a
    row again once it has let the scan have it."""
    h, w = water.shape
    opn, ob = P.open_mask_and_bits(mat, M.SOLID)
    seg = np.zeros((7, h + 1, (w + SEG - 1) // SEG), np.int64)
    s = U.UpScratch(h, w, U.run_cap(h, w, int(water.sum())))
    wa, fa = water.copy(), flags.copy()
    U.up_begin_jit(wa, s.fb, s.lhead, s.st)
    given = h  # rows >= given belong to the scan
    saved_w, saved_f = wa.copy(), fa.copy()
    for y_stop in list(cuts) + [0]:
        low = int(U.up_rows_jit(opn, ob, wa, fa, seg, s.fb, s.runs, s.rowstart, s.rowend,
                                s.body, s.pend, s.plog, s.pmark, s.lhead, s.lnext, s.st, y_stop,
                                units))
        assert 0 <= low <= given  # the bound only moves up
        if rng is not None and low < given:
            saved_w[low:given] = wa[low:given]
            saved_f[low:given] = fa[low:given]
            wa[low:given] = rng.integers(0, 9, size=(given - low, w), dtype=np.uint8)
            fa[low:given] = rng.integers(0, 4, size=(given - low, w), dtype=np.uint8)
        given = low
    assert given == 0 and s.st[2] == 0  # done: every row given, no move left
    if rng is not None:
        wa[:], fa[:] = saved_w, saved_f
    n = int(s.st[3])
    log = sorted(tuple(int(v) for v in s.plog[:, i]) for i in range(n))
    return wa, fa, seg, log, s


@pytest.mark.parametrize("seed", range(120))
def test_equals_pressure_pass_whole_and_in_pieces(seed):
    rng = np.random.default_rng(seed)
    h = int(rng.integers(1, 24))
    w = int(rng.integers(1, 80))
    mat, water, flags = random_world(rng, h, w)
    ref = reference(mat, water, flags)
    ncut = int(rng.integers(0, 6))
    cuts = sorted({int(c) for c in rng.integers(0, h + 1, size=ncut)}, reverse=True)
    if seed % 3 == 0:
        cuts = list(range(h - 1, 0, -1))  # a row at a time: the bound checked at every row
    wa, fa, seg, log, s = bottom_up(mat, water, flags, cuts, rng)
    assert np.array_equal(wa, ref[0])
    assert np.array_equal(fa, ref[1])
    assert np.array_equal(seg, ref[2])
    assert log == ref[3]
    assert np.array_equal(s.pmark, ref[4])


def test_scratch_refuses_worlds_its_keys_cannot_number():
    """A candidate's value and scan key share one int64, and its column 29 bits: the scratch
    says so up front for a world beyond that (none that fits in memory is)."""
    with pytest.raises(ValueError, match="too large"):
        U.UpScratch(1, (1 << 29) + 1, 1)
    with pytest.raises(ValueError, match="too large"):
        U.UpScratch(1 << 20, 1 << 20, 1)
    assert U.UpScratch(3, 5, 4).fits(3, 5, 4)
