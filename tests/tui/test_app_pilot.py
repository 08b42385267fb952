"""Interaction tests: the real app driven by Pilot (headless), deterministic mode."""

import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import read_level
from inprofundis_tui.tui import palette as P

from .helpers import DATA_LEVELS, cave_app, screen_text, title_app, wait_cave

POND = DATA_LEVELS / "pond.txt"


async def test_keys_move_the_cursor_arrows_and_vi_keys():
    app = cave_app(POND)
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        m = cave.map
        x0, y0 = m.cursor_x, m.cursor_y
        assert (x0, y0) == app.options.world.start
        await pilot.press("right", "l", "j", "down")
        assert (m.cursor_x, m.cursor_y) == (x0 + 2, y0 + 2)
        await pilot.press("y")  # up-left
        assert (m.cursor_x, m.cursor_y) == (x0 + 1, y0 + 1)
        await pilot.press("n", "u", "b")  # (+1,+1) (+1,-1) (-1,+1)
        assert (m.cursor_x, m.cursor_y) == (x0 + 2, y0 + 2)
        await pilot.press("L")
        assert m.cursor_x == x0 + 2 + 8
        await pilot.press("H", "H", "h")
        assert m.cursor_x == 0  # clamped to the world


async def test_paint_changes_the_world_and_the_ledger():
    app = cave_app(POND)
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        world = cave.world
        sb = cave.runner.sandbox
        led = sb.ledger
        before = world.total_water()
        await pilot.press("l", "l", "l", "4", "enter")  # water at (4, 1)
        assert world.water[1, 4] == M.CAPACITY
        assert led.added[M.WATER] == M.CAPACITY and world.total_water() == before + M.CAPACITY
        await pilot.press("1", "right_square_bracket", "enter")  # rock, brush 2, same place
        assert world.mat[1, 4] == M.ROCK
        # the water under the rock was pushed aside, not destroyed: nothing booked
        assert led.removed[M.WATER] == 0 and world.total_water() == before + M.CAPACITY
        assert sb.check()
        await pilot.press("z")
        assert world.mat[1, 4] == M.AIR and world.water[1, 4] == M.CAPACITY
        assert sb.check()
        text = screen_text(app)
        assert f"water {world.total_water()}  start {before}" in text
        assert f"sandbox +{led.added[M.WATER]} -{led.removed[M.WATER]}" in text


async def test_pause_and_step_advance_the_tick_exactly():
    app = cave_app(POND)
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        world = cave.world
        assert cave.runner.paused and world.tick == 0
        await pilot.press("full_stop")
        assert world.tick == 1
        await pilot.press("full_stop", "full_stop", "full_stop")
        assert world.tick == 4
        await pilot.pause()
        assert world.tick == 4  # nothing runs by itself in deterministic mode
        assert "PAUSED tick 4" in screen_text(app)


async def test_running_mode_starts_on_its_own_and_space_pauses():
    from inprofundis_tui.tui.app import InProfundisApp
    from inprofundis_tui.tui.options import Options

    world = read_level(POND)
    app = InProfundisApp(Options(world=world, start="play", rate=120, fps=30))
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        for _ in range(100):
            await pilot.pause(0.02)
            if world.tick >= 3:
                break
        assert world.tick >= 3  # started as soon as the map showed
        await pilot.press("space")
        with cave.runner.lock:
            t = world.tick
        await pilot.pause(0.1)
        assert world.tick == t
        await pilot.press("full_stop")
        assert world.tick == t + 1


async def test_save_writes_a_level_that_loads_back_identical(tmp_path):
    app = cave_app(POND, save_dir=tmp_path)
    async with app.run_test(size=(200, 24)) as pilot:
        cave = await wait_cave(pilot)
        await pilot.press("full_stop", "full_stop", "l", "l", "4", "enter")
        await pilot.press("s")
        await pilot.pause()
        assert type(app.screen).__name__ == "SaveScreen"
        await pilot.press("enter")
        await pilot.pause()
        saved = tmp_path / "pond-t2.txt"
        assert saved.exists(), list(tmp_path.iterdir())
        back = read_level(saved)
        w = cave.world
        assert (back.mat == w.mat).all() and (back.water == w.water).all()
        assert back.start == w.start and back.exit == w.exit
        assert f"saved {saved}" in screen_text(app)


async def test_save_asks_before_replacing_and_explains_a_bad_folder(tmp_path):
    target = tmp_path / "keep.txt"
    target.write_text("#@#\n", encoding="utf-8")
    app = cave_app(POND, save_dir=tmp_path)
    async with app.run_test(size=(120, 24)) as pilot:
        await wait_cave(pilot)
        await pilot.press("s")
        await pilot.pause()
        inp = app.screen.query_one("#save-path")
        inp.value = str(tmp_path / "missing" / "x.txt")
        await pilot.press("enter")
        await pilot.pause()
        message = lambda: str(app.screen.query_one("#save-message").render())  # noqa: E731
        assert "does not exist" in message()
        inp.value = str(target)
        await pilot.press("enter")  # exists: asks first, writes nothing
        await pilot.pause()
        assert "exists: enter again to replace it" in message()
        assert target.read_text(encoding="utf-8") == "#@#\n"
        await pilot.press("escape")
        await pilot.pause()
        assert type(app.screen).__name__ == "CaveScreen"
    assert target.read_text(encoding="utf-8") == "#@#\n"
    assert not (tmp_path / "missing").exists()


async def test_save_error_from_the_writer_keeps_the_old_file(tmp_path, monkeypatch):
    """An OSError in the middle of the write (disk full) leaves the old file as it was."""
    import inprofundis_tui.core.levelfile as lf

    target = tmp_path / "old.txt"
    target.write_text("#@#\n", encoding="utf-8")

    def failing_fsync(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(lf.os, "fsync", failing_fsync)
    app = cave_app(POND, save_dir=tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        err = cave.save_to(target)
        assert err is not None and "No space left on device" in err
    assert target.read_text(encoding="utf-8") == "#@#\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.txt"]  # no temp file left


async def test_help_lists_every_key_and_closes():
    from inprofundis_tui.tui.keymap import KEYS

    app = cave_app(POND)
    async with app.run_test(size=(120, 50)) as pilot:
        await wait_cave(pilot)
        await pilot.press("question_mark")
        await pilot.pause()
        assert type(app.screen).__name__ == "HelpScreen"
        md = app.screen.query_one("#help-md")
        source = md.source
        for k in KEYS:
            assert k.id in source
        await pilot.press("escape")
        await pilot.pause()
        assert type(app.screen).__name__ == "CaveScreen"


async def test_look_mode_describes_the_cell_under_the_cursor():
    app = cave_app(POND)
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        cave.map.set_cursor(5, 2)  # in the pond
        await pilot.press("semicolon")
        text = screen_text(app)
        assert "x 5  y 2" in text and "water 8/8" in text
        await pilot.press("escape")
        assert cave.map.mode == "paint"


async def test_mouse_click_paints_and_right_click_erases():
    app = cave_app(POND)
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        m = cave.map
        ox, oy, _, _ = m.view_origin()
        await pilot.click("#map", offset=(10 - ox, 4 - oy))
        assert m.cursor_x == 10 and m.cursor_y == 4
        assert cave.world.mat[4, 10] == M.ROCK
        await pilot.click("#map", offset=(10 - ox, 4 - oy), button=3)
        assert cave.world.mat[4, 10] == M.AIR


async def test_narrow_terminal_collapses_the_panel_and_tiny_says_too_small():
    app = cave_app(POND)
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        assert cave.query_one("#panel").display
        await pilot.resize_terminal(60, 20)
        await pilot.pause()
        assert cave.has_class("-narrow")
        assert not cave.query_one("#panel").styles.display == "block" or not cave.query_one("#panel").display
        await pilot.resize_terminal(30, 8)
        await pilot.pause()
        assert "Terminal too small" in screen_text(app)
        await pilot.resize_terminal(100, 30)
        await pilot.pause()
        assert "Terminal too small" not in screen_text(app)
        assert "tick" in screen_text(app)


async def test_big_world_scrolls_to_follow_the_cursor():
    from inprofundis_tui.core.world import World
    from inprofundis_tui.tui.app import InProfundisApp
    from inprofundis_tui.tui.options import Options

    world = World.empty(500, 300)
    world.mat[:, 0] = M.ROCK
    world.start = (1, 1)
    app = InProfundisApp(Options(world=world, start="play", deterministic=True))
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        m = cave.map
        for _ in range(8):
            await pilot.press("L", "J")
        await pilot.pause()
        ox, oy, vw, vh = m.view_origin()
        assert ox > 0 and oy > 0
        assert ox <= m.cursor_x < ox + vw and oy <= m.cursor_y < oy + vh


async def test_ascii_mode_never_shows_block_elements():
    app = cave_app(POND, glyphs="ascii")
    async with app.run_test(size=(80, 24), notifications=True) as pilot:
        await wait_cave(pilot)
        seen = []
        for keys in ((), ("full_stop",) * 3, ("right_square_bracket", "right_square_bracket"),
                     ("w", "full_stop"), ("semicolon",), ("question_mark",), ("escape",),
                     ("s",), ("escape",), ("ctrl+p",), ("escape",)):
            await pilot.press(*keys)
            await pilot.pause()
            text = screen_text(app)
            seen.append(text)
            assert not P.contains_block_elements(text), text
        assert any("#" in t for t in seen)


async def test_ascii_title_screen_has_no_block_elements():
    app = title_app(glyphs="ascii")
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        assert not P.contains_block_elements(screen_text(app))


async def test_title_opens_a_level_and_new_cave():
    app = title_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        first = sorted(DATA_LEVELS.glob("*.txt"))[0].stem
        assert "pond" in screen_text(app) and first in screen_text(app)
        await pilot.press("o")  # the first level is highlighted
        cave = await wait_cave(pilot)
        assert cave.world_title == first


async def test_remapped_key_works_and_old_one_does_not():
    app = cave_app(POND, keymap={"sim.step": "p"})
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        await pilot.press("p")
        assert cave.world.tick == 1
        await pilot.press("full_stop")
        assert cave.world.tick == 1


@pytest.mark.parametrize("key", ["q", "ctrl+c", "ctrl+q"])
async def test_quit_keys(key):
    app = cave_app(POND)
    async with app.run_test(size=(80, 24)) as pilot:
        await wait_cave(pilot)
        await pilot.press(key)
        await pilot.pause()
        assert not app.is_running
    assert app.return_code == 0


async def test_only_changed_rows_are_redrawn():
    app = cave_app(POND)
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        m = cave.map
        m.sync()
        before = m.compose_codes().copy()
        cave.runner.step_now(1)  # no await in between: the frame timer cannot interleave
        redrawn = m.sync()
        after = m.compose_codes()
        changed_rows = int((before != after).any(axis=1).sum())
        assert 0 < changed_rows < m.size.height
        assert redrawn == m.rows_redrawn == changed_rows
        assert m.sync() == 0  # nothing changed since: no row rebuilt, nothing refreshed


async def test_command_palette_runs_cave_actions():
    app = cave_app(POND)
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        await pilot.press("ctrl+p")
        await pilot.pause()
        await pilot.press(*"step one tick")
        await pilot.pause(0.3)
        await pilot.press("enter")
        for _ in range(20):
            await pilot.pause(0.05)
            if cave.world.tick == 1:
                break
        assert cave.world.tick == 1


async def test_play_without_a_level_generates_a_settled_cave():
    from inprofundis_tui.tui.app import InProfundisApp
    from inprofundis_tui.tui.options import Options

    app = InProfundisApp(Options(start="play", seed=5, cave_size=(80, 30), deterministic=True))
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        w = cave.world
        assert (w.width, w.height, w.seed) == (80, 30, 5)
        assert cave.world_title == "cave 5"
        assert w.start is not None and cave.map.cursor_x == w.start[0]
        await pilot.press("full_stop")
        assert cave.runner.last_changed == 0  # pre-settled: at rest from the first tick


async def test_switching_to_ascii_live_removes_every_block_element():
    app = cave_app(POND)
    async with app.run_test(size=(80, 24), notifications=True) as pilot:
        await wait_cave(pilot)
        assert P.contains_block_elements(screen_text(app))  # unicode: blocks on the map
        await pilot.press("g")  # also shows a notification toast
        for _ in range(40):
            await pilot.pause(0.05)
            text = screen_text(app)
            if "glyphs: ascii" in text:
                break
        assert "glyphs: ascii" in text
        assert not P.contains_block_elements(text), text


async def test_back_to_title_and_again():
    app = title_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.press("o")
        await wait_cave(pilot)
        await pilot.press("T")
        await pilot.pause()
        assert type(app.screen).__name__ == "TitleScreen"
        await pilot.press("s")  # a sandbox cave from the seed shown (42)
        cave = await wait_cave(pilot)
        assert cave.world.seed == 42
