"""Save the world as a level file: a path prompt; atomic write; clear message on failure.

The write is ``core.levelfile.write_level`` (temporary file + rename in the same folder), so a
failed save never damages an existing file.  Overwriting asks for a second Enter.
"""

from __future__ import annotations

from pathlib import Path

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Static

from inprofundis_tui.tui import keymap


class SaveScreen(ModalScreen[str | None]):
    BINDINGS = keymap.bindings("save")

    def __init__(self, default_path: str, save) -> None:
        super().__init__()
        self.default_path = default_path
        self._save = save  # callable(Path) -> error text or None
        self._confirm: str | None = None

    def compose(self) -> ComposeResult:
        with Vertical(id="save-box"):
            yield Static("Save the world as a level file", id="save-title")
            yield Input(self.default_path, id="save-path")
            yield Static("enter: save   esc: cancel", id="save-message")

    def on_mount(self) -> None:
        inp = self.query_one("#save-path", Input)
        if self.app.options.deterministic:
            inp.cursor_blink = False
        inp.focus()

    def _message(self, text: str) -> None:
        self.query_one("#save-message", Static).update(text)

    def on_input_changed(self, event: Input.Changed) -> None:
        self._confirm = None

    def on_input_submitted(self, event: Input.Submitted) -> None:
        text = event.value.strip()
        if not text:
            self._message("Type a file name.")
            return
        path = Path(text).expanduser()
        if path.is_dir():
            self._message(f"{text} is a folder: type a file name.")
            return
        if path.exists() and self._confirm != text:
            self._confirm = text
            self._message(f"{text} exists: enter again to replace it, esc to cancel.")
            return
        error = self._save(path)
        if error:
            self._message(error)
            return
        self.dismiss(str(path))

    def action_cancel(self) -> None:
        self.dismiss(None)
