"""The game screen driven by Pilot: walk, dig, climb, swim, drown, descend, quit and save."""

import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.game import userdata
from inprofundis_tui.game.scores import top_scores

from .gamehelpers import game_app, wait_game
from .helpers import screen_text


@pytest.fixture(autouse=True)
def data_home(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    return tmp_path / "data" / "inprofundis"


async def test_walk_climb_dig_and_see_it():
    app = game_app("walk")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        g = gs.game
        assert g.player.pos == (1, 2)
        await pilot.press("right", "l")  # walk, then climb the rock step
        assert g.player.pos == (3, 1) and g.turn == 2
        await pilot.press("right", "right", "L")  # back down, then dig the dirt at (6, 2)
        assert g.world.mat[2, 6] == M.AIR and g.player.inventory.get("dirt") == 1
        text = screen_text(app)
        assert "turn 5" in text and "You dig the dirt." in text
        assert "@" in text


async def test_swim_and_drown_to_the_death_screen(data_home):
    app = game_app("pond")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        g = gs.game
        await pilot.press("l", "j", "j")
        assert g.submerged()
        for _ in range(40):
            if g.over:
                break
            await pilot.press("full_stop")
        await pilot.pause()
        assert g.outcome == "dead: drowned"
        assert type(app.screen).__name__ == "DeathScreen"
        assert "You died: drowned" in screen_text(app)
        rows = top_scores(userdata.scores_path())
        assert len(rows) == 1 and rows[0].cause == "drowned"
        assert len(list((data_home / "morgue").glob("morgue-*.txt"))) == 1


async def test_deadly_step_asks_and_the_same_key_confirms():
    app = game_app("lava")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("l", "l")
        assert "Really step into the lava" in screen_text(app)
        assert gs.game.alive and gs.game.player.pos == (2, 1)
        await pilot.press("l")
        await pilot.pause()
        assert gs.game.outcome == "dead: burned"


async def test_descend_to_depth_two():
    app = game_app("walk", cave_size=(80, 24))
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press(*["l"] * 7)
        assert gs.game.player.pos == gs.game.exit
        await pilot.press("greater_than_sign")
        await pilot.pause()
        assert gs.game.depth == 2 and gs.map.world is gs.game.world
        assert "depth 2" in screen_text(app)


async def test_quit_offers_to_save_and_continue_restores(data_home):
    app = game_app("walk")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("l", "l")
        h = gs.game.state_hash()
        await pilot.press("q")
        await pilot.pause()
        assert "save and quit" in screen_text(app)
        await pilot.press("s")
        await pilot.pause()
        assert not app.is_running
    assert userdata.save_path().exists()
    from .helpers import title_app

    app = title_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.press("c")
        gs = await wait_game(pilot)
        assert gs.game.state_hash() == h and gs.game.turn == 2


async def test_keys_remapped_by_binding_id():
    app = game_app("walk", keymap={"game.right": "d"})
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("d")
        assert gs.game.player.pos == (2, 2)
        await pilot.press("l")
        assert gs.game.player.pos == (2, 2)


async def test_record_while_playing(tmp_path):
    import json

    from inprofundis_tui.game.record import load, replay

    rec = tmp_path / "game.json"
    app = game_app("walk", record=str(rec))
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("l", "l", "l", "j", "full_stop", "Z")
        await pilot.press("q")
        await pilot.pause()
        await pilot.press("a")  # quit without saving: the game ends
        await pilot.pause()
        h = gs.game.state_hash()
    doc = json.loads(rec.read_text())
    assert doc["final"]["outcome"] == "quit" and doc["final"]["hash"] == h
    assert replay(load(rec)).desync_turn is None


async def test_travel_to_the_exit_then_descend():
    app = game_app("walk", cave_size=(80, 24))
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("greater_than_sign")  # the exit is behind the step: not seen yet
        assert gs.game.turn == 0 and "not found the exit" in gs.game.log.entries[-1].text
        await pilot.press("l", "l", "l", "l", "l")  # onto the dirt step: the way is in sight
        assert gs.game.player.pos == (6, 1) and gs.game.turn == 5
        await pilot.press("greater_than_sign")  # not on the exit: travel there
        assert gs.game.player.pos == gs.game.exit and gs.game.depth == 1
        await pilot.press("greater_than_sign")  # on it: go deeper
        assert gs.game.depth == 2
        await pilot.press("x")  # auto-explore the new cave
        assert gs.game.turn > 7


async def test_realtime_mode_runs_turns_without_keys():
    import asyncio

    app = game_app("walk", realtime=True, rate=120)  # 30 turns per second
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await asyncio.sleep(0.5)
        await pilot.pause()
        assert gs.game.turn >= 3
        assert all(a == "wait" for a in gs.game.inputs)


async def test_fall_hurts_on_screen():
    app = game_app("drop")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("l", "l", "l", "full_stop", "full_stop", "full_stop")
        assert gs.game.player.pos == (4, 11) and gs.game.player.cause == "fell"
        assert "You land hard after falling 10 cells" in screen_text(app)


async def test_crushed_by_a_falling_boulder_hit():
    """The granular pass reports (x, y, material) in Simulator.hits; a stub reports one."""
    app = game_app("boulder")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        g = gs.game
        real = g.sim.step
        px, py = g.player.pos

        def step(n=1):
            out = real(n)
            g.sim.hits = [(px, py, M.PLAYER)]  # granular's form: the cell that was hit
            return out

        g.sim.step = step
        for _ in range(4):
            await pilot.press("full_stop")
        await pilot.pause()
        assert g.outcome == "dead: crushed"
        assert "You died: crushed" in screen_text(app)


async def test_fire_burns_on_screen():
    app = game_app("fire")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("l", "l", "l")  # the second l asks, the third confirms
        assert gs.game.player.cause == "burned" or "burning" in gs.game.player.effects
        text = screen_text(app)
        assert "burning" in text or "fire" in text.lower()


async def test_ascii_game_and_death_screens_have_no_block_elements():
    from inprofundis_tui.tui import palette as P

    app = game_app("pond", glyphs="ascii")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("l", "j")
        assert not P.contains_block_elements(screen_text(app))
        await pilot.press("j", *["full_stop"] * 20)
        await pilot.pause()
        assert gs.game.over and not P.contains_block_elements(screen_text(app))


async def test_replay_viewer_steps_and_ends_matching(tmp_path):
    from inprofundis_tui.game.record import Recorder, load
    from inprofundis_tui.tui.app import InProfundisApp
    from inprofundis_tui.tui.options import Options
    from inprofundis_tui.core.levelfile import read_level
    from inprofundis_tui.game.explorer import Game

    from .gamehelpers import GAME_LEVELS

    rec = Recorder(Game(1, world=read_level(GAME_LEVELS / "walk.txt"), name="walk"))
    for a in ["right", "right", "wait", "right"]:
        rec.act(a)
    path = tmp_path / "r.json"
    rec.write(path)
    doc = load(path)
    app = InProfundisApp(Options(replay=doc, start="play", mode="game", deterministic=True))
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        assert type(gs).__name__ == "ReplayScreen" and gs.game.turn == 0
        await pilot.press("full_stop", "full_stop")
        assert gs.index == 2 and gs.game.turn == 2
        await pilot.press("full_stop", "full_stop", "full_stop")
        assert gs.index == 4 and "end, hash matches" in screen_text(app)
        await pilot.press("plus")
        assert gs.speed == 20
        doc["hashes"][0] = "0" * 16  # a forced desync shows on screen
    app = InProfundisApp(Options(replay=doc, start="play", mode="game", deterministic=True))
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("full_stop")
        assert "desync at turn 1" in screen_text(app)


async def test_title_new_game_starts_a_generated_cave():
    from .helpers import title_app

    app = title_app(cave_size=(80, 24))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.press("n")
        gs = await wait_game(pilot)
        g = gs.game
        assert g.seed == 42 and g.level_text is None and (g.world.width, g.world.height) == (80, 24)
        from inprofundis_tui.game.explorer import Game

        assert Game(42, size=(80, 24)).state_hash() == g.state_hash()  # = generate --seed 42
