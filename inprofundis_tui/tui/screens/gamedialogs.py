"""The game's small screens: quit (offering to save), death (cause and morgue), the message
archive, and the high scores."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.containers import Vertical, VerticalScroll
from textual.screen import ModalScreen, Screen
from textual.widgets import Static

from inprofundis_tui.game.scores import cause_of
from inprofundis_tui.tui import keymap


def _key(screen, kid: str) -> str:
    return keymap.display_keys(screen.app.effective_keys[kid], screen.app.glyphs == "ascii").split()[0]


class QuitGameScreen(ModalScreen[str | None]):
    BINDINGS = keymap.bindings("quitgame")

    def __init__(self, replaces: bool = False) -> None:
        super().__init__()
        #: another game's save is there: saving this one replaces it (there is one save)
        self.replaces = replaces

    def compose(self) -> ComposeResult:
        later = ("replaces the other saved game" if self.replaces
                 else "continue later from the title screen")
        with Vertical(id="quit-box", classes="dialog"):
            yield Static("Quit the game?", classes="dialog-title")
            yield Static(f"{_key(self, 'quitgame.save')}  save and quit ({later})"
                         f"\n{_key(self, 'quitgame.abandon')}  quit without saving "
                         f"(the game ends and is scored)\n{_key(self, 'quitgame.cancel')}  back "
                         "to the game")

    def action_save_quit(self) -> None:
        self.dismiss("save")

    def action_abandon(self) -> None:
        self.dismiss("abandon")

    def action_cancel(self) -> None:
        self.dismiss(None)


class DeathScreen(Screen):
    """How the game ended: the cause, the score, the morgue file's text."""

    BINDINGS = keymap.bindings("death")

    def __init__(self, game, morgue: str, where: str) -> None:
        super().__init__()
        self.game = game
        self.morgue = morgue
        self.where = where

    def compose(self) -> ComposeResult:
        g = self.game
        cause = cause_of(g.outcome)
        head = {"won": "You won!", "quit": "You left the cave."}.get(cause, f"You died: {cause}")
        with Vertical(id="death-box"):
            yield Static(head, id="death-title")
            yield Static(f"depth {g.depth}  turn {g.turn}  score {g.score}  seed {g.seed}\n"
                         f"morgue file: {self.where}", id="death-sub")
            with VerticalScroll(id="death-morgue"):
                yield Static(self.morgue, id="death-text", markup=False)
            yield Static(f"{_key(self, 'death.title')} title screen   {_key(self, 'death.new')} "
                         f"new game   {_key(self, 'death.quit')} quit", id="death-hints")

    def on_mount(self) -> None:
        self.query_one("#death-morgue").focus()

    def action_to_title(self) -> None:
        self.app.back_to_title()

    def action_new_game(self) -> None:
        self.app.start_game(self.game.seed + 1)

    def action_quit(self) -> None:
        self.app.exit(0)


class ListScreen(ModalScreen[None]):
    """A scrollable list of lines (the message archive, the high scores)."""

    BINDINGS = keymap.bindings("list")

    def __init__(self, title: str, lines: list[str], table: bool = False) -> None:
        super().__init__()
        self.list_title = title
        self.lines = lines
        self.table = table  # rows of columns: wider, and a row is cut, never wrapped

    def compose(self) -> ComposeResult:
        with Vertical(id="list-box", classes="dialog -table" if self.table else "dialog"):
            yield Static(f"{self.list_title}  ({_key(self, 'list.close')} closes)",
                         classes="dialog-title")
            with VerticalScroll(id="list-scroll"):
                yield Static("\n".join(self.lines) or "(none yet)", markup=False, id="list-text")

    def on_mount(self) -> None:
        scroll = self.query_one("#list-scroll")
        scroll.focus()
        scroll.scroll_end(animate=False)  if self.list_title == "Messages" else None

    def action_close(self) -> None:
        self.dismiss(None)


def MessagesScreen(lines: list[str]) -> ListScreen:  # noqa: N802 - a screen factory
    return ListScreen("Messages", lines)


def score_lines(rows) -> list[str]:
    out = [f"{'#':>2} {'score':>6} {'depth':>5} {'turns':>6}  {'cause':<9} {'seed':>8}  date"]
    for i, r in enumerate(rows, 1):
        out.append(f"{i:>2} {r.score:>6} {r.depth:>5} {r.turns:>6}  {r.cause:<9} {r.seed:>8}  "
                   f"{r.date[:16]}")
    return out if rows else []


def ScoresScreen(rows) -> ListScreen:  # noqa: N802 - a screen factory
    return ListScreen("High scores", score_lines(rows), table=True)
