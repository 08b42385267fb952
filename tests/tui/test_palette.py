"""Glyph sets, the style palette and cell codes."""

import itertools

import numpy as np
import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import FLUID_LAYERS, LAYER_INDEX, LAYERS, World
from inprofundis_tui.tui import palette as P


def _codes(pal, world):
    """Normal-layer codes of a whole world (nothing above it)."""
    pad = np.zeros((len(LAYERS), 3, world.width), np.uint8)
    ext = np.concatenate([pad, world.cells], axis=1)
    return P.cell_codes(pal, ext, P.texture_variants(0, 0, world.width, world.height))


def every_cell_type() -> tuple[World, list[str]]:
    """A world holding one column per cell material (every texture variant row) and one cell
    per fluid at every level 1..8, and the name of what each column depicts."""
    cols: list[tuple[str, dict]] = []
    for m in M.CELL_MATERIALS:
        cols.append((str(M.MATERIALS["name"][m]), {"mat": m}))
    for f, name in enumerate(M.FLUID_NAMES):
        for units in range(1, M.CAPACITY + 1):
            cols.append((name, {name: units}))
    h = 16  # enough rows for every texture variant and water depth to occur
    w = World.empty(len(cols), h)
    for x, (_, cell) in enumerate(cols):
        for layer, v in cell.items():
            w.layer(layer)[:, x] = v
    w.validate()
    return w, [name for name, _ in cols]


@pytest.mark.parametrize("glyphs", P.GLYPH_SETS)
def test_every_material_and_fluid_is_told_apart_by_glyph_alone(glyphs):
    """What NO_COLOR leaves: render a world with every cell type (each material, each fluid at
    every level) and check the glyph sets of different types are pairwise disjoint."""
    pal = P.build_palette(glyphs)
    world, names = every_cell_type()
    codes = _codes(pal, world)
    seen: dict[str, set[str]] = {}
    for x, name in enumerate(names):
        seen.setdefault(name, set()).update(pal.glyph_of(c) for c in codes[:, x].tolist())
    assert set(seen) == set(M.MATERIALS["name"]) | set(M.FLUID_NAMES)
    for (a, ga), (b, gb) in itertools.combinations(seen.items(), 2):
        assert not ga & gb, f"{glyphs}: {a} and {b} share {ga & gb}"
    # and the palette's own inventory agrees (no code of one kind shows another's glyph)
    fam = {k: v for k, v in pal.glyph_families().items() if k not in ("start", "outside")}
    for (a, ga), (b, gb) in itertools.combinations(fam.items(), 2):
        assert not ga & gb, f"{glyphs}: {a} and {b} share {ga & gb}"


def test_full_water_is_not_rock_and_water_keeps_eight_levels():
    for glyphs, expected in (("unicode", "▁▂▃▄▅▆▇█"), ("ascii", "1234567~")):
        pal = P.build_palette(glyphs)
        got = "".join(pal.glyph_of(pal.water0 + (v - 1) * P.DEPTH_BUCKETS) for v in range(1, 9))
        assert got == expected
        rock = {pal.glyph_of(int(pal.base_code[M.ROCK]) + v) for v in range(P.VARIANTS)}
        assert got[-1] not in rock


def test_ascii_palette_has_only_ascii_in_every_layer():
    pal = P.build_palette("ascii")
    assert all(c < 128 for c in pal.cps.tolist())
    assert not P.contains_block_elements("".join(map(chr, pal.cps.tolist())))


def test_few_distinct_styles_and_texture_by_glyph_not_style():
    pal = P.build_palette("unicode")
    normal = pal.style_id[: pal.n]
    # Few styles (cheap over SSH): one per cell material, water's depth bands, one per other
    # fluid, and the start, exit and outside.
    limit = M.NCELL + P.DEPTH_BUCKETS + (M.NFLUID - 1) + 3
    assert len(set(normal.tolist())) <= limit
    rock = [int(pal.base_code[M.ROCK]) + v for v in range(P.VARIANTS)]
    assert len({int(pal.style_id[c]) for c in rock}) == 1  # one style for all rock
    assert len({pal.glyph_of(c) for c in rock}) > 1  # but textured glyphs
    for k, f in enumerate(M.LIQUIDS):
        sids = {int(pal.style_id[c]) for c in pal.liquid_code[k].ravel().tolist()}
        assert len(sids) == (P.DEPTH_BUCKETS if f == M.WATER else 1)
    for k in range(len(M.GASES)):
        assert len({int(pal.style_id[c]) for c in pal.gas_code[k].tolist()}) == 1
    # the overlays add one style per cursor colour and one for the brush
    assert len(pal.styles) == len(set(normal.tolist())) + 4


def test_texture_is_a_pure_function_of_the_cell():
    a = P.texture_variants(10, 20, 30, 5)
    b = P.texture_variants(0, 0, 100, 100)[20:25, 10:40]
    assert np.array_equal(a, b)
    assert set(np.unique(P.texture_variants(0, 0, 64, 64)).tolist()) == {0, 1, 2, 3}


def test_depth_buckets_count_liquid_cells_above():
    pal = P.build_palette("unicode")
    cells = np.zeros((len(LAYERS), 8, 1), np.uint8)
    cells[LAYER_INDEX["water"], 3:8, 0] = 8  # a column of five full cells in view, none above
    codes = P.cell_codes(pal, cells, np.zeros((5, 1), np.uint16))
    depth = (codes[:, 0] - pal.water0) % P.DEPTH_BUCKETS
    assert depth.tolist() == [0, 1, 2, 3, 3]


def _one(pal, **layers):
    w = World.empty(1, 1)
    for name, v in layers.items():
        w.layer(name)[0, 0] = v
    return int(_codes(pal, w)[0, 0])


def test_what_a_cell_shows_solid_fire_liquid_moss_gas_air():
    pal = P.build_palette("unicode")
    g = lambda **kw: pal.glyph_of(_one(pal, **kw))  # noqa: E731
    assert g(mat=M.SAND, water=8) == "░"  # a solid shows its material (even in a bad world)
    assert g(mat=M.FIRE, oil=8, gas=4) == "▲"  # fire outshines what burns
    assert g(mat=M.MOSS, water=3) == "▃"  # liquid over moss
    assert g(mat=M.MOSS, gas=4) == "♣"  # moss over gas
    assert g(gas=1) == "∷" and g(steam=8) == "∘"  # gas: an overlay on air
    assert g(water=2, gas=8) == "▂"  # liquid over gas
    assert g() == " "
    # the dominant liquid picks the family, the cell's total liquid the height
    assert g(water=1, oil=2) == "∼" and g(water=2, oil=3) == "≈"
    assert g(water=2, oil=3, lava=3) == "≈"  # oil and lava tie: the lower id (oil)
    assert g(water=4, lava=4) == "█"  # a tie goes to the lower fluid id (water)
    assert g(lava=5, water=1) == "≋"
    assert g(steam=3, gas=5) == "∷"  # dominant gas


def test_every_fluid_code_matches_its_layer():
    pal = P.build_palette("ascii")
    for f, name in enumerate(M.FLUID_NAMES):
        assert FLUID_LAYERS[f] == LAYER_INDEX[name]
        code = _one(pal, **{name: M.CAPACITY})
        assert pal.kinds[code] == f"fluid:{name}"
        # the cursor shows the level-file character of a full cell
        cur = pal.glyph_of(code + pal.n * P.LAYER_CURSOR)
        assert cur == (str(M.FLUIDS["char"][f]) or "~")
