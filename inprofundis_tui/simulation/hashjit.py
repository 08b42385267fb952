"""numba-compiled versions of ``core.hashing`` (same source, compiled callees), and the bit
intrinsics whose plain-Python twins live in ``core.hashing``."""

from numba.cpython.unsafe.numbers import leading_zeros, trailing_zeros  # noqa: F401

from inprofundis_tui.core import hashing as _h
from inprofundis_tui.simulation.jitconfig import kernel, rebind

mix32 = kernel(_h.mix32)
hash4 = kernel(rebind(_h.hash4, mix32=mix32))
hash5 = kernel(rebind(_h.hash5, mix32=mix32, hash4=hash4))
