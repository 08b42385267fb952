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


def help_markdown(effective: dict[str, str], ascii_only: bool) -> str:
    """The keys section as Markdown tables, one per group, then help.md's prose."""
    out = ["# Keys", ""]
    groups: dict[str, list] = {}
    for k in keymap.KEYS:
        groups.setdefault(k.group, []).append(k)
    for group, specs in groups.items():
        out += [f"## {group}", "", "| Keys | Does | Binding id |", "|---|---|---|"]
        for k in specs:
            keys = keymap.display_keys(effective[k.id], ascii_only).replace("|", "\\|")
            out.append(f"| `{keys}` | {k.description} | `{k.id}` |")
        out.append("")
    prose = resources.files("inprofundis_tui.tui").joinpath("help.md").read_text(encoding="utf-8")
    return "\n".join(out) + "\n" + prose


class HelpScreen(ModalScreen[None]):
    BINDINGS = keymap.bindings("help")

    def compose(self) -> ComposeResult:
        app = self.app
        ascii_only = app.glyphs == "ascii"
        pal = P.build_palette(app.glyphs)
        with VerticalScroll(id="help-box"):
            yield Static("Help  (esc or ? closes; arrows/pgup/pgdn scroll)", id="help-title")
            yield Static("Glyphs", classes="help-head")
            yield Static(legend_text(pal), id="help-legend")
            yield Markdown(help_markdown(app.effective_keys, ascii_only), id="help-md")

    def on_mount(self) -> None:
        self.query_one("#help-box").focus()

    def action_close(self) -> None:
        self.dismiss(None)
