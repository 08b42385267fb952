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
from inprofundis_tui.core.jitconfig import rebind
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


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("width", [1, 7, 8, 9, 64, 100])
def test_same_bytes_sees_any_one_differing_byte(engine, width):
    """``same_bytes`` (a row's words xor-reduced before its one test) against numpy's compare:
    equal arrays, and one byte changed anywhere -- in a word or in a row's last W % 8 cells."""
    fn = P.same_bytes_jit if engine == "numba" else P.same_bytes
    rng = np.random.default_rng(width)
    a = rng.integers(0, 256, size=(6, width), dtype=np.uint8)
    assert fn(a, a.copy())
    for y, x in [(0, 0), (5, width - 1), (3, width // 2)] + [
            (int(rng.integers(0, 6)), int(rng.integers(0, width))) for _ in range(6)]:
        b = a.copy()
        b[y, x] ^= 1 << int(rng.integers(0, 8))
        assert not fn(a, b) and not fn(b, a)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_pass_without_room_writes_nothing_and_forgets_the_verdicts(engine):
    """More runs than ``runs`` holds: -1, nothing written, every (row, segment) counted as
    written (the caller grows the scratch and runs the pass again, from scratch)."""
    h, w = 10, 40
    mat, opn, water, flags = _world(np.random.default_rng(7), h, w)
    nseg = (w + SEG - 1) // SEG
    fn = _pass_fn(engine)
    obits = np.empty((h + 2, (w + 31) // 32), np.int64)
    P.open_bits_jit(opn, obits)
    seg = np.zeros((7, h + 1, nseg), np.int64)
    seen = np.zeros((h, nseg), np.int64)  # as after a pass that saw these counters
    runs, best, plog, pmark = _scratch(h, w, cap=2)
    w0, f0 = water.copy(), flags.copy()
    assert fn(opn, obits, water, flags, seg, runs, best, plog, pmark, P.UNITS, seen) == -1
    assert np.array_equal(water, w0) and np.array_equal(flags, f0)
    assert not pmark.any() and not seg.any() and (seen == -1).all()
    fresh = [w0.copy(), f0.copy(), seg.copy()]
    n, log = _run_pass(fn, opn, obits, water, flags, seg, seen)
    nf, logf = _run_pass(fn, opn, obits, *fresh, np.full((h, nseg), -1, np.int64))
    assert n == nf > 0 and np.array_equal(log, logf) and np.array_equal(water, fresh[0])


@pytest.mark.parametrize("engine", ENGINES)
def test_open_bits_kept_in_the_validity_words_follow_the_rock(engine):
    """``water.pressure_state``'s validity words keep the open mask's bit rows (made with the
    mask, by ``pressure_pre_kept`` and by ``water_ticks_with``): with them or without them
    (two validity words: the pass makes its own), the same worlds, logs and counts, through
    rock edits and both callers taking turns on the same kept state."""
    from inprofundis_tui.simulation import water as W

    h, w = 12, 70
    rng = np.random.default_rng(3)
    mat, opn, water, flags = _world(rng, h, w)
    nseg = (w + SEG - 1) // SEG
    nw = (w + 31) // 32
    pre = W.pressure_pre_function(engine)
    ticks = W.water_ticks_with_jit if engine == "numba" else W.python_ticks(with_params=True)
    corr = P.changed_correction_jit if engine == "numba" else P.changed_correction
    sims = []
    for room in (True, False):
        sims.append(dict(mat=mat.copy(), water=water.copy(), flags=flags.copy(),
                         seg=np.zeros((7, h + 1, nseg), np.int64),
                         psave=np.zeros((4, h, w), np.uint8),
                         pvalid=np.zeros(2 + (h + 2) * nw if room else 2, np.int64)))
    kept_used = False
    for step in range(12):
        if step % 4 == 3:  # a rock edit: a dry open cell becomes rock, a rock cell opens
            dry = np.argwhere((M.SOLID[sims[0]["mat"]] == 0) & (sims[0]["water"] == 0))
            rock = np.argwhere(M.SOLID[sims[0]["mat"]] != 0)
            fill = tuple(dry[int(rng.integers(len(dry)))])
            dig = tuple(rock[int(rng.integers(len(rock)))])
            for s in sims:
                s["mat"][fill] = M.ROCK
                s["mat"][dig] = M.AIR
        got = []
        for s in sims:
            if step % 2 == 0:
                n, plog = pre(s["mat"], s["water"], s["flags"], M.SOLID, s["seg"], s["psave"],
                              s["pvalid"])
                out = [n, plog[:, :n].copy()]
                if n > 0:
                    corr(s["water"], s["flags"], plog, s["psave"][3], n)
            else:
                c = np.zeros(2, np.int64)
                ticks(s["mat"], s["water"], s["flags"], M.SOLID, 5, step, W.RULES_PRESSURE,
                      np.zeros(w, np.int64), np.zeros((8, w), np.int64), np.zeros(2, np.int64),
                      s["seg"], c, P.UNITS, P.EVERY, s["psave"], s["pvalid"], 0)
                out = [c]
            got.append(out + [s["water"].copy(), s["flags"].copy(), s["psave"][:3].copy(),
                              s["pvalid"][:2].copy()])
        diff = [i for i, (x, y) in enumerate(zip(*got)) if not np.array_equal(x, y)]
        assert not diff, f"step {step}: {diff} {got[0][0]} {got[1][0]}"
        kept = P.kept_open_bits(sims[0]["pvalid"], h, w)
        assert kept.shape == (h + 2, nw)
        assert P.kept_open_bits(sims[1]["pvalid"], h, w).shape == (1, 1)
        if sims[0]["pvalid"][1] == 1:
            want = np.empty((h + 2, nw), np.int64)
            P.open_bits_jit(sims[0]["psave"][2], want)
            assert np.array_equal(kept, want)
            kept_used = True
        assert not sims[0]["psave"][3].any()  # the pass's marks are cleared
    assert kept_used
