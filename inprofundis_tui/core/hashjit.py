"""numba-compiled versions of ``core.hashing`` (same source, compiled callees), and the bit
intrinsics whose plain-Python twins live in ``core.hashing``.

With ``NUMBA_DISABLE_JIT=1`` (coverage runs) intrinsics cannot run, so the plain-Python twins
stand in for them and every kernel runs as ordinary Python.
"""

import numba

from inprofundis_tui.core import hashing as _h
from inprofundis_tui.core.jitconfig import kernel, rebind

if numba.config.DISABLE_JIT:
    leading_zeros = _h.leading_zeros64
    trailing_zeros = _h.trailing_zeros64
else:
    from numba.cpython.unsafe.numbers import leading_zeros, trailing_zeros  # noqa: F401

mix32 = kernel(_h.mix32)
hash4 = kernel(rebind(_h.hash4, mix32=mix32))
hash5 = kernel(rebind(_h.hash5, mix32=mix32, hash4=hash4))



# -- hash5 in two steps, bit for bit: its first two mixing rounds depend only on (seed, tick),
# so a pass computes them once per tick (``hash_key``) and pays three rounds per cell
# (``hash_at``), or one more per extra purpose at the same cell (``hash_cell``, then
# ``hash_purpose``).  Plain-Python twins: the ``*_py`` functions (``mix`` bound to the plain
# mixer); the compiled ones are the same source with the compiled mixer.
MASK32 = _h.MASK32
mix = _h.mix32


def hash_key_py(seed, tick):
    """The (seed, tick) part of ``hash4``: ``hash5(seed, tick, x, y, p) == hash_at(key, x, y, p)``."""
    return mix(mix(seed ^ 0x9E3779B9) ^ (tick & MASK32))


def hash_cell_py(key, x, y):
    """``hash4(seed, tick, x, y)`` from ``hash_key(seed, tick)``."""
    return mix(mix(key ^ (x & MASK32)) ^ ((y * 0x10001) & MASK32))


def hash_purpose_py(cell, purpose):
    """``hash5`` from ``hash_cell``."""
    return mix(cell ^ ((purpose * 0x3C6EF372) & MASK32))


def hash_at_py(key, x, y, purpose):
    """``hash5(seed, tick, x, y, purpose)`` from ``hash_key(seed, tick)``."""
    return hash_purpose_py(hash_cell_py(key, x, y), purpose)


hash_key = kernel(rebind(hash_key_py, "hash_key", mix=mix32))
hash_cell = kernel(rebind(hash_cell_py, "hash_cell", mix=mix32))
hash_purpose = kernel(rebind(hash_purpose_py, "hash_purpose", mix=mix32))
hash_at = kernel(rebind(hash_at_py, "hash_at", hash_cell_py=hash_cell, hash_purpose_py=hash_purpose))
#: What a kernel's python twin binds: ``rebind(k, ..., **PY_HASH)``.
PY_HASH = dict(hash_key=hash_key_py, hash_cell=hash_cell_py, hash_purpose=hash_purpose_py,
               hash_at=hash_at_py)
