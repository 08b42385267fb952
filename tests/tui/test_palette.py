"""Glyph sets, the style palette and cell codes."""

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.tui import palette as P


def test_water_levels_use_eighth_blocks_in_unicode_and_digits_in_ascii():
    for glyphs, expected in (("unicode", "▁▂▃▄▅▆▇█"), ("ascii", "1234567~")):
        pal = P.build_palette(glyphs)
        got = "".join(pal.glyph_of(pal.water0 + (v - 1) * P.DEPTH_BUCKETS) for v in range(1, 9))
        assert got == expected


def test_ascii_palette_has_only_ascii_in_every_layer():
    pal = P.build_palette("ascii")
    assert all(c < 128 for c in pal.cps.tolist())
    assert not P.contains_block_elements("".join(map(chr, pal.cps.tolist())))


def test_few_distinct_styles_and_texture_by_glyph_not_style():
    pal = P.build_palette("unicode")
    normal = pal.style_id[: pal.n]
    # few styles (cheap over SSH): one per cell material, water's depth bands and the markers
    assert len(set(normal.tolist())) <= M.NCELL + 7
    rock = [int(pal.base_code[M.ROCK]) + v for v in range(P.VARIANTS)]
    assert len({int(pal.style_id[c]) for c in rock}) == 1  # one style for all rock
    assert len({pal.glyph_of(c) for c in rock}) > 1  # but textured glyphs


def test_texture_is_a_pure_function_of_the_cell():
    a = P.texture_variants(10, 20, 30, 5)
    b = P.texture_variants(0, 0, 100, 100)[20:25, 10:40]
    assert np.array_equal(a, b)
    assert set(np.unique(P.texture_variants(0, 0, 64, 64)).tolist()) == {0, 1, 2, 3}


def test_depth_buckets_count_water_cells_above():
    pal = P.build_palette("unicode")
    mat = np.zeros((5, 1), np.uint8)
    water = np.zeros((8, 1), np.uint8)
    water[3:8, 0] = [8, 8, 8, 8, 8]  # a column of five full cells in view, none above
    codes = P.cell_codes(pal, mat, water, np.zeros((5, 1), np.uint16))
    depth = (codes[:, 0] - pal.water0) % P.DEPTH_BUCKETS
    assert depth.tolist() == [0, 1, 2, 3, 3]
