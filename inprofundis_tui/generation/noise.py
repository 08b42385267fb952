"""Deterministic integer noise for world generation (no floats: the same bits on every machine).

Every value comes from the counter hash ``hash4(key, purpose, x, y)`` of ``core.hashing``: a
result depends on the key and the coordinates only, never on visit order or thread count.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core.hashjit import hash4
from inprofundis_tui.core.jitconfig import kernel

#: Noise values are 16-bit: 0..65535.


@kernel
def white_noise(height, width, key, purpose):
    """uint16 (H, W): an independent 16-bit value per cell."""
    out = np.empty((height, width), np.uint16)
    for y in range(height):
        for x in range(width):
            out[y, x] = hash4(key, purpose, x, y) >> 16
    return out


@kernel
def _box_blur(src, rx, ry, out, tmp):
    """One box blur, (2rx+1) x (2ry+1), clipped at the edges, integer means.

    Rows first into ``tmp``, then columns with one running sum per column, walking down the
    rows, so both passes read memory in order.
    """
    H, W = src.shape
    for y in range(H):
        acc = 0
        hi = min(rx, W - 1)
        for x in range(hi + 1):
            acc += int(src[y, x])  # int(): plain Python would keep src's uint16 and wrap
        lo = 0
        for x in range(W):
            tmp[y, x] = acc // (hi - lo + 1)
            if x + rx + 1 < W:
                acc += int(src[y, x + rx + 1])
                hi = x + rx + 1
            if x - rx >= 0:
                acc -= int(src[y, x - rx])
                lo = x - rx + 1
    col = np.zeros(W, np.int64)
    hi = min(ry, H - 1)
    for y in range(hi + 1):
        for x in range(W):
            col[x] += tmp[y, x]
    lo = 0
    for y in range(H):
        n = hi - lo + 1
        for x in range(W):
            out[y, x] = col[x] // n
        if y + ry + 1 < H:
            hi = y + ry + 1
            for x in range(W):
                col[x] += tmp[hi, x]
        if y - ry >= 0:
            for x in range(W):
                col[x] -= tmp[y - ry, x]
            lo = y - ry + 1


@kernel
def _sums(a):
    total = 0
    squares = 0
    H, W = a.shape
    for y in range(H):
        for x in range(W):
            v = np.int64(a[y, x])
            total += v
            squares += v * v
    return total, squares


@kernel
def _rescale(a, n, total, sd_n, spread, out):
    """out = clip((a - mean) * spread / sd + 32768), as exact integer floor division."""
    H, W = a.shape
    for y in range(H):
        for x in range(W):
            num = (np.int64(a[y, x]) * n - total) * spread
            if num >= 0:
                q = num // sd_n
            else:
                q = -((-num + sd_n - 1) // sd_n)
            q += 32768
            if q < 0:
                q = 0
            elif q > 65535:
                q = 65535
            out[y, x] = q


def blur_noise(height: int, width: int, key: int, purpose: int, radius_x: int, radius_y: int,
               passes: int = 3, spread: int = 10000) -> np.ndarray:
    """int32 (H, W) in 0..65535: white noise box-blurred ``passes`` times, mean 32768.

    Repeated box blurs approach a Gaussian: smooth blobs about ``2 * radius`` across, with no
    lattice and so no seams or stripes (value noise showed both at cavern scale).  The result is
    rescaled to a standard deviation of ``spread`` with integer arithmetic only.
    """
    import math

    a = white_noise(height, width, key, purpose).astype(np.int32)
    b = np.empty_like(a)
    tmp = np.empty_like(a)
    for _ in range(passes):
        _box_blur(a, radius_x, radius_y, b, tmp)
        a, b = b, a
    n = a.size
    total, squares = _sums(a)
    var_n2 = int(squares) * n - int(total) * int(total)  # n^2 * variance
    sd_n = max(math.isqrt(max(var_n2, 0)), 1)  # n * standard deviation
    _rescale(a, n, int(total), sd_n, spread, b)
    return b
