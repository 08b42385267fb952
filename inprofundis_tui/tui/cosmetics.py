"""Cosmetic effects of the game's map: water glints, fire flicker, lava glow, treasure sparkle
and drips under wet ceilings.

The Brogue CE convention: cosmetic randomness has a stream of its own, so it can never change
the game.  Here that stream is a hash of (cosmetic seed, x, y, phase) computed by the TUI with
constants of its own (not ``core.hashing``, not any world purpose), from a seed derived from
the game's seed by a salt of its own.  It reads the world arrays (to know where water or fire
is) and writes only the screen's canvas of codes: nothing in ``game/`` or ``simulation/`` ever
sees it, so a game played with cosmetics on or off is the same game (tests check the replay
hash and the world).

``phase`` is the map's animation step: the game screen's cosmetic timer advances it a few
times a second, so the same (seed, phase) always draws the same picture.  Under
``Options.deterministic`` (tests, snapshots) cosmetics are off unless asked for, and the timer
never runs, so a snapshot with them on is a fixed picture too.

Cosmetics change colours only, never a cell's glyph -- except the drip, a glyph of its own
(``DRIP_GLYPH``) over open air that no material, fluid or marker uses -- so NO_COLOR still
tells every material apart by glyph alone.

Cost: a few whole-view numpy operations per frame, on the cells that can show an effect only
(the glints' hash is computed for the visible water surface, not the whole view).
"""

from __future__ import annotations

import numpy as np
from rich.style import Style

from inprofundis_tui.core import materials as M

#: Salt of the cosmetic seed: never a world hash purpose (those are small integers).
SALT = 0x5EED_C05E
#: Animation steps per second of the game screen's cosmetic timer.
PHASES_PER_SECOND = 4
#: Out of 256: share of visible water-surface cells glinting in a phase (about 1 in 14).
GLINT = 18
#: Out of 256: fire cells drawn in the first / second flicker colour (the rest: their own).
FLICKER_A, FLICKER_B = 80, 80
#: Out of 256: lava cells glowing brighter in a phase.
GLOW = 40
#: Out of 256: treasure sparkling in a phase.
SPARKLE = 64
#: Out of 256: a wet ceiling cell letting a drip go in a phase; a drip falls one cell a phase
#: for at most DRIP_FALL cells (while the cells below are open air).
DRIP = 10
DRIP_FALL = 3
DRIP_GLYPH = {"unicode": "·", "ascii": "'"}
DRIP_COLOR = "#7fb0ff"
GLINT_COLOR = "#d8ecff"
FLICKER_COLORS = ("#ffd24a", "#ff5a1a")
GLOW_COLOR = "#ff9a4a"
SPARKLE_COLOR = "#ffffff"


def cosmetic_seed(game_seed: int) -> int:
    """The cosmetic stream's seed for a game (a pure function of the game's seed)."""
    return int(_mix(np.uint32((int(game_seed) * 0x2545F491 + SALT) & 0xFFFFFFFF)))


def _mix(v):
    """A 32-bit finaliser (numpy uint32, scalar or array; wraps)."""
    with np.errstate(over="ignore"):
        v = v ^ (v >> np.uint32(16))
        v = v * np.uint32(0x21F0AAAD)
        v = v ^ (v >> np.uint32(15))
        v = v * np.uint32(0x735A2D97)
        v = v ^ (v >> np.uint32(15))
    return v


def cell_hash(seed: int, xs: np.ndarray, ys: np.ndarray, phase: int) -> np.ndarray:
    """0..255 per cell: the cosmetic stream at (xs, ys) in ``phase`` (arrays of one shape)."""
    with np.errstate(over="ignore"):
        v = (xs.astype(np.uint32) * np.uint32(0x1B873593)
             ^ ys.astype(np.uint32) * np.uint32(0xCC9E2D51)
             ^ np.uint32((int(seed) + int(phase) * 0x9E3779B9) & 0xFFFFFFFF))
    return (_mix(v) >> np.uint32(24)).astype(np.int32)


class Cosmetics:
    """Variant codes for one (game-extended) palette, and the per-frame pass over a canvas.

    Per code: ``alt_a`` / ``alt_b`` its first / second variant (same glyph, another style;
    itself when it has none) and ``thr_a`` / ``thr_b`` the hash values (0..255) below which a
    cell shows them (``thr_b`` counts from 0 too: the second variant is [thr_a, thr_b)).
    """

    def __init__(self, pal, treasure_code: int, glyphs: str) -> None:
        n = pal.n
        kinds = pal.kinds
        cps = pal.cps.tolist()
        sid = pal.style_id.tolist()
        styles = list(pal.styles)
        base_n = len(cps)
        alt_a, alt_b = list(range(base_n)), list(range(base_n))
        thr_a, thr_b = [0] * base_n, [0] * base_n
        made: dict[tuple, int] = {}

        def variant(code: int, color: str) -> int:
            """A new code: ``code``'s glyph in ``color`` over its own background."""
            base = styles[sid[code]]
            key = (color, str(base.bgcolor), bool(base.bold))
            if key not in made:
                styles.append(Style(color=color, bgcolor=base.bgcolor, bold=base.bold))
                made[key] = len(styles) - 1
            cps.append(cps[code])
            sid.append(made[key])
            return len(cps) - 1

        water = pal.liquid_code[M.LIQUIDS.index(M.WATER), :, 0]  # the surface (depth 0)
        lava = pal.liquid_code[M.LIQUIDS.index(M.LAVA)].ravel()
        fire = [c for c in range(n) if kinds[c] == "material:fire"]
        for c in sorted(set(int(c) for c in water)):
            alt_a[c], thr_a[c], thr_b[c] = variant(c, GLINT_COLOR), GLINT, GLINT
        for c in sorted(set(int(c) for c in lava)):
            alt_a[c], thr_a[c], thr_b[c] = variant(c, GLOW_COLOR), GLOW, GLOW
        for c in fire:
            alt_a[c] = variant(c, FLICKER_COLORS[0])
            alt_b[c] = variant(c, FLICKER_COLORS[1])
            thr_a[c], thr_b[c] = FLICKER_A, FLICKER_A + FLICKER_B
        t = int(treasure_code)
        alt_a[t], thr_a[t], thr_b[t] = variant(t, SPARKLE_COLOR), SPARKLE, SPARKLE
        self.drip_code = len(cps)
        cps.append(ord(DRIP_GLYPH[glyphs]))
        styles.append(Style(color=DRIP_COLOR, bgcolor=styles[sid[int(pal.base_code[M.AIR])]].bgcolor))
        sid.append(len(styles) - 1)
        total = len(cps)
        extra = list(range(base_n, total))  # the variants themselves map to themselves
        self.alt_a = np.array(alt_a + extra, np.uint16)
        self.alt_b = np.array(alt_b + extra, np.uint16)
        self.thr_a = np.array(thr_a + [0] * len(extra), np.int32)
        self.thr_b = np.array(thr_b + [0] * len(extra), np.int32)
        self.live = self.thr_b > 0
        self.air = np.zeros(total, bool)
        self.air[[c for c in range(n) if kinds[c] == "material:air"]] = True
        self.cps = np.array(cps, np.uint32)
        self.style_id = np.array(sid, np.int16)
        self.styles = tuple(styles)

    def apply(self, canvas: np.ndarray, ox: int, oy: int, world, seed: int, phase: int,
              box: tuple[int, int, int, int] | None = None) -> int:
        """Draw the phase's effects into ``canvas`` (codes of the view whose top-left cell is
        world (ox, oy)), in place; returns the cells changed.  ``box`` (world x0, y0, x1, y1):
        the only cells that can show an effect (what is in sight), else the whole view."""
        vh, vw = canvas.shape
        bx0, by0, bx1, by1 = box if box is not None else (ox, oy, ox + vw, oy + vh)
        bx0, by0 = max(bx0, ox), max(by0, oy)
        bx1, by1 = min(bx1, ox + vw), min(by1, oy + vh)
        if bx1 <= bx0 or by1 <= by0:
            return 0
        sub = canvas[by0 - oy:by1 - oy, bx0 - ox:bx1 - ox]  # a view: written in place
        changed = 0
        ys, xs = np.nonzero(self.live[sub])
        if len(ys):
            codes = sub[ys, xs]
            h = cell_hash(seed, xs + bx0, ys + by0, phase)
            new = np.where(h < self.thr_a[codes], self.alt_a[codes],
                           np.where(h < self.thr_b[codes], self.alt_b[codes], codes))
            changed += int(np.count_nonzero(new != codes))
            sub[ys, xs] = new
        return changed + self._drips(sub, bx0, by0, world, seed, phase)

    def _drips(self, canvas, ox, oy, world, seed, phase) -> int:
        """Drips: from a solid ceiling cell with water resting on it, down through open air."""
        vh, vw = canvas.shape
        H, W = world.height, world.width
        x0, x1 = max(ox, 0), min(ox + vw, W)
        cy0 = max(1, oy - DRIP_FALL)  # a drip seen in the view starts at most DRIP_FALL above
        cy1 = min(oy + vh, H - 1)  # ceiling rows [cy0, cy1): each needs the row below it
        if x1 <= x0 or cy1 <= cy0:
            return 0
        mat = world.mat
        ceil = (M.SOLID[mat[cy0:cy1, x0:x1]].astype(bool)
                & (world.water[cy0 - 1:cy1 - 1, x0:x1] > 0)
                & (mat[cy0 + 1:cy1 + 1, x0:x1] == M.AIR))
        cys, cxs = np.nonzero(ceil)
        if len(cys) == 0:
            return 0
        cys += cy0
        cxs += x0
        n = 0
        for k in range(DRIP_FALL):  # a drip let go k phases ago is k cells below its ceiling
            born = cell_hash(seed ^ 0x0D21, cxs, cys, phase - k) < DRIP
            for cx, cy in zip(cxs[born].tolist(), cys[born].tolist()):
                y = cy + 1 + k
                # it falls through open air only: gone at the first cell that is not
                if y >= H or any(int(mat[cy + 1 + j, cx]) != M.AIR for j in range(k + 1)):
                    continue
                vy, vx = y - oy, cx - ox
                if 0 <= vy < vh and 0 <= vx < vw and self.air[canvas[vy, vx]]:
                    canvas[vy, vx] = self.drip_code
                    n += 1
        return n
