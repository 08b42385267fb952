"""The living cave in the app: painting and pouring every material and fluid, undo of every
layer, look mode and the fluid ledger panel, NO_COLOR (Pilot, deterministic mode)."""

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.game.sandbox import FLUID_TOOLS, TOOLS
from inprofundis_tui.tui import palette as P

from .helpers import DATA_LEVELS, cave_app, screen_text, wait_cave

POND = DATA_LEVELS / "pond.txt"
EVERY = DATA_LEVELS / "every_material.txt"


async def _pick(pilot, cave, tool):
    """Choose ``tool`` with the picker keys (m cycles forward from the current tool)."""
    while cave.tool != tool:
        await pilot.press("m")


async def test_paint_every_material_and_fluid_with_the_keys_then_undo_restores_every_layer():
    app = cave_app(POND)
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        world, sb, m = cave.world, cave.runner.sandbox, cave.map
        world.timer[5, 2], world.flags[5, 2] = 7, 3  # layers no tool writes directly
        original = world.copy()
        for i, tool in enumerate(TOOLS):
            x, y = 2 + i, 5  # a row of open cells along the pond's floor level
            m.set_cursor(x, y)
            await _pick(pilot, cave, tool)
            await pilot.press("enter")
            if tool in FLUID_TOOLS:
                f = M.fluid_id(tool)
                assert world.fluid(f)[y, x] == M.CAPACITY, tool
            else:
                assert world.mat[y, x] == M.material_id(tool), tool
            world.validate()
            assert sb.check()
        assert f"paint {TOOLS[-1]}" in screen_text(app)
        for _ in TOOLS:
            await pilot.press("z")
        assert world.same_cells(original)  # mat, every fluid, flags and timer
        assert sb.check()


async def test_pour_each_fluid_at_the_cursor():
    app = cave_app(POND)
    async with app.run_test(size=(80, 50)) as pilot:  # tall: the whole ledger in view
        cave = await wait_cave(pilot)
        world, sb, r = cave.world, cave.runner.sandbox, cave.runner
        for i, fluid in enumerate(FLUID_TOOLS):
            cave.map.set_cursor(12 + 2 * i, 2)
            await _pick(pilot, cave, fluid)
            await pilot.press("w")
            assert r.pour_fluid == fluid and cave.map.mode == "pour"
            await pilot.press("full_stop", "full_stop")
            await pilot.press("w")
            assert r.pour_at is None
            f = M.fluid_id(fluid)
            assert sb.ledger.added[f] >= M.CAPACITY, fluid
            assert np.array_equal(sb.units(), sb.expected())
        text = screen_text(app)
        for fluid in FLUID_TOOLS:  # the ledger panel lists every fluid now present
            assert f"{fluid} {int(sb.units()[M.fluid_id(fluid)])}  start" in text


async def test_look_mode_lists_the_whole_cell():
    app = cave_app(EVERY)
    async with app.run_test(size=(80, 40)) as pilot:
        cave = await wait_cave(pilot)
        cave.world.timer[5, 8] = 9
        cave.world.flags[5, 8] = 3
        cave.map.set_cursor(8, 5)  # water 4, oil 2, gas 3 (a '; cell' line)
        await pilot.press("semicolon")
        text = screen_text(app)
        for line in ("x 8  y 5", "air", "water 4/8", "oil 2/8", "gas 3/8",
                     "liquid 6/8  gas 3/8", "timer 9", "flags 0b00000011", "flow right"):
            assert line in text, line
        await pilot.press("l", "l", "l")  # (11, 5): oil in a moss cell
        text = screen_text(app)
        assert "moss" in text and "oil 6/8" in text and "water" not in text.split("Look")[1][:60]


async def test_ledger_panel_and_legend_list_every_fluid_and_material():
    app = cave_app(EVERY)
    async with app.run_test(size=(100, 60)) as pilot:
        cave = await wait_cave(pilot)
        text = screen_text(app)
        units = cave.runner.sandbox.units()
        for f, name in enumerate(M.FLUID_NAMES):
            assert units[f] > 0
            assert f"{name} {units[f]}  start {units[f]}" in text
        legend = text.split("Legend")[1]
        for name in list(M.MATERIALS["name"][1:]) + list(M.FLUID_NAMES):
            assert name in legend, name


async def test_no_color_map_shows_every_material_and_fluid_by_glyph(monkeypatch):
    monkeypatch.setenv("NO_COLOR", "1")
    app = cave_app(EVERY)
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        strips = app.screen._compositor.render_strips()
        text = screen_text(app)
        # no colour reaches the terminal...
        for strip in strips:
            for seg in strip:
                if seg.style is not None:
                    assert seg.style.color is None or seg.style.color.is_default
        # ...and every material and fluid of the level is on the map by its own glyph
        pal = cave.map.palette
        fam = pal.glyph_families()
        for name in list(M.MATERIALS["name"][1:-1]) + list(M.FLUID_NAMES):
            kind = f"material:{name}" if name in M.MATERIALS["name"] else f"fluid:{name}"
            assert any(g in text for g in fam[kind]), name
        assert "█" in text and "▓" in text  # full water and rock, told apart
        assert P.build_palette("unicode").glyph_of(int(pal.base_code[M.ROCK])) == "▓"


async def test_save_keeps_every_material_and_fluid(tmp_path):
    """Every material and fluid layer round-trips through the level file, moss and fire
    holding fluid included (their fluid goes in a `; cell` line)."""
    from inprofundis_tui.core.levelfile import read_level
    from inprofundis_tui.core.world import FLUID_LAYERS

    app = cave_app(EVERY, save_dir=tmp_path)
    async with app.run_test(size=(200, 24)) as pilot:
        cave = await wait_cave(pilot)
        await pilot.press("s")
        await pilot.pause()
        await pilot.press("enter")
        await pilot.pause()
        saved = tmp_path / "every_material-t0.txt"
        back = read_level(saved)
        w = cave.world
        assert (back.cells[list(FLUID_LAYERS)] == w.cells[list(FLUID_LAYERS)]).all()
        assert (back.mat == w.mat).all()
        wet_open = (w.mat != M.AIR) & ~M.MATERIALS["solid"][w.mat] & (
            w.cells[list(FLUID_LAYERS)].any(axis=0))
        assert wet_open.sum() == 2  # the level has moss and fire holding fluid
        assert "saved" in screen_text(app)
