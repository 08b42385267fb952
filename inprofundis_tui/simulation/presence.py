"""What a world holds, cheaply: which layers are non-zero and which active materials occur.

The engine switches phenomenon passes on by what is present (``simulation.passes``), at the
start of every ``step`` call, so this must cost little next to a tick: whole 8-byte words are
OR-reduced per layer, and the ``mat`` layer is searched for each active material with the
SWAR "has a byte equal to k" test, one word at a time (no per-cell work).
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.jitconfig import kernel
from inprofundis_tui.core.world import LAYER_NAMES, World

LOW = 0x0101010101010101
HIGH = np.uint64(0x8080808080808080)
BLOCK = 1024  # words OR-ed between the early-exit tests


def scan(words, tail, mats, out_layers, out_mats):
    """words: uint64 (L, n) view of each layer's whole words; tail: uint8 (L, t) the bytes
    after them.  out_layers[k] = 1 if layer k holds anything; out_mats[i] = 1 if material
    mats[i] occurs in layer 0 (mat)."""
    L = words.shape[0]
    n = words.shape[1]
    for k in range(1, L):
        # OR-reduce a block of words at a time (vectorised), stopping at the first block that
        # holds anything: a layer that is present usually says so in its first few blocks.
        acc = np.uint64(0)
        for j0 in range(0, n, BLOCK):
            j1 = j0 + BLOCK if j0 + BLOCK < n else n
            for j in range(j0, j1):
                acc |= words[k, j]
            if acc != 0:
                break
        t = 0
        for j in range(tail.shape[1]):
            t |= tail[k, j]
        out_layers[k] = 1 if (acc != 0 or t != 0) else 0
    for i in range(mats.shape[0]):
        m = mats[i]
        pat = np.uint64(m * LOW)
        found = 0
        for j in range(n):
            x = words[0, j] ^ pat  # bytes equal to m become zero bytes
            if ((x - np.uint64(LOW)) & ~x & HIGH) != 0:
                found = 1
                break
        if found == 0:
            for j in range(tail.shape[1]):
                if tail[0, j] == m:
                    found = 1
                    break
        out_mats[i] = found


scan_jit = kernel(scan)
_ACTIVE = np.array(M.ACTIVE_MATERIALS, np.int64)


def present(world: World, engine: str = "numba") -> dict[str, bool]:
    """Layer name -> holds anything; active material name -> occurs (inert ones: False)."""
    cells = world.cells
    L = cells.shape[0]
    flat = cells.reshape(L, -1)
    n = flat.shape[1] // 8
    words = flat[:, : n * 8].view(np.uint64) if n else np.zeros((L, 0), np.uint64)
    tail = np.ascontiguousarray(flat[:, n * 8 :])
    out_layers = np.zeros(L, np.uint8)
    out_mats = np.zeros(len(_ACTIVE), np.uint8)
    if engine == "numba":
        scan_jit(words, tail, _ACTIVE, out_layers, out_mats)
    else:  # the same facts with numpy (the python engine runs no JIT at all)
        for k in range(1, L):
            out_layers[k] = bool(flat[k].any())
        for i, m in enumerate(_ACTIVE):
            out_mats[i] = bool((flat[0] == m).any())
    out = {name: bool(out_layers[k]) for k, name in enumerate(LAYER_NAMES) if k > 0}
    for i, m in enumerate(_ACTIVE):
        out[str(M.MATERIALS["name"][m])] = bool(out_mats[i])
    return out


_WATER_LAYER = LAYER_NAMES.index("water")
_FLAGS_LAYER = LAYER_NAMES.index("flags")
#: The row bits the water kernel can change (it moves water and writes flow flags).
WATER_ROW_BITS = (1 << _WATER_LAYER) | (1 << _FLAGS_LAYER)


def present_rows(world: World, rows, engine: str = "numba") -> dict[str, bool]:
    """``present``, kept row by row in ``rows`` (a ``rowsleep.RowSleep``): only the rows
    stamped as written since the last call are rescanned (``rowsleep.row_bits``), then the
    rows' bits are OR-ed.  Exact as long as every write is stamped (the pipeline's kernels
    and ``Simulator.invalidate`` do; the fast path keeps its rows' water bits set)."""
    from inprofundis_tui.simulation import rowsleep as RS

    fn = RS.row_bits_jit if engine == "numba" else RS.row_bits_numpy
    fn(world.cells, rows.wm, rows.wl, rows.wg, rows.wt, rows.pres_clock, _ACTIVE, rows.rowbits,
       RS.GROUP_LAYERS)
    rows.pres_clock = rows.since()
    acc = int(np.bitwise_or.reduce(rows.rowbits)) if len(rows.rowbits) else 0
    out = {name: bool(acc >> k & 1) for k, name in enumerate(LAYER_NAMES) if k > 0}
    for i, m in enumerate(_ACTIVE):
        out[str(M.MATERIALS["name"][m])] = bool(acc >> (16 + i) & 1)
    return out
