"""What a new player ran into (QA of the game screen): each test is one problem found."""

import pytest

from inprofundis_tui.game import userdata
from inprofundis_tui.tui.keymap import KEYS

from .gamehelpers import game_app, wait_game
from .helpers import screen_text, title_app


@pytest.fixture(autouse=True)
def data_home(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    return tmp_path / "data" / "inprofundis"


def map_glyphs(gs) -> list[str]:
    m = gs.map
    pal = m.palette
    return ["".join(pal.glyph_of(int(c)) for c in row) for row in m.compose_codes()]


async def test_explore_remembers_the_way_as_it_was_seen():
    """Cells out of sight are drawn as they were seen.  Explore (and travel) walk many steps
    and redraw once: the explorer stood in the start cell at the last redraw, and the corridor's
    treasure lay there, but explore took it on the way.  One @ on the map, never a ghost
    where it stood, and no treasure drawn where it was picked up."""
    app = game_app("corridor")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        assert sum(r.count("@") for r in map_glyphs(gs)) == 1
        await pilot.press("x")  # explore: many steps, one redraw at the end
        g = gs.game
        assert g.turn > 12 and not gs.map.in_sight[1, 1]  # the start is out of sight now
        rows = map_glyphs(gs)
        assert sum(r.count("@") for r in rows) == 1, "\n".join(rows)
        assert g.score > 0 and not g.treasure  # the corridor's treasure was taken
        assert not any("$" in r for r in rows), "\n".join(rows)


async def test_ending_a_new_game_leaves_the_saved_game_alone(data_home):
    """A save belongs to the game it saved.  Starting a new game and ending it (quit without
    saving, or dying) used to delete the save of the other game; continuing the saved game
    and ending it removes that save (it has been played out)."""
    from inprofundis_tui.core.levelfile import read_level
    from inprofundis_tui.game.explorer import Game
    from inprofundis_tui.game.saves import write_save

    from .gamehelpers import GAME_LEVELS

    other = Game(7, world=read_level(GAME_LEVELS / "walk.txt"), name="the saved one")
    other.act("right")
    path = userdata.save_path()
    write_save(other, path)
    before = path.read_bytes()
    app = game_app("walk")
    async with app.run_test(size=(80, 24)) as pilot:
        await wait_game(pilot)
        await pilot.press("l", "q")
        await pilot.pause()
        assert "replaces the other saved game" in screen_text(app)  # s would replace it
        await pilot.press("a")  # quit without saving: this game ends and is scored
        await pilot.pause()
        assert type(app.screen).__name__ == "DeathScreen"
    assert path.exists() and path.read_bytes() == before
    app = title_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.press("c")  # continue the saved game, then end it
        gs = await wait_game(pilot)
        assert gs.game.seed == 7 and gs.game.turn == 1
        await pilot.press("q")
        await pilot.pause()
        assert "continue later" in screen_text(app)  # its own save: nothing else replaced
        await pilot.press("a")
        await pilot.pause()
        assert type(app.screen).__name__ == "DeathScreen"
    assert not path.exists()


async def test_bang_confirms_a_deadly_step_as_the_question_says():
    """The question says '(same key again, or ! to confirm)': ! had no binding and did
    nothing.  It confirms, is in the help with its binding id, and alone it does nothing."""
    app = game_app("lava")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        g = gs.game
        await pilot.press("exclamation_mark")  # nothing asked: nothing happens
        assert g.turn == 0 and g.alive
        await pilot.press("l", "l")
        assert "! to confirm" in screen_text(app)
        assert g.alive and g.player.pos == (2, 1)
        await pilot.press("exclamation_mark")
        await pilot.pause()
        assert g.outcome == "dead: burned" and g.inputs[-1] == "right!"
    from inprofundis_tui.tui.screens.help import GAME_GROUPS, help_markdown

    md = help_markdown({k.id: k.keys for k in KEYS}, False, GAME_GROUPS)
    assert "| `!` | Confirm a deadly step" in md and "`game.confirm`" in md


async def test_the_game_help_names_the_treasure_glyph():
    """The help's glyph legend is the sandbox's: it had no $ (the treasure the game is
    scored by) and listed a start marker the game never draws."""
    app = game_app("walk")
    async with app.run_test(size=(80, 24)) as pilot:
        await wait_game(pilot)
        await pilot.press("question_mark")
        await pilot.pause()
        legend = str(app.screen.query_one("#help-legend").content)
        assert "$ treasure" in legend and "@ player" in legend and "> exit" in legend
        assert "start" not in legend


async def test_a_damaged_scores_file_still_gets_the_morgue_and_is_kept(data_home):
    """The score row was written first: a scores.sqlite3 that is not a database made the
    morgue file go unwritten too.  The morgue is written, the damaged file is left as it was,
    and the death screen says the score was not recorded."""
    data_home.mkdir(parents=True)
    scores = userdata.scores_path()
    scores.write_bytes(b"not a database, but the user's file\n" * 50)
    before = scores.read_bytes()
    app = game_app("lava")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("l", "l", "l")
        await pilot.pause()
        assert gs.game.outcome == "dead: burned"
        assert type(app.screen).__name__ == "DeathScreen"
        text = screen_text(app)
        assert "score not recorded" in text and "Traceback" not in text
    assert len(list((data_home / "morgue").glob("morgue-*.txt"))) == 1
    assert scores.read_bytes() == before


async def test_continue_remembers_what_was_seen(data_home):
    """What the explorer had seen (travel's map and the dimmed cells) was the screen's only:
    after save and continue the map was blank beyond sight and > said the exit was not found
    though it had been seen."""
    from .helpers import title_app

    app = game_app("walk")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press(*["l"] * 5)  # onto the dirt step: the exit comes into sight
        assert gs.known[2, 8]
        await pilot.press("h", "h", "h")  # back behind the step: the exit is out of sight
        assert not gs.map.in_sight[2, 8] and gs.known[2, 8]
        before = map_glyphs(gs)
        known = gs.known.copy()
        await pilot.press("q")
        await pilot.pause()
        await pilot.press("s")
        await pilot.pause()
    app = title_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.press("c")
        gs = await wait_game(pilot)
        assert (gs.known == known).all()
        assert map_glyphs(gs) == before
        turn = gs.game.turn
        await pilot.press("greater_than_sign")  # travel to the exit it has seen
        assert gs.game.player.pos == gs.game.exit and gs.game.turn > turn


def test_the_game_help_lists_only_keys_that_work_in_the_game():
    """The game's help showed the sandbox's T (back to the title: nothing in the game), its
    save dialog's esc, and q twice (the app's 'Quit (restores the terminal)' under the game's
    'Quit (offers to save)', which is what q does)."""
    from inprofundis_tui.tui.keymap import effective_keys
    from inprofundis_tui.tui.screens.help import GAME_GROUPS, help_markdown

    md = help_markdown(effective_keys({}), False, GAME_GROUPS)
    assert "`game.quit`" in md and "`quit.now`" in md and "`glyphs`" in md
    assert "`title`" not in md and "`save.cancel`" not in md and "`quit`" not in md
    remapped = help_markdown(effective_keys({"game.quit": "Q"}), False, GAME_GROUPS)
    assert "`quit`" in remapped  # q is the app's quit again when the game's is remapped


async def test_the_command_palette_in_a_game_quits_through_the_quit_dialog():
    """ctrl+p offered 'New cave' and 'Quit and restore the terminal' in the game: either
    dropped the game on the spot, neither saved nor scored."""
    app = game_app("walk")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("l")
        commands = {c.title: c for c in app.get_system_commands(gs)}
        assert "New cave" not in commands
        commands["Quit"].callback()
        await pilot.pause()
        assert type(app.screen).__name__ == "QuitGameScreen" and app.is_running
        await pilot.press("escape")
        await pilot.pause()
        assert app.screen is gs and gs.game.turn == 1


async def test_a_narrow_terminal_still_shows_health_breath_and_effects():
    """Below 72 columns the panel folds away and the status line is all there is; it began
    with depth, turn, score and seed, so at 40-62 columns hp and breath were cut off (and
    burning or wet were never shown).  Narrow, they come first."""
    app = game_app("pond")
    async with app.run_test(size=(44, 14)) as pilot:
        gs = await wait_game(pilot)
        assert gs.has_class("-narrow")
        await pilot.press("l", "j")  # into the water: wet
        last = screen_text(app).splitlines()[-1]
        p = gs.game.player
        assert f"hp {p.hp}/20  breath {p.breath}/12" in last and "wet" in last, last


async def test_switching_glyphs_redraws_the_game_panel():
    """g rebuilt the map's palette, but the map (only the cosmetics' timer redraws it between
    turns: never with --no-cosmetics) and the panel's bars and arrows stayed unicode until the
    next turn."""
    from inprofundis_tui.tui import palette as P

    app = game_app("walk")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        assert P.contains_block_elements(str(gs.query_one("#g-stats").content))
        await pilot.press("g")
        await pilot.pause()
        text = screen_text(app)
        assert "##########" in text  # the map is ascii
        stats = str(gs.query_one("#g-stats").content)  # (the toast saying so has a block border)
        assert "HP     ########## 20" in stats and not P.contains_block_elements(stats), stats


async def test_the_quit_dialog_fits_a_small_terminal():
    """The dialogs were 64 columns wide whatever the terminal: at 40x12 the quit dialog's
    right side (its border, the end of each choice) was cut off."""
    app = game_app("walk")
    async with app.run_test(size=(40, 12)) as pilot:
        await wait_game(pilot)
        await pilot.press("q")
        await pilot.pause()
        text = screen_text(app)
        assert "╮" in text and "╯" in text, text  # the whole box is on screen
        assert "is scored" in " ".join(text.split()) and "back to the game" in text, text


async def test_a_high_score_is_one_line():
    """A score row (60 columns with its date and time) was wider than the 58 columns inside
    the dialog: every row's time wrapped onto a line of its own."""
    from inprofundis_tui.core.levelfile import read_level
    from inprofundis_tui.game.explorer import Game
    from inprofundis_tui.game.scores import add_score

    from .gamehelpers import GAME_LEVELS
    from .helpers import title_app

    g = Game(123456, world=read_level(GAME_LEVELS / "walk.txt"), name="walk")
    g.act("right")
    g.outcome = "quit"
    add_score(userdata.scores_path(), g, date="2026-01-03 03:04:05")
    for size in ((80, 24), (50, 16)):
        app = title_app()
        async with app.run_test(size=size) as pilot:
            await pilot.pause()
            await pilot.press("S")
            await pilot.pause()
            rows = [r for r in screen_text(app).splitlines() if "quit" in r and "123456" in r]
            assert len(rows) == 1, screen_text(app)
            if size == (80, 24):
                assert "2026-01-03 03:04" in rows[0]
            assert "03:04" not in screen_text(app).replace(rows[0], "")  # never wrapped


async def test_a_second_game_does_not_overwrite_the_recording(tmp_path):
    """play --record F, die, n for a new game: the new game was recorded to F too, and the
    first game's recording was lost when it ended.  F keeps the first game."""
    import json

    rec = tmp_path / "game.json"
    app = game_app("lava", record=str(rec), cave_size=(80, 24))
    async with app.run_test(size=(80, 24)) as pilot:
        await wait_game(pilot)
        await pilot.press("l", "l", "l")
        await pilot.pause()
        assert type(app.screen).__name__ == "DeathScreen"
        first = rec.read_text()
        assert json.loads(first)["final"]["outcome"] == "dead: burned"
        await pilot.press("n")  # a new game (generated)
        gs = await wait_game(pilot)
        assert gs.record_path is None
        await pilot.press("full_stop", "q")
        await pilot.pause()
        await pilot.press("a")
        await pilot.pause()
    assert rec.read_text() == first


async def test_the_deadly_step_question_names_the_remapped_confirm_key():
    app = game_app("lava", keymap={"game.confirm": "c"})
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("l", "l")
        assert "or c to confirm" in screen_text(app)
        await pilot.press("c")
        await pilot.pause()
        assert gs.game.outcome == "dead: burned"


async def test_descend_after_explore_ran_out_does_not_send_the_player_back_to_x():
    """x said 'Nothing left to explore that you can safely reach.', then > said 'You have
    not found the exit yet (x explores)' -- pressing x again does nothing.  After explore has
    run out (and nothing new was seen since), > says what is left: digging, swimming, drops."""
    app = game_app("walled")
    async with app.run_test(size=(80, 24)) as pilot:
        gs = await wait_game(pilot)
        await pilot.press("x")
        assert "Nothing left to explore" in gs.game.log.entries[-1].text
        await pilot.press("greater_than_sign")
        last = gs.game.log.entries[-1].text
        assert "x explores" not in last and "dig" in last, last
        await pilot.press(*["l"] * 4)  # walk on, digging the wall: the exit comes into sight
        await pilot.press("greater_than_sign")  # travel there
        assert gs.game.player.pos == gs.game.exit


async def test_a_seed_of_superscript_digits_is_refused_not_a_crash():
    """'²' passes str.isdigit but not int(): the title screen's seed field crashed on it."""
    from textual.widgets import Input

    app = title_app()
    async with app.run_test(size=(100, 40)) as pilot:
        await pilot.pause()
        app.screen.query_one("#seed", Input).value = "²"
        app.screen.action_new_game()
        await pilot.pause()
        assert "The seed must be a whole number." in screen_text(app)
        assert type(app.screen).__name__ == "TitleScreen"
