"""The help screen: every key (generated from the keymap, with the user's remaps), the glyph
legend (generated from the palette), and the prose in ``help.md``."""

from __future__ import annotations

from importlib import resources

from textual.app import ComposeResult
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Markdown, Static

from inprofundis_tui.tui import keymap
from inprofundis_tui.tui import palette as P
from inprofundis_tui.tui.widgets import legend_text


#: The groups of keys the game's help shows, in this order (the sandbox's are left out).
GAME_GROUPS = ("Game", "General", "Dialogs")
#: The scopes whose keys work around the game (the sandbox's ``T`` and save dialog do not).
GAME_SCOPES = ("app", "game", "help", "quitgame", "death", "list")
GAME_PROSE = """# The game

You are `@`, deep in a living cave: the water, sand, fire and gas around you move by the
cave's own rules, a few ticks every turn. Nothing moves until you act; `.` waits one turn so
you can watch water rise. Walk into a one-cell step to climb it, into dirt, sand, moss or wood
to dig it (rock never gives way). In deep water you swim up and down; with water over your
head your breath runs out, and then you drown. Gas chokes, fire and lava burn, a long fall
hurts, falling boulders and sand crush. Collect treasure (`$`) and take the exit (`>`) with
`>`: each depth is a new cave, darker and more dangerous. Take the exit of the last depth
to win. `q` offers to save; the title screen continues a saved game.
"""


def help_markdown(effective: dict[str, str], ascii_only: bool, only=None) -> str:
    """The keys section as Markdown tables, one per group, then help.md's prose (``only``:
    just these groups, in this order, then the game's prose)."""
    out = ["# Keys", ""]
    groups: dict[str, list] = {}
    shadowed: set[str] = set()  # the game's keys: an app key among them does the game's thing
    if only is not None:
        groups = {g: [] for g in only}
        for k in keymap.KEYS:
            if k.scope == "game":
                shadowed.update(effective[k.id].split(","))
    for k in keymap.KEYS:
        if only is not None:
            if k.group not in groups or k.scope not in GAME_SCOPES:
                continue
            if k.scope == "app" and set(effective[k.id].split(",")) <= shadowed:
                continue
        groups.setdefault(k.group, []).append(k)
    for group, specs in groups.items():
        out += [f"## {group}", "", "| Keys | Does | Binding id |", "|---|---|---|"]
        for k in specs:
            keys = keymap.display_keys(effective[k.id], ascii_only).replace("|", "\\|")
            out.append(f"| `{keys}` | {k.description} | `{k.id}` |")
        out.append("")
    if only is not None:
        return GAME_PROSE + "\n" + "\n".join(out)
    prose = resources.files("inprofundis_tui.tui").joinpath("help.md").read_text(encoding="utf-8")
    return "\n".join(out) + "\n" + prose


class HelpScreen(ModalScreen[None]):
    BINDINGS = keymap.bindings("help")

    def __init__(self, game: bool = False) -> None:
        super().__init__()
        self.game = game

    def compose(self) -> ComposeResult:
        app = self.app
        ascii_only = app.glyphs == "ascii"
        pal = P.build_palette(app.glyphs)
        with VerticalScroll(id="help-box"):
            yield Static("Help  (esc or ? closes; arrows/pgup/pgdn scroll)", id="help-title")
            if self.game:
                yield Markdown(help_markdown(app.effective_keys, ascii_only, GAME_GROUPS),
                               id="help-md")
            yield Static("Glyphs", classes="help-head")
            yield Static(legend_text(pal, game=self.game), id="help-legend")
            if not self.game:
                yield Markdown(help_markdown(app.effective_keys, ascii_only), id="help-md")

    def on_mount(self) -> None:
        self.query_one("#help-box").focus()

    def action_close(self) -> None:
        self.dismiss(None)
