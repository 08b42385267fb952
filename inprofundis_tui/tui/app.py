"""The Textual app: screens, glyph set, keymap, command palette entries.

Start-up order (so the terminal never looks frozen, and a warm start is quick): the title
screen, or the world.  A generated cave has been generating since the process started
(``cli/play.py`` -> ``worldsource.start_warmup(job)``); the app waits up to LOADING_GRACE for
it with nothing but a blank screen, then shows the game (or cave) screen directly, else the
loading screen, which shows the progress of the same work.  A level file or a title-screen
choice goes through the loading screen, which compiles the kernels and loads/generates the
world in a worker thread; then the cave or game screen replaces it.
"""

from __future__ import annotations

import secrets
import time
from pathlib import Path

from textual.app import App, SystemCommand

from inprofundis_tui.tui import keymap
from inprofundis_tui.tui.options import Options
from inprofundis_tui.game.sandbox import TOOLS
from inprofundis_tui.game.worldsource import Job

#: A world generating since start-up gets this many seconds before the loading screen shows.
LOADING_GRACE = 0.5

#: Command palette entries on the cave screen: (title, help, action on the screen).
CAVE_COMMANDS = (
    ("Pause / resume", "Pause or resume the simulation", "pause"),
    ("Step one tick", "Advance the simulation by exactly one tick", "step"),
    ("Faster", "More ticks per second", "faster"),
    ("Slower", "Fewer ticks per second", "slower"),
    ("Save as level file", "Write the world to a level file (atomic)", "save"),
    ("Undo", "Undo the last edit", "undo"),
    ("Look mode", "Show what is under the cursor", "look"),
    ("Pour", "Pour the fluid picked (else water) at the cursor (toggle)", "pour"),
    ("Open dam", "Cut the wall under the cursor", "open_dam"),
    ("Next material", "Cycle the paint material", "material(1)"),
    ("Back to title", "Leave this cave for the title screen", "to_title"),
    *((f"Material: {t}", f"Paint (or pour) {t}", f"pick('{t}')") for t in TOOLS),
)


def startup_done() -> None:
    """The first screen is up: freeze what start-up built, then collect as usual.

    Frozen objects are never walked by the collector again; a full collection over them took
    ~50 ms in a probe, the worst frame by far.  Called on every screen's first frame; cheap.
    """
    import gc

    gc.collect()
    gc.freeze()
    gc.enable()
    from inprofundis_tui.game.worldsource import ui_ready

    ui_ready()  # the warm-up thread may load the kernels the first frame did not need


class InProfundisApp(App, inherit_bindings=False):
    CSS_PATH = "app.tcss"
    TITLE = "In Profundis"
    BINDINGS = keymap.bindings("app")

    def __init__(self, options: Options | None = None, **kwargs) -> None:
        # ansi_color=True: our colours are all explicit hex, so Textual's ANSI->truecolor line
        # filter (a pass over every segment of every redrawn line) has nothing to do: skip it.
        kwargs.setdefault("ansi_color", True)
        super().__init__(**kwargs)
        self.options = options or Options()
        self.glyphs = self.options.glyphs
        self._after_display: list = []
        self._key_time: float | None = None
        self.effective_keys = keymap.effective_keys(self.options.keymap)
        seed = self.options.seed
        self.title_seed = seed if seed is not None else (
            0 if self.options.deterministic else secrets.randbelow(1_000_000))
        if self.options.deterministic:
            self.animation_level = "none"

    def get_driver_class(self):
        """The platform's driver, its output rewritten with minimal SGR codes (``tui/sgr.py``:
        about half the bytes over SSH).  ``INPROFUNDIS_RAW_SGR=1`` turns the rewrite off."""
        import os

        base = super().get_driver_class()
        if os.environ.get("INPROFUNDIS_RAW_SGR"):
            return base
        from inprofundis_tui.tui.sgr import filtered_driver

        return filtered_driver(base)

    def _display(self, screen, renderable) -> None:
        """Partial updates write their dirty spans exactly (``tui/spans.py``)."""
        from textual._compositor import ChopsUpdate

        if type(renderable) is ChopsUpdate:
            from inprofundis_tui.tui.spans import SpanUpdate

            renderable = SpanUpdate.of(renderable)
        super()._display(screen, renderable)
        if self._after_display and renderable is not None:
            pending, self._after_display = self._after_display, []
            for callback in pending:
                self.call_later(callback)

    def _on_key(self, event) -> None:
        # The key's own time stamp (set when the driver read it), for the actions its binding
        # runs: the game drops held-key repeats that queued up during a turn
        # (``tui/keyrepeat.py``).  Textual calls every class's ``_on_key`` along the MRO, this
        # one first; App's then runs the bindings; the stamp is cleared after this message.
        self._key_time = event.time
        self.call_next(self._clear_key_time)

    def _clear_key_time(self) -> None:
        self._key_time = None

    def key_pressed_at(self) -> float | None:
        """When the key whose binding is running now was pressed (None: not from a key)."""
        return self._key_time

    @staticmethod
    def now() -> float:
        """The clock of the key events' time stamps."""
        from textual import _time

        return _time.get_time()

    def after_next_display(self, callback) -> None:
        """Run ``callback`` once the next update has been written to the terminal.

        (``call_after_refresh`` may run before the widgets' own repaint reaches the screen:
        start-up's garbage collection would delay the first frame it is meant to follow.)"""
        self._after_display.append(callback)

    # ------------------------------------------------------------ start-up
    def on_mount(self) -> None:
        if not self.options.deterministic:  # tests run in-process: no handler of theirs
            import asyncio
            import signal

            try:
                asyncio.get_running_loop().add_signal_handler(signal.SIGHUP, self.hang_up)
            except (AttributeError, NotImplementedError, RuntimeError, ValueError):
                pass  # no SIGHUP (Windows), or not the main thread
        if self.options.keymap:
            self.set_keymap(self.options.keymap)
        self.set_class(self.glyphs == "ascii", "-ascii")
        opts = self.options
        self._mode = opts.mode
        if opts.replay is not None:
            self.view_replay(opts.replay)
        elif opts.start == "play" and opts.mode == "game":
            if opts.world is not None:
                self._generated = False
                self._load(Job(world=opts.world, title=opts.title), opts.level)
            else:
                self.start_game(self.title_seed)
        elif opts.start == "play":
            if opts.world is not None:
                self._load(Job(world=opts.world, title=opts.title), opts.level)
            else:
                self.open_generated(self.title_seed)
        else:
            self.push_screen(self._title_screen())

    def _title_screen(self):
        from inprofundis_tui.tui.screens.title import TitleScreen

        return TitleScreen()

    def _load(self, job: Job, source: str | None = None) -> None:
        from inprofundis_tui.game.worldsource import claim_prefetch

        self._source = source
        pf = claim_prefetch(job)
        if pf is None:
            self._show_loading(job)
            return
        # The world has been generating since the process started (cli/play.py): on a warm
        # start it is ready in well under a second, so the game screen is the first screen;
        # only a slow one (a cold JIT cache, a huge cave) gets the loading screen.
        job.prefetch = pf
        t0 = time.monotonic()

        def check() -> None:
            if pf.done.is_set():
                timer.stop()
                if pf.error is not None:
                    self.loading_failed(f"{type(pf.error).__name__}: {pf.error}")
                else:
                    self.show_cave(pf.world, job.title or f"cave {job.seed}")
            elif time.monotonic() - t0 > LOADING_GRACE:
                timer.stop()
                self._show_loading(job)

        timer = self.set_interval(0.01, check)
        if getattr(self, "_mode", "") == "game":
            import inprofundis_tui.tui.screens.game  # noqa: F401 (while the world generates)

    def _show_loading(self, job: Job) -> None:
        from inprofundis_tui.tui.screens.loading import LoadingScreen

        screen = LoadingScreen(job)
        if len(self.screen_stack) > 1:
            self.switch_screen(screen)
        else:
            self.push_screen(screen)

    def open_generated(self, seed: int) -> None:
        self._mode = "sandbox"
        self._load(Job(seed=seed, size=self.options.cave_size, title=f"cave {seed}"))

    def open_level_file(self, path: str) -> None:
        from inprofundis_tui.core.levelfile import LevelError, read_level

        try:
            world = read_level(path)
        except LevelError as e:
            self.notify(str(e), title="Cannot open level", severity="error")
            return
        self._mode = "sandbox"
        self._load(Job(world=world, title=Path(path).stem), path)

    # ------------------------------------------------------------ the game
    def start_game(self, seed: int) -> None:
        """A new game on a generated cave of ``seed`` (depth 1 = ``generate --seed``)."""
        self._mode = "game"
        self._game_seed = seed
        self._generated = True
        self._load(Job(seed=seed, size=self.options.cave_size, title=f"cave {seed}"))

    def play_level_file(self, path: str) -> None:
        from inprofundis_tui.core.levelfile import LevelError, read_level

        try:
            world = read_level(path)
        except LevelError as e:
            self.notify(str(e), title="Cannot open level", severity="error")
            return
        self._mode = "game"
        self._generated = False
        self._load(Job(world=world, title=Path(path).stem), path)

    def continue_game(self) -> None:
        from inprofundis_tui.game import userdata
        from inprofundis_tui.game.saves import SaveError, read_save
        from inprofundis_tui.game.worldsource import wait_warmup

        try:
            wait_warmup()
            game = read_save(userdata.save_path(), engine=self.options.engine)
        except SaveError as e:
            self.notify(str(e), title="Cannot continue", severity="error", timeout=8)
            return
        if self.options.record:  # a recording replays from the first turn: not from a save
            self.notify("a continued game is not recorded (--record starts with a new game)",
                        severity="warning")
        self._show_game_screen(game, record=False, from_save=True)

    def view_replay(self, doc: dict) -> None:
        from inprofundis_tui.game.record import game_of
        from inprofundis_tui.game.worldsource import wait_warmup
        from inprofundis_tui.tui.screens.replay import ReplayScreen

        wait_warmup()
        self.push_screen(ReplayScreen(doc, game_of(doc, self.options.engine)))

    def show_scores(self) -> None:
        from inprofundis_tui.game import userdata
        from inprofundis_tui.game.scores import top_scores
        from inprofundis_tui.tui.screens.gamedialogs import ScoresScreen

        try:
            rows = top_scores(userdata.scores_path())
        except Exception as e:  # a damaged database is shown, not raised
            self.notify(f"cannot read the scores: {e}", severity="error")
            return
        self.push_screen(ScoresScreen(rows))

    def show_game(self, world, title: str) -> None:
        from inprofundis_tui.game.explorer import WIN_DEPTH, Game

        opts = self.options
        generated = getattr(self, "_generated", False)
        seed = getattr(self, "_game_seed", self.title_seed) if generated else self.title_seed
        game = Game(seed, world=world, size=opts.cave_size, rules=opts.rules, engine=opts.engine,
                    win_depth=opts.win_depth or WIN_DEPTH, name=title, generated=generated)
        self._show_game_screen(game)

    def _show_game_screen(self, game, record: bool = True, from_save: bool = False) -> None:
        from inprofundis_tui.tui.screens.game import GameScreen

        path = self.options.record if record else None
        if path and getattr(self, "_recorded", False):
            # --record FILE holds the first game: a later one (n on the death screen, a new
            # game from the title) would overwrite it
            self.notify(f"this game is not recorded ({path} holds the first game)",
                        severity="warning")
            path = None
        elif path:
            self._recorded = True
        screen = GameScreen(game, path, from_save=from_save)
        if len(self.screen_stack) > 1:
            self.switch_screen(screen)
        else:
            self.push_screen(screen)

    def show_cave(self, world, title: str) -> None:
        from inprofundis_tui.tui.screens.cave import CaveScreen

        if getattr(self, "_mode", "sandbox") == "game":
            self.show_game(world, title)
            return
        screen = CaveScreen(world, title, getattr(self, "_source", None))
        if len(self.screen_stack) > 1:
            self.switch_screen(screen)
        else:
            self.push_screen(screen)

    def loading_failed(self, message: str) -> None:
        self.notify(message, title="Could not prepare the cave", severity="error", timeout=10)
        self.back_to_title()

    def back_to_title(self) -> None:
        screen = self._title_screen()
        if len(self.screen_stack) > 1:
            self.switch_screen(screen)
        else:
            self.push_screen(screen)

    def hang_up(self) -> None:
        """The terminal went away (SIGHUP: its window closed, the SSH link dropped): the game
        in play is saved, as NetHack and DCSS do, and its recording written; then exit."""
        from inprofundis_tui.tui.screens.game import GameScreen

        for screen in self.screen_stack:
            if isinstance(screen, GameScreen):
                screen.hang_up()
        self.exit(0)

    # ------------------------------------------------------------ app actions
    def action_help(self) -> None:
        from inprofundis_tui.tui.screens.help import HelpScreen

        if isinstance(self.screen, HelpScreen):
            self.screen.dismiss(None)
            return
        from inprofundis_tui.tui.screens.game import GameScreen

        self.push_screen(HelpScreen(game=isinstance(self.screen, GameScreen)))

    def action_toggle_glyphs(self) -> None:
        from inprofundis_tui.tui.mapview import MapView

        self.glyphs = "ascii" if self.glyphs == "unicode" else "unicode"
        self.set_class(self.glyphs == "ascii", "-ascii")
        for screen in self.screen_stack:
            for m in screen.query(MapView):
                m.set_glyphs(self.glyphs)
            if hasattr(screen, "after_change"):
                from inprofundis_tui.tui.widgets import Quiet, legend_text

                screen.query_one("#legend", Quiet).show(legend_text(screen.map.palette))
                screen.after_change()
            elif hasattr(screen, "refresh_info"):  # the game: its map (no clock redraws
                screen.map.sync()  # it) and its panel's bars and arrows
                screen.refresh_info(screen.map.in_sight)
        self.notify(f"glyphs: {self.glyphs}", timeout=2)

    def action_command_palette(self) -> None:
        from textual.command import CommandPalette, SearchIcon

        class Palette(CommandPalette):
            def on_mount(self) -> None:
                if self.app.glyphs == "ascii":  # the magnifier emoji is not in old fonts
                    for icon in self.query(SearchIcon):
                        icon.icon = ">"

        if self.use_command_palette and not CommandPalette.is_open(self):
            self.push_screen(Palette(id="--command-palette"))

    def get_system_commands(self, screen):
        from inprofundis_tui.tui.screens.cave import CaveScreen
        from inprofundis_tui.tui.screens.game import GameScreen

        yield SystemCommand("Help", "Every key and the glyph legend", self.action_help)
        yield SystemCommand("Switch glyphs", "unicode <-> ascii", self.action_toggle_glyphs)
        if isinstance(screen, CaveScreen):
            for title, help_text, action in CAVE_COMMANDS:
                yield SystemCommand(title, help_text,
                                    lambda a=action, s=screen: self.call_next(s.run_action, a))
        elif isinstance(screen, GameScreen):
            # Leaving a game goes through its quit dialog (save, or end it and be scored):
            # "New cave" and a plain exit would drop the game, neither saved nor scored.
            if not screen.finished:
                yield SystemCommand("Quit", "Quit the game (offers to save)",
                                    screen.action_quit_game)
                return
        else:
            yield SystemCommand("New cave", "Generate a cave from a random seed",
                                lambda: self.open_generated(secrets.randbelow(1_000_000)))
        yield SystemCommand("Quit", "Quit and restore the terminal", self.exit)
