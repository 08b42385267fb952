"""The title screen: a new game or a sandbox cave from a seed, a level from ``levels/``
(sandbox or game), continue the saved game, the high scores, or quit."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Button, Input, Label, OptionList, Static
from textual.widgets.option_list import Option

from inprofundis_tui.core.levelfile import is_whole_number
from inprofundis_tui.tui import keymap
from inprofundis_tui.tui.options import list_levels, levels_dir

TITLE_ART = r"""
 ___         ____            __                _ _
|_ _|_ __   |  _ \ _ __ ___ / _|_   _ _ __   __| (_)___
 | || '_ \  | |_) | '__/ _ \ |_| | | | '_ \ / _` | / __|
 | || | | | |  __/| | | (_) |  _| |_| | | | | (_| | \__ \
|___|_| |_| |_|   |_|  \___/|_|  \__,_|_| |_|\__,_|_|___/
"""


class TitleScreen(Screen):
    BINDINGS = keymap.bindings("title")

    def compose(self) -> ComposeResult:
        app = self.app
        opts = app.options
        folder = levels_dir(opts.levels_dir)
        self._levels = list_levels(folder)
        with Vertical(id="title-box"):
            yield Static(TITLE_ART.strip("\n"), id="title-art")
            yield Static("a living cave to explore, in your terminal", id="title-sub")
            with Horizontal(id="seed-row"):
                yield Label("Seed ", id="seed-label")
                yield Input(str(app.title_seed), id="seed", restrict=r"[0-9]*", max_length=12)
                yield Button("New game", id="game", variant="primary")
                yield Button("Sandbox", id="new")
            yield Static("", id="seed-error")
            yield Label(f"Levels in {folder.name}/" if self._levels else f"No levels in {folder}/",
                        id="levels-label")
            options = []
            for path, desc in self._levels:
                text = path.stem + (f"  - {desc}" if desc else "")
                if len(text) > 56:  # one line per level
                    text = text[:53].rstrip() + "..."
                options.append(Option(text, id=str(path)))
            yield OptionList(*options, id="levels")
            with Horizontal(id="title-buttons"):
                yield Button("Continue", id="continue", disabled=not self._has_save())
                yield Button("Scores", id="scores")
                yield Button("Open level", id="open")
                yield Button("Quit", id="quit", variant="error")
            yield Static(self._hints(), id="title-hints")

    @staticmethod
    def _has_save() -> bool:
        from inprofundis_tui.game.userdata import save_path

        return save_path().exists()

    def _hints(self) -> str:
        keys = self.app.effective_keys
        ascii_only = self.app.glyphs == "ascii"
        show = lambda i: keymap.display_keys(keys[i], ascii_only).split(" ")[0]  # noqa: E731
        return (f"{show('title.new')} game  {show('title.sandbox')} sandbox  "
                f"{show('title.open')} open  {show('title.play')} play level  "
                f"{show('title.continue')} continue  {show('title.scores')} scores  "
                f"{show('help')} help  {show('quit')} quit")

    def on_mount(self) -> None:
        from inprofundis_tui.tui.app import startup_done

        self.call_after_refresh(startup_done)
        seed = self.query_one("#seed", Input)
        if self.app.options.deterministic:
            seed.cursor_blink = False
        levels = self.query_one("#levels", OptionList)
        if self._levels:
            levels.highlighted = 0
            levels.focus()
        else:
            self.query_one("#new", Button).focus()

    # ------------------------------------------------------------ actions
    def _seed(self) -> int | None:
        text = self.query_one("#seed", Input).value.strip()
        if not is_whole_number(text):  # (not str.isdigit: '²' would crash int())
            self.query_one("#seed-error", Static).update("The seed must be a whole number.")
            return None
        return int(text)

    def action_new_cave(self) -> None:
        seed = self._seed()
        if seed is not None:
            self.app.open_generated(seed)

    def action_new_game(self) -> None:
        seed = self._seed()
        if seed is not None:
            self.app.start_game(seed)

    def action_continue_game(self) -> None:
        self.app.continue_game()

    def action_scores(self) -> None:
        self.app.show_scores()

    def action_play_level(self) -> None:
        levels = self.query_one("#levels", OptionList)
        if levels.highlighted is None or not self._levels:
            self.query_one("#seed-error", Static).update("No level selected.")
            return
        self.app.play_level_file(levels.get_option_at_index(levels.highlighted).id)

    def action_open_level(self) -> None:
        levels = self.query_one("#levels", OptionList)
        if levels.highlighted is None or not self._levels:
            self.query_one("#seed-error", Static).update("No level selected.")
            return
        self.app.open_level_file(levels.get_option_at_index(levels.highlighted).id)

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        self.app.open_level_file(event.option.id)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        self.action_new_game()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        if event.button.id == "game":
            self.action_new_game()
        elif event.button.id == "continue":
            self.action_continue_game()
        elif event.button.id == "scores":
            self.action_scores()
        elif event.button.id == "new":
            self.action_new_cave()
        elif event.button.id == "open":
            self.action_open_level()
        elif event.button.id == "quit":
            self.app.exit(0)
