"""numba-compiled versions of ``core.hashing`` (same source, compiled callees), and the bit
intrinsics whose plain-Python twins live in ``core.hashing``.

With ``NUMBA_DISABLE_JIT=1`` (coverage runs) intrinsics cannot run, so the plain-Python twins
stand in for them and every kernel runs as ordinary Python.
"""

import numba

from inprofundis_tui.core import hashing as _h
from inprofundis_tui.simulation.jitconfig import kernel, rebind

if numba.config.DISABLE_JIT:
    leading_zeros = _h.leading_zeros64
    trailing_zeros = _h.trailing_zeros64
else:
    from numba.cpython.unsafe.numbers import leading_zeros, trailing_zeros  # noqa: F401

mix32 = kernel(_h.mix32)
hash4 = kernel(rebind(_h.hash4, mix32=mix32))
hash5 = kernel(rebind(_h.hash5, mix32=mix32, hash4=hash4))
