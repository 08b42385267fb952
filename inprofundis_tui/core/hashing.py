"""Counter-based hashing: every random choice is a pure function of (seed, tick, x, y, purpose).

The arithmetic stays inside signed 64-bit integers on purpose: values are kept below 2**32 and
every multiplier is below 2**31, so a product never exceeds 2**63.  That makes the very same
source give the same bits as plain Python ints and as numba int64 -- the pure-Python engine and
the numba engine agree bit for bit.
"""

from __future__ import annotations

MASK32 = 0xFFFFFFFF

# Odd multipliers below 2**31 (see module doc).
_M1 = 0x7FEB352D
_M2 = 0x5BD1E995 & 0x7FFFFFFF
_M3 = 0x27D4EB2F


def mix32(h):
    """A 32-bit avalanche mixer (lowbias32-like, with multipliers kept below 2**31)."""
    h = h & MASK32
    h ^= h >> 16
    h = (h * _M1) & MASK32
    h ^= h >> 15
    h = (h * _M2) & MASK32
    h ^= h >> 16
    h = (h * _M3) & MASK32
    h ^= h >> 15
    return h


def hash4(seed, tick, x, y):
    """A 32-bit hash of (seed, tick, x, y).  Plain-Python and njit-compatible."""
    h = mix32(seed ^ 0x9E3779B9)
    h = mix32(h ^ (tick & MASK32))
    h = mix32(h ^ (x & MASK32))
    h = mix32(h ^ ((y * 0x10001) & MASK32))
    return h


def hash5(seed, tick, x, y, purpose):
    """hash4 with a purpose tag, for independent streams at the same cell and tick."""
    return mix32(hash4(seed, tick, x, y) ^ ((purpose * 0x3C6EF372) & MASK32))


def trailing_zeros64(x):
    """Index of the lowest set bit of x > 0 (the plain-Python twin of numba's intrinsic)."""
    x = int(x)
    return (x & -x).bit_length() - 1


def leading_zeros64(x):
    """Number of zero bits above the highest set bit of 0 < x < 2**64."""
    return 64 - int(x).bit_length()
