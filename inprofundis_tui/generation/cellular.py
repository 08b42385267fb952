"""Cellular-automaton smoothing of a random fill: the classic way to grow organic caves.

Cells are ``open`` (1) or rock (0).  ``ca_step`` applies a birth/survival rule on the number of
open cells among the 8 neighbours, written as bit masks: bit n set in ``birth`` means a rock
cell with n open neighbours opens; bit n set in ``survive`` means an open cell with n open
neighbours stays open.  Outside the grid counts as rock, so caves never leak off the edge.

``RULE_45`` is the classic "4-5 rule" (a cell is rock if 5 or more of the 9 cells around and
including it are rock), i.e. B5678/S45678 with open cells alive -- also Brogue's rule for lake
blobs.  (Brogue's caverns use B678/S45678, ``(rule_mask("678"), rule_mask("45678"))``, which
opens rock less readily.)
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core.jitconfig import kernel


def rule_mask(counts: str) -> int:
    """'5678' -> the bit mask with those neighbour counts set."""
    m = 0
    for c in counts:
        m |= 1 << int(c)
    return m


RULE_45 = (rule_mask("5678"), rule_mask("45678"))


@kernel
def random_fill(open_threshold, noise):
    """uint8 (H, W): 1 (open) where ``noise < open_threshold`` (both per cell, 0..65535)."""
    H, W = noise.shape
    out = np.zeros((H, W), np.uint8)
    for y in range(H):
        for x in range(W):
            if noise[y, x] < open_threshold[y, x]:
                out[y, x] = 1
    return out


@kernel
def ca_step(cells, birth, survive, out):
    """One synchronous step of a B/S rule (masks as above) from ``cells`` into ``out``."""
    H, W = cells.shape
    for y in range(H):
        for x in range(W):
            n = 0
            for dy in range(-1, 2):
                yy = y + dy
                if yy < 0 or yy >= H:
                    continue
                for dx in range(-1, 2):
                    if dx == 0 and dy == 0:
                        continue
                    xx = x + dx
                    if 0 <= xx < W:
                        n += int(cells[yy, xx])  # int(): in plain Python numpy 2 would keep uint8
            if cells[y, x] != 0:
                out[y, x] = (survive >> n) & 1
            else:
                out[y, x] = (birth >> n) & 1


def smooth(cells: np.ndarray, rule: tuple[int, int], rounds: int) -> np.ndarray:
    """``rounds`` steps of ``rule`` (double-buffered); returns the final array."""
    a = cells.copy()
    b = np.empty_like(a)
    for _ in range(rounds):
        ca_step(a, rule[0], rule[1], b)
        a, b = b, a
    return a
