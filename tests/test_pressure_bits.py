"""The pressure pass's word machinery (``simulation/pressure.py``): bit rows, the open mask read
eight cells a word, the open bits a caller keeps, the per-body verdicts kept between passes.

Each is checked against a plain per-cell or from-scratch computation, compiled and plain Python
(the python engine runs the very same source).
"""

from __future__ import annotations

import numpy as np
import pytest

from inprofundis_tui.core import hashing
from inprofundis_tui.core import materials as M
from inprofundis_tui.simulation import pressure as P
from inprofundis_tui.simulation.jitconfig import rebind
from inprofundis_tui.simulation.water import SEG

import naive

WIDTHS = [1, 5, 8, 9, 31, 32, 33, 63, 64, 65, 100]
ENGINES = ["numba", "python"]


def _pack(engine):
    return P.pack_rows_jit if engine == "numba" else P.pack_rows


def _bits_reference(a: np.ndarray, shift: int) -> np.ndarray:
    h, w = a.shape
    out = np.zeros((h + 2, (w + 31) // 32), np.int64)
    for y in range(h):
        for x in range(w):
            if (int(a[y, x]) >> shift) & 1:
                out[y + 1, x // 32] |= 1 << (x % 32)
    return out


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("width", WIDTHS)
def test_bit_rows_are_the_cells(engine, width):
    rng = np.random.default_rng(width)
    levels = rng.integers(0, M.CAPACITY + 1, size=(6, width)).astype(np.uint8)
    levels[2] = M.CAPACITY  # a full row, and one with none
    levels[3] = levels[3] % M.CAPACITY
    bits = np.zeros((8, (width + 31) // 32), np.int64)
    _pack(engine)(levels, 3, bits, 0, 6)
    assert np.array_equal(bits, _bits_reference(levels, 3))
    opn = (rng.random((6, width)) < 0.5).astype(np.uint8)
    obits = np.full((8, (width + 31) // 32), -1, np.int64)
    (P.open_bits_jit if engine == "numba" else P.open_bits)(opn, obits)
    assert np.array_equal(obits, _bits_reference(opn, 0))  # rows 0 and H + 1 cleared too


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("width", WIDTHS)
def test_open_mask_by_words_is_the_per_cell_lookup(engine, width):
    rng = np.random.default_rng(100 + width)
    mat = rng.integers(0, len(M.SOLID), size=(7, width)).astype(np.uint8)
    mat[1] = M.ROCK  # whole words of one material, solid and not
    mat[2] = M.AIR
    mat[3, : width // 2] = M.ROCK
    opn = np.full(mat.shape, 7, np.uint8)
    (P.open_mask_jit if engine == "numba" else P.open_mask)(mat, M.SOLID, opn)
    assert np.array_equal(opn, (M.SOLID[mat] == 0).astype(np.uint8))


def _world(rng, h, w):
    """Rock walls and shelves, water mostly full (large bodies) with partly filled cells."""
    mat = np.where(rng.random((h, w)) < 0.18, M.ROCK, M.AIR).astype(np.uint8)
    opn = (M.SOLID[mat] == 0).astype(np.uint8)
    water = np.where(rng.random((h, w)) < 0.6, M.CAPACITY,
                     rng.integers(0, M.CAPACITY, size=(h, w))).astype(np.uint8)
    water[rng.random((h, w)) < 0.15] = 0
    water[opn == 0] = 0
    flags = (rng.integers(0, 4, size=(h, w)) * (water > 0)).astype(np.uint8)
    return mat, opn, water, flags


def _scratch(h, w, cap=None):
    cap = cap or h * w // 2 + 8
    return (np.empty((P.RUN_ROWS, cap), np.int64), np.empty((P.BEST_ROWS, cap), np.int64),
            np.empty((5, 2 * cap), np.int64), np.zeros((h, w), np.uint8))


def _run_pass(fn, opn, obits, water, flags, segstate, seg_seen):
    h, w = water.shape
    runs, best, plog, pmark = _scratch(h, w)
    n = fn(opn, obits, water, flags, segstate, runs, best, plog, pmark, P.UNITS, seg_seen)
    assert n >= 0
    assert int(pmark.sum()) == n
    return n, plog[:, :n].copy()


def _pass_fn(engine):
    if engine == "numba":
        return P.pressure_pass_jit
    return rebind(P.pressure_pass, "pressure_pass_py", trailing_zeros=hashing.trailing_zeros64)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("shape", [(9, 5), (12, 33), (16, 64), (10, 97)])
def test_kept_open_bits_change_nothing_and_the_pass_is_the_reference(engine, shape):
    """A pass given the open bits moves exactly what a pass making its own moves, and both
    exactly what the plain reference pass (``tests/naive.py``) moves, pass after pass."""
    h, w = shape
    rng = np.random.default_rng(h * 1000 + w)
    mat, opn, water, flags = _world(rng, h, w)
    obits = np.empty((h + 2, (w + 31) // 32), np.int64)
    P.open_bits_jit(opn, obits)
    nseg = (w + SEG - 1) // SEG
    fn = _pass_fn(engine)
    moved = 0
    for _ in range(12):
        a = [water.copy(), flags.copy(), np.zeros((7, h + 1, nseg), np.int64)]
        b = [water.copy(), flags.copy(), np.zeros((7, h + 1, nseg), np.int64)]
        na, la = _run_pass(fn, opn, obits, a[0], a[1], a[2], np.full((h, nseg), -1, np.int64))
        nb, lb = _run_pass(fn, opn, np.empty((1, 1), np.int64), b[0], b[1], b[2],
                           np.full((h, nseg), -1, np.int64))
        assert na == nb and np.array_equal(la, lb)
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
        assert np.array_equal(a[2], b[2])
        g = naive.Grid.from_world(_as_world(mat, water, flags))
        naive.pressure_pass(g)
        ref_water, ref_flags = g.arrays()
        assert np.array_equal(a[0], ref_water) and np.array_equal(a[1], ref_flags)
        moved += na
        water, flags = a[0], a[1]
        # Some water falls or leaves between passes (so bodies split, join and fall).
        drop = (rng.random((h, w)) < 0.05) & (water > 0)
        water[drop] -= 1
        flags[water == 0] = 0
    assert moved > 0


def _as_world(mat, water, flags):
    from inprofundis_tui.core.world import World

    wd = World.empty(mat.shape[1], mat.shape[0], seed=1)
    wd.mat[...] = mat
    wd.water[...] = water
    wd.flags[...] = flags
    return wd


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("shape", [(14, 40), (20, 130)])
def test_kept_verdicts_equal_a_pass_from_scratch_after_random_edits(engine, shape):
    """The per-body verdicts kept between passes (``seg_seen``): after random edits, each
    reported into the write counters as the kernels report theirs, a pass that keeps them moves
    exactly what a pass from scratch (every body searched) moves."""
    h, w = shape
    rng = np.random.default_rng(h + w)
    mat, opn, water, flags = _world(rng, h, w)
    nseg = (w + SEG - 1) // SEG
    fn = _pass_fn(engine)
    segstate = np.zeros((7, h + 1, nseg), np.int64)
    seg_seen = np.full((h, nseg), -1, np.int64)
    obits = np.empty((h + 2, (w + 31) // 32), np.int64)
    P.open_bits_jit(opn, obits)
    skipped_some = False
    for step in range(40):
        # Random edits: a few cells (some steps none, so that the kept verdicts are used).
        for _ in range(int(rng.integers(0, 4)) if step % 3 else 0):
            y, x = int(rng.integers(0, h)), int(rng.integers(0, w))
            if opn[y, x]:
                water[y, x] = int(rng.integers(0, M.CAPACITY + 1))
                flags[y, x] = 0 if water[y, x] == 0 else flags[y, x]
                segstate[1, y, x // SEG] += 1
                segstate[5, y, 0] += 1
        fresh = [water.copy(), flags.copy(), segstate.copy()]
        nf, lf = _run_pass(fn, opn, obits, fresh[0], fresh[1], fresh[2],
                           np.full((h, nseg), -1, np.int64))
        if step and np.any(segstate[1, :h] == seg_seen):
            skipped_some = True  # some segments unwritten since: their bodies keep a verdict
        nk, lk = _run_pass(fn, opn, obits, water, flags, segstate, seg_seen)
        assert nk == nf and np.array_equal(lk, lf)
        assert np.array_equal(water, fresh[0]) and np.array_equal(flags, fresh[1])
    assert skipped_some
