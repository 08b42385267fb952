"""Finding the few cells a sparse pass acts on, eight cells at a time.

A pass that acts only where some material or fluid is (fire, lava, moss) scans the world every
tick for it; cell by cell that scan cost ~0.9 ms at 1024x512 inside a loop body too big for
LLVM to vectorise, while testing whole 8-byte words of a layer costs ~0.03 ms.  ``words(cells)``
is a uint64 view of every layer's whole words (flat cell index ``8*j .. 8*j+7`` for word ``j``;
the last ``H*W % 8`` cells are the tail, checked cell by cell).  ``has_byte(word, pat)`` is the
SWAR test "some byte of ``word`` equals the byte repeated in ``pat``" (exact about whether one
does; the cells are then read one by one).
"""

from __future__ import annotations

import numba
import numpy as np

from inprofundis_tui.core.jitconfig import kernel

LOW = 0x0101010101010101
HIGH = 0x8080808080808080


def words(cells: np.ndarray) -> np.ndarray:
    """uint64 (L, H*W // 8) view of each layer's whole words (no copy)."""
    L = cells.shape[0]
    flat = cells.reshape(L, -1)
    n = flat.shape[1] // 8
    if n == 0:
        return np.zeros((L, 0), np.uint64)
    return flat[:, : n * 8].view(np.uint64)


def repeat(byte: int) -> int:
    """``byte`` in every byte of a word (the ``pat`` of ``has_byte``)."""
    return int(byte) * LOW


def has_byte_py(word, pat):
    """Plain-Python twin: Python ints borrow like 64-bit words in the low 64 bits."""
    v = int(word) ^ pat
    return ((v - LOW) & ~v & HIGH) != 0


def _has_byte(word, pat):
    v = word ^ np.uint64(pat)
    return ((v - np.uint64(LOW)) & ~v & np.uint64(HIGH)) != 0


# NUMBA_DISABLE_JIT=1 (coverage): numpy uint64 scalars would warn on the intended wrap-around
has_byte = has_byte_py if numba.config.DISABLE_JIT else kernel(_has_byte)
