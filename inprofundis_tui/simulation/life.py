"""Conway's Life, B3/S23 (SPEC section 8): an in-place kernel with placeholder states, and a plain
double-buffered kernel to compare it with.

The article opens with Life to make one point: every cell must be updated "at once", so a
program either keeps a second grid and swaps it in at the end of the tick, or updates the one
grid in place with *placeholder values* -- "alive now, dying" and "dead now, being born" -- that
the cells still to be visited can read as the current state.  Both are here:

- ``LifeBoard`` (the placeholder trick, the one ``inprofundis life`` runs).  Every cell is one
  byte holding two bits: the state *now* and the state *next*.  The four values are the
  article's placeholders -- stays dead, alive-but-dying, dead-but-being-born, stays alive.  A
  tick reads only the "now" bit of the neighbours (so a neighbour already decided this tick still
  reads as its current state) and writes the "next" bit.  Instead of a fix-up pass that turns
  placeholders into plain states, the two bits swap roles at the end of the tick (``phase``):
  the "next" bit simply *is* the next tick's "now" bit, and the stale bit is overwritten when the
  cell is decided again.  One pass, one grid, no copy.
- ``FixupBoard``: the same placeholders the article's literal way -- "next" always in bit 1,
  then a second pass over the grid turns placeholders into plain states.  Kept for the bench.
- ``life_tick_double`` (the reference for speed): reads grid A (0/1 bytes), writes grid B,
  the caller swaps them.

Which is faster (``inprofundis bench --only life``, 1024x1024 soup, one thread, a shared
machine): the phase swap and double buffering run within a few percent of each other (both
~0.095 ms a tick, ~1.1e10 cell-updates/s); the fix-up pass costs 15-30% more.  Placeholders
cost a mask per neighbour row read and a merge per write, double buffering a second grid's
worth of memory traffic; at 1 MiB a grid both fit the cache, so they come out even.

Speed (target: a 1024x1024 soup at >= 1e9 cell-updates/s on one thread).  Cells are bytes, but
the kernels work on 64-bit words, eight cells at a time (SWAR): a neighbour count never exceeds
9, so eight counts add side by side in one word without carries, and "count == 3" is an exact
per-byte zero test.  Each row is two loops that LLVM vectorises further (here into 256-bit AVX2 code, 32 cells an
instruction, as numba's ``inspect_asm`` shows):
column sums of three rows into a row buffer, then the horizontal sum of three neighbouring
columns (the running neighbour sum of a row) and the rule, branch-free.  Nothing in the inner
loop depends on the board's contents, so a tick costs the same for any pattern (skipping dead
regions was not needed for the target and is not done: a sparse board costs as much as a soup).

Borders.  The grid carries a one-cell halo all round (plus padding to a whole word on the
right).  Dead border: the halo is cleared before each tick (the kernel writes "next" bits into
it like into any other byte).  ``--wrap``: before each tick the halo columns and rows are
copied from the opposite edges, which makes the board a torus.

Byte order: a word's lowest byte is the leftmost cell on a little-endian machine;
``shift_left_cells`` and ``shift_right_cells`` (which bring in the left and right neighbours)
swap their shifts on a big-endian one, so the result is the same everywhere.

Every kernel is plain Python in numba's subset; the ``*_py`` functions are the same source run
by the interpreter (numpy uint64 scalars wrap exactly like machine words; ``engine="python"``),
used by the tests to check that the source itself, not only its compilation, is right.
"""

from __future__ import annotations

import sys

import numpy as np

from inprofundis_tui.core.jitconfig import kernel, rebind

U = np.uint64
M01 = U(0x0101010101010101)  # bit 0 of every byte
M7F = U(0x7F7F7F7F7F7F7F7F)
M80 = U(0x8080808080808080)  # bit 7 of every byte
K3 = U(0x0303030303030303)  # "3" in every byte
K4 = U(0x0404040404040404)
B0 = U(0)
B1 = U(1)
B7 = U(7)
B8 = U(8)
B56 = U(56)
LITTLE = sys.byteorder == "little"


def _shift_left_cells(v, vprev):
    """Cell x of the result is cell x-1 of the row (the left neighbour), in byte-lane order."""
    if LITTLE:
        return (v << B8) | (vprev >> B56)
    return (v >> B8) | (vprev << B56)


def _shift_right_cells(v, vnext):
    """Cell x of the result is cell x+1 of the row (the right neighbour)."""
    if LITTLE:
        return (v >> B8) | (vnext << B56)
    return (v << B8) | (vnext >> B56)


def _zero_bytes(t):
    """0x80 in every byte of ``t`` that is zero, 0 elsewhere (exact for bytes <= 0x7F)."""
    return ~(((t & M7F) + M7F) | t) & M80


shift_left_cells = kernel(_shift_left_cells)
shift_right_cells = kernel(_shift_right_cells)
zero_bytes = kernel(_zero_bytes)


def _halo(cells, width, height, wrap):
    """Set the halo (row 0, row height+1, column 0, column width+1) before a tick: copies of the
    opposite edges for a torus, else dead (whole bytes: only the "now" bit matters to a tick)."""
    if wrap:
        for y in range(1, height + 1):
            cells[y, 0] = cells[y, width]
            cells[y, width + 1] = cells[y, 1]
        for x in range(cells.shape[1]):
            cells[0, x] = cells[height, x]
            cells[height + 1, x] = cells[1, x]
    else:
        for y in range(1, height + 1):
            cells[y, 0] = 0
            cells[y, width + 1] = 0


halo = kernel(_halo)


NOW = B0  # the bit holding the state now; folded into a constant per specialisation (below)


def life_tick_inplace(cells, words, vbuf, width, height, wrap):
    """One B3/S23 tick in place: reads bit ``NOW`` of every byte (the state now), writes the
    other bit (the state next) and keeps bit ``NOW``.  ``words`` is ``cells`` viewed as uint64
    (same memory); ``vbuf`` is a uint64 row buffer of ``words.shape[1] + 2`` words whose ends
    stay 0.  Compiled once per value of ``NOW`` (a constant shift measured ~8% faster than a
    variable one on the 1024x1024 soup); the caller alternates them."""
    halo(cells, width, height, wrap)
    nw = words.shape[1]
    p = NOW
    q = B1 - NOW
    keep = M01 << p
    for y in range(1, height + 1):
        # Column sums of the three rows' "now" bits; row y-1 is already decided this tick, but
        # its "now" bit is kept: the placeholder reads as the current state.
        for k in range(nw):
            vbuf[k + 1] = (
                ((words[y - 1, k] >> p) & M01) + ((words[y, k] >> p) & M01)
                + ((words[y + 1, k] >> p) & M01)
            )
        for k in range(nw):
            v = vbuf[k + 1]
            n = shift_left_cells(v, vbuf[k]) + v + shift_right_cells(v, vbuf[k + 2])  # 9 cells
            b = words[y, k]
            alive = ((b >> p) & M01) << B7
            born_or_kept = zero_bytes(n ^ K3) | (zero_bytes(n ^ K4) & alive)
            words[y, k] = (b & keep) | ((born_or_kept >> B7) << q)
    return 0


def life_tick_double(src, dst, swords, dwords, vbuf, width, height, wrap):
    """One B3/S23 tick double-buffered: ``src`` (0/1 bytes) -> ``dst``; ``swords``/``dwords``
    are the uint64 views.  The reference the placeholder kernel is compared with."""
    halo(src, width, height, wrap)
    nw = swords.shape[1]
    for y in range(1, height + 1):
        for k in range(nw):
            vbuf[k + 1] = swords[y - 1, k] + swords[y, k] + swords[y + 1, k]
        for k in range(nw):
            v = vbuf[k + 1]
            n = shift_left_cells(v, vbuf[k]) + v + shift_right_cells(v, vbuf[k + 2])
            alive = swords[y, k] << B7
            dwords[y, k] = (zero_bytes(n ^ K3) | (zero_bytes(n ^ K4) & alive)) >> B7
    return 0


def life_run_inplace(cells, words, vbuf, width, height, wrap, phase, ticks):
    """``ticks`` in-place ticks; returns the final phase."""
    for _ in range(ticks):
        if phase == 0:
            life_tick_now0(cells, words, vbuf, width, height, wrap)
        else:
            life_tick_now1(cells, words, vbuf, width, height, wrap)
        phase = 1 - phase
    return phase


def life_run_fixup(cells, words, vbuf, width, height, wrap, ticks):
    """``ticks`` in-place ticks the article's literal way: the placeholders are always written in
    bit 1 and a second pass over the grid turns them into plain states (``>> 1``).  Kept to
    measure what the phase swap of ``life_run_inplace`` saves."""
    nw = words.shape[1]
    for _ in range(ticks):
        life_tick_now0(cells, words, vbuf, width, height, wrap)
        for y in range(1, height + 1):
            for k in range(nw):
                words[y, k] = words[y, k] >> B1
    return 0


def life_run_double(a, b, awords, bwords, vbuf, width, height, wrap, ticks):
    """``ticks`` double-buffered ticks; returns 0 if the result is in ``a``, 1 if in ``b``."""
    which = 0
    for _ in range(ticks):
        if which == 0:
            life_tick_double(a, b, awords, bwords, vbuf, width, height, wrap)
        else:
            life_tick_double(b, a, bwords, awords, vbuf, width, height, wrap)
        which = 1 - which
    return which


life_tick_now0_jit = kernel(rebind(life_tick_inplace, "life_tick_now0", NOW=B0))
life_tick_now1_jit = kernel(rebind(life_tick_inplace, "life_tick_now1", NOW=B1))
life_tick_double_jit = kernel(life_tick_double)
life_run_inplace_jit = kernel(rebind(life_run_inplace, life_tick_now0=life_tick_now0_jit,
                                     life_tick_now1=life_tick_now1_jit))
life_run_double_jit = kernel(rebind(life_run_double, life_tick_double=life_tick_double_jit))
life_run_fixup_jit = kernel(rebind(life_run_fixup, life_tick_now0=life_tick_now0_jit))


def _python_twin(fn, name, **overrides):
    """``fn``'s source run by the interpreter, every callee its plain-Python source too."""
    helpers = dict(
        shift_left_cells=_shift_left_cells, shift_right_cells=_shift_right_cells,
        zero_bytes=_zero_bytes, halo=_halo,
    )
    return rebind(fn, name, **helpers, **overrides)


life_tick_now0_py = _python_twin(life_tick_inplace, "life_tick_now0_py", NOW=B0)
life_tick_now1_py = _python_twin(life_tick_inplace, "life_tick_now1_py", NOW=B1)
life_tick_double_py = _python_twin(life_tick_double, "life_tick_double_py")
life_run_inplace_py = rebind(life_run_inplace, "life_run_inplace_py",
                             life_tick_now0=life_tick_now0_py, life_tick_now1=life_tick_now1_py)
life_run_fixup_py = rebind(life_run_fixup, "life_run_fixup_py", life_tick_now0=life_tick_now0_py)
life_run_double_py = rebind(life_run_double, "life_run_double_py",
                            life_tick_double=life_tick_double_py)


def _padded(width: int, height: int) -> np.ndarray:
    """A zeroed (height + 2) x (width + 2 rounded up to whole words) byte grid."""
    wp = (width + 2 + 7) // 8 * 8
    return np.zeros((height + 2, wp), np.uint8)


class LifeBoard:
    """A W x H Life board run by the in-place placeholder kernel (numba, or the same source
    interpreted with ``engine="python"``)."""

    def __init__(self, board: np.ndarray, wrap: bool = False, engine: str = "numba"):
        board = np.asarray(board)
        if board.ndim != 2 or board.shape[0] < 1 or board.shape[1] < 1:
            raise ValueError("a Life board is a non-empty 2D array")
        self.height, self.width = board.shape
        self.wrap = bool(wrap)
        self.engine = engine
        self.cells = _padded(self.width, self.height)
        self.cells[1 : self.height + 1, 1 : self.width + 1] = board != 0
        self.words = self.cells.view(np.uint64)
        self.vbuf = np.zeros(self.words.shape[1] + 2, np.uint64)
        self.phase = 0
        self.tick = 0

    def step(self, ticks: int = 1) -> None:
        run = life_run_inplace_jit if self.engine == "numba" else life_run_inplace_py
        self.phase = int(run(self.cells, self.words, self.vbuf, self.width, self.height,
                             self.wrap, self.phase, int(ticks)))
        self.tick += int(ticks)

    def board(self) -> np.ndarray:
        """The current state, H x W uint8 0/1 (a copy)."""
        inner = self.cells[1 : self.height + 1, 1 : self.width + 1]
        return ((inner >> self.phase) & 1).astype(np.uint8)

    def population(self) -> int:
        return int(np.count_nonzero(self.board()))


class FixupBoard(LifeBoard):
    """The same in-place kernel with a fix-up pass after every tick instead of the phase swap
    (the article's wording, for the speed comparison; ``phase`` stays 0)."""

    def step(self, ticks: int = 1) -> None:
        run = life_run_fixup_jit if self.engine == "numba" else life_run_fixup_py
        run(self.cells, self.words, self.vbuf, self.width, self.height, self.wrap, int(ticks))
        self.tick += int(ticks)


class DoubleBufferedBoard:
    """The same board run by the plain double-buffered kernel (speed reference, also tested)."""

    def __init__(self, board: np.ndarray, wrap: bool = False, engine: str = "numba"):
        board = np.asarray(board)
        self.height, self.width = board.shape
        self.wrap = bool(wrap)
        self.engine = engine
        self.a = _padded(self.width, self.height)
        self.a[1 : self.height + 1, 1 : self.width + 1] = board != 0
        self.b = np.zeros_like(self.a)
        self.vbuf = np.zeros(self.a.shape[1] // 8 + 2, np.uint64)
        self.tick = 0

    def step(self, ticks: int = 1) -> None:
        run = life_run_double_jit if self.engine == "numba" else life_run_double_py
        which = run(self.a, self.b, self.a.view(np.uint64), self.b.view(np.uint64), self.vbuf,
                    self.width, self.height, self.wrap, int(ticks))
        if which:
            self.a, self.b = self.b, self.a
        self.tick += int(ticks)

    def board(self) -> np.ndarray:
        return self.a[1 : self.height + 1, 1 : self.width + 1].copy()


def board_hash(board: np.ndarray) -> str:
    """A stable digest of a board (its size and 0/1 bytes), truncated like ``World.state_hash``."""
    import hashlib

    h = hashlib.sha256()
    h.update(np.int64([board.shape[1], board.shape[0]]).tobytes())
    h.update(np.ascontiguousarray(board != 0, np.uint8).tobytes())
    return h.hexdigest()[:16]


def random_soup(width: int, height: int, seed: int, density: float = 0.5) -> np.ndarray:
    """A deterministic random board: each cell alive with probability ``density`` (PCG64)."""
    rng = np.random.Generator(np.random.PCG64(seed))
    return (rng.random((height, width)) < density).astype(np.uint8)


def compile_kernels() -> None:
    """Compile (or load from cache) both kernels on a tiny board, so timing excludes JIT."""
    tiny = np.zeros((3, 3), np.uint8)
    for wrap in (False, True):
        LifeBoard(tiny, wrap).step(1)
        FixupBoard(tiny, wrap).step(1)
        DoubleBufferedBoard(tiny, wrap).step(1)
