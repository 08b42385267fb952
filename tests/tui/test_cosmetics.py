"""Cosmetic effects (tui/cosmetics.py): their own randomness, never the game's.

- a game played with cosmetics on (the phase stepping between keys, as the timer would) and
  off gives the same replay hash and the same world, and the cosmetics did draw something;
- the picture is a pure function of (seed, phase): the same phase draws the same canvas;
- variants keep their cell's glyph (NO_COLOR unchanged); the drip has a glyph of its own and
  shows only in open air under a wet ceiling.
"""

from __future__ import annotations

import asyncio
from pathlib import Path

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import read_level
from inprofundis_tui.tui.app import InProfundisApp
from inprofundis_tui.tui.cosmetics import DRIP_GLYPH, cell_hash, cosmetic_seed
from inprofundis_tui.tui.gamemap import GameMap
from inprofundis_tui.tui.options import Options

from .gamehelpers import wait_game

LEVEL = Path(__file__).resolve().parent / "data" / "cosmetics.txt"
KEYS = ["l", "l", "l", "full_stop", "full_stop", "l", "j", "full_stop", "h", "h", "full_stop"]


def _app(cosmetics: bool, glyphs: str = "unicode") -> InProfundisApp:
    opts = Options(world=read_level(LEVEL), level=str(LEVEL), title="cosmetics", start="play",
                   mode="game", seed=5, deterministic=True, cosmetics=cosmetics, glyphs=glyphs)
    return InProfundisApp(opts)


async def _play(cosmetics: bool):
    """Play KEYS; with cosmetics, step the phase after every key (what the timer does) and
    count the cells the effects changed on screen."""
    app = _app(cosmetics)
    drawn = 0
    async with app.run_test(size=(80, 24)) as pilot:
        screen = await wait_game(pilot)
        m = screen.map
        for key in KEYS:
            await pilot.press(key)
            await pilot.pause()
            if cosmetics:
                for _ in range(3):
                    screen.animate()
                    m.cosmetics_on = False
                    plain = m.compose_codes()
                    m.cosmetics_on = True
                    drawn += int(np.count_nonzero(m.compose_codes() != plain))
        g = screen.game
        return g.state_hash(), g.turn, g.world.cells.copy(), g.world.tick, drawn, m.phase


def test_cosmetics_on_and_off_play_the_same_game():
    on = asyncio.run(_play(True))
    off = asyncio.run(_play(False))
    assert on[1] == off[1] > 5  # the same turns were played
    assert on[0] == off[0]  # the same replay hash
    assert np.array_equal(on[2], off[2]) and on[3] == off[3]  # the same world, cell for cell
    assert on[4] > 0, "the cosmetics drew nothing: the test would not notice a leak"
    assert on[5] == 3 * len(KEYS) and off[5] == 0


def _map_codes(phase: int, seed: int = 9, glyphs: str = "unicode"):
    async def run():
        app = _app(True, glyphs)
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await wait_game(pilot)
            m: GameMap = screen.map
            m.cosmetic_seed = seed
            m.phase = phase
            m.in_sight = None  # everything in sight: every effect can show
            return m.compose_codes(), m.palette, m.cosmetics, m.view_origin()

    return asyncio.run(run())


def test_the_picture_is_a_function_of_seed_and_phase():
    a, pal, cos, _ = _map_codes(3)
    b, _, _, _ = _map_codes(3)
    assert np.array_equal(a, b)
    others = [_map_codes(p)[0] for p in (4, 5, 6, 7)]
    assert any(not np.array_equal(a, o) for o in others)
    assert not np.array_equal(a, _map_codes(3, seed=10)[0])  # another seed, another picture


def test_variants_keep_the_glyph_and_the_drip_is_a_glyph_of_its_own():
    for glyphs in ("unicode", "ascii"):
        codes, pal, cos, _ = _map_codes(0, glyphs=glyphs)
        n_variants = 0
        for table in (cos.alt_a, cos.alt_b):
            moved = np.flatnonzero(table != np.arange(len(table)))
            n_variants += len(moved)
            assert np.array_equal(pal.cps[table[moved]], pal.cps[moved])
        assert n_variants > 0
        drip = chr(int(pal.cps[cos.drip_code]))
        assert drip == DRIP_GLYPH[glyphs]
        families = pal.glyph_families()
        assert all(drip not in g for g in families.values())
        if glyphs == "ascii":
            assert ord(drip) < 128


def test_drips_fall_from_wet_ceilings_through_open_air_only():
    world = read_level(LEVEL)
    canvas0, pal, cos, (ox, oy, vw, vh) = _map_codes(0)
    seen = 0
    for phase in range(300):  # many phases, straight from the machinery (no app per phase)
        canvas = canvas0.copy()
        cos._drips(canvas, ox, oy, world, 9, phase)
        ys, xs = np.nonzero(canvas == cos.drip_code)
        for vy, vx in zip(ys.tolist(), xs.tolist()):
            x, y = vx + ox, vy + oy
            assert world.mat[y, x] == M.AIR and world.water[y, x] == 0
            # below a ceiling with water on it, at most 3 open cells down
            above = [y - k for k in range(1, 4) if y - k >= 1 and M.SOLID[world.mat[y - k, x]]]
            assert above, (x, y)
            c = above[0]
            assert world.water[c - 1, x] > 0
            assert all(world.mat[j, x] == M.AIR for j in range(c + 1, y + 1))
            seen += 1
    assert seen > 0


def test_the_cosmetic_stream_is_not_the_worlds():
    xs = np.arange(64)
    ys = np.zeros(64, np.int64)
    h = cell_hash(cosmetic_seed(1), xs, ys, 0)
    assert h.min() >= 0 and h.max() <= 255
    assert len(set(h.tolist())) > 20
    assert cosmetic_seed(1) != cosmetic_seed(2)
