"""Every key of the app as data: binding id, default keys, action, description, group.

The screens build their Textual ``BINDINGS`` from this table, the help screen lists it, and a
user's ``keys.toml`` remaps it by id (Textual's keymap: ``App.set_keymap``).  Nothing else
defines a key, so the help can never miss one.

keys.toml (``$XDG_CONFIG_HOME/inprofundis/keys.toml``, else ``~/.config/inprofundis/keys.toml``,
or ``$INPROFUNDIS_KEYS``)::

    [keys]
    "cursor.left" = "left,a"      # comma-separated Textual key names
    "sim.pause" = ["space", "p"]  # or a list
    quit = "q"

Dotted ids may also be written as TOML tables (``[keys.cursor] left = "a"``).
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class KeySpec:
    id: str
    keys: str  # Textual key names, comma-separated
    action: str
    description: str
    group: str
    scope: str  # "app", "cave", "title", "help", "save"
    show: bool = False  # shown in the footer-like hint line


def _move(name, keys, dx, dy, desc, show=False):
    return KeySpec(f"cursor.{name}", keys, f"cursor({dx},{dy})", desc, "Cursor", "cave", show)


def _game(name, keys, action, desc):
    return KeySpec(f"game.{name}", keys, action, desc, "Game", "game", name in ("wait", "quit"))


#: Number keys picking a paint tool (the others are reached with m / M or the command palette).
PICK_KEYS = (("1", "rock"), ("2", "dirt"), ("3", "air"), ("4", "water"), ("5", "sand"),
             ("6", "boulder"), ("7", "wood"), ("8", "moss"), ("9", "fire"), ("0", "oil"))
_PICKS = tuple(KeySpec(f"edit.{tool}", key, f"pick('{tool}')", f"Material: {tool}", "Sandbox",
                       "cave") for key, tool in PICK_KEYS)

KEYS: tuple[KeySpec, ...] = (
    # --- app-wide
    KeySpec("quit", "q", "quit", "Quit (restores the terminal)", "General", "app", True),
    KeySpec("quit.now", "ctrl+c,ctrl+q", "quit", "Quit, even while typing", "General", "app"),
    KeySpec("help", "question_mark,f1", "help", "Help: keys and glyph legend", "General", "app", True),
    KeySpec("palette", "ctrl+p", "command_palette", "Command palette", "General", "app"),
    KeySpec("glyphs", "g", "toggle_glyphs", "Switch glyphs unicode/ascii", "General", "app"),
    # --- title screen
    KeySpec("title.new", "n", "new_game", "New game with the seed shown", "Title", "title", True),
    KeySpec("title.sandbox", "s", "new_cave", "Sandbox: a new cave with the seed shown", "Title", "title", True),
    KeySpec("title.open", "o", "open_level", "Open the selected level in the sandbox", "Title", "title", True),
    KeySpec("title.play", "p", "play_level", "Play the selected level as a game", "Title", "title"),
    KeySpec("title.continue", "c", "continue_game", "Continue the saved game", "Title", "title", True),
    KeySpec("title.scores", "S", "scores", "High scores", "Title", "title", True),
    # --- cursor
    _move("left", "left,h", -1, 0, "Cursor left"),
    _move("right", "right,l", 1, 0, "Cursor right"),
    _move("up", "up,k", 0, -1, "Cursor up"),
    _move("down", "down,j", 0, 1, "Cursor down"),
    _move("up_left", "y", -1, -1, "Cursor up-left"),
    _move("up_right", "u", 1, -1, "Cursor up-right"),
    _move("down_left", "b", -1, 1, "Cursor down-left"),
    _move("down_right", "n", 1, 1, "Cursor down-right"),
    _move("fast_left", "shift+left,H", -8, 0, "Cursor 8 left"),
    _move("fast_right", "shift+right,L", 8, 0, "Cursor 8 right"),
    _move("fast_up", "shift+up,K", 0, -8, "Cursor 8 up"),
    _move("fast_down", "shift+down,J", 0, 8, "Cursor 8 down"),
    KeySpec("cursor.center", "c", "center", "Centre the view on the cursor", "Cursor", "cave"),
    KeySpec("cursor.start", "home", "goto_start", "Cursor to the player start", "Cursor", "cave"),
    # --- simulation
    KeySpec("sim.pause", "space", "pause", "Pause / resume", "Simulation", "cave", True),
    KeySpec("sim.step", "full_stop", "step", "Step one tick (pauses)", "Simulation", "cave", True),
    KeySpec("sim.faster", "plus,equals_sign", "faster", "Faster (ticks per second)", "Simulation", "cave", True),
    KeySpec("sim.slower", "minus", "slower", "Slower", "Simulation", "cave", True),
    # --- sandbox
    KeySpec("edit.paint", "enter", "paint", "Paint with the current material", "Sandbox", "cave", True),
    KeySpec("edit.erase", "x,delete", "erase", "Erase (paint air)", "Sandbox", "cave"),
    KeySpec("edit.next", "m,tab", "material(1)", "Next material", "Sandbox", "cave", True),
    KeySpec("edit.prev", "M,shift+tab", "material(-1)", "Previous material", "Sandbox", "cave"),
    *_PICKS,
    KeySpec("edit.bigger", "right_square_bracket", "brush(1)", "Bigger brush", "Sandbox", "cave"),
    KeySpec("edit.smaller", "left_square_bracket", "brush(-1)", "Smaller brush", "Sandbox", "cave"),
    KeySpec("edit.pour", "w", "pour", "Pour the fluid picked (else water) at the cursor (on/off)", "Sandbox", "cave", True),
    KeySpec("edit.dam", "o", "open_dam", "Open a dam: cut the wall under the cursor", "Sandbox", "cave"),
    KeySpec("edit.undo", "z,ctrl+z", "undo", "Undo the last edit", "Sandbox", "cave", True),
    KeySpec("edit.save", "s,ctrl+s", "save", "Save the world as a level file", "Sandbox", "cave", True),
    # --- look
    KeySpec("look", "semicolon", "look", "Look mode: what is under the cursor", "Look", "cave", True),
    KeySpec("look.leave", "escape", "leave", "Leave look mode / stop pouring", "Look", "cave"),
    KeySpec("title", "T", "to_title", "Back to the title screen", "General", "cave"),
    # --- the game
    _game("left", "left,h", "move('left')", "Walk / swim left (climbs a step, digs dirt)"),
    _game("right", "right,l", "move('right')", "Walk / swim right (climbs a step, digs dirt)"),
    _game("up", "up,k", "move('up')", "Climb / swim up, or dig the ceiling"),
    _game("down", "down,j", "move('down')", "Climb / swim down, or dig the floor"),
    _game("dig_left", "shift+left,H", "move('dig_left')", "Dig left (never climbs)"),
    _game("dig_right", "shift+right,L", "move('dig_right')", "Dig right (never climbs)"),
    _game("dig_up", "shift+up,K", "move('dig_up')", "Dig up"),
    _game("dig_down", "shift+down,J", "move('dig_down')", "Dig down"),
    _game("wait", "full_stop,z,5,begin", "move('wait')", "Wait one turn (numpad 5 too)"),
    _game("rest", "Z", "move('rest')", "Rest until something happens"),
    _game("descend", "greater_than_sign", "descend", "On the exit: go deeper; elsewhere: travel to the exit"),
    _game("explore", "x", "explore", "Auto-explore (treasure first; stops at any new danger)"),
    _game("confirm", "exclamation_mark", "confirm", "Confirm a deadly step (or its key again)"),
    _game("look", "semicolon", "look", "Examine: move a cursor to see what is there"),
    _game("look.leave", "escape", "leave", "Leave examine mode / cancel a question"),
    _game("messages", "M", "messages", "Message archive (scrollable)"),
    _game("quit", "q", "quit_game", "Quit (offers to save)"),
    # --- the replay viewer
    KeySpec("replay.pause", "space", "pause", "Replay: play / pause", "Replay", "replay", True),
    KeySpec("replay.step", "full_stop", "step", "Replay: one input (pauses)", "Replay", "replay", True),
    KeySpec("replay.faster", "plus,equals_sign", "faster", "Replay: faster", "Replay", "replay"),
    KeySpec("replay.slower", "minus", "slower", "Replay: slower", "Replay", "replay"),
    KeySpec("replay.quit", "q,escape", "close", "Replay: quit", "Replay", "replay"),
    # --- dialogs
    KeySpec("help.close", "escape,question_mark,q,f1", "close", "Close the help", "Dialogs", "help"),
    KeySpec("save.cancel", "escape", "cancel", "Cancel saving", "Dialogs", "save"),
    KeySpec("quitgame.save", "s,y", "save_quit", "Save and quit", "Dialogs", "quitgame"),
    KeySpec("quitgame.abandon", "a", "abandon", "Quit without saving (the game ends)", "Dialogs", "quitgame"),
    KeySpec("quitgame.cancel", "escape,n", "cancel", "Back to the game", "Dialogs", "quitgame"),
    KeySpec("death.title", "enter,escape", "to_title", "Death screen: back to the title", "Dialogs", "death"),
    KeySpec("death.new", "n", "new_game", "Death screen: a new game", "Dialogs", "death"),
    KeySpec("death.quit", "q", "quit", "Death screen: quit", "Dialogs", "death"),
    KeySpec("list.close", "escape,q,enter", "close", "Close the scores / messages", "Dialogs", "list"),
)

BY_ID = {k.id: k for k in KEYS}
assert len(BY_ID) == len(KEYS), "duplicate binding id"

#: How key names are shown to people.
_DISPLAY = {
    "question_mark": "?",
    "full_stop": ".",
    "plus": "+",
    "minus": "-",
    "equals_sign": "=",
    "semicolon": ";",
    "left_square_bracket": "[",
    "right_square_bracket": "]",
    "space": "space",
    "greater_than_sign": ">",
    "exclamation_mark": "!",
    "begin": "numpad5",
    "enter": "enter",
    "escape": "esc",
    "delete": "del",
    "left": "←",
    "right": "→",
    "up": "↑",
    "down": "↓",
}
_ASCII_DISPLAY = {"left": "left", "right": "right", "up": "up", "down": "down"}


class KeymapError(Exception):
    """A bad keys.toml; ``str()`` is one line: ``PATH: what``."""


def display_key(key: str, ascii_only: bool = False) -> str:
    key = key.strip()
    parts = key.split("+")
    last = parts[-1]
    shown = (_ASCII_DISPLAY.get(last) if ascii_only else None) or _DISPLAY.get(last, last)
    return "+".join(parts[:-1] + [shown])


def display_keys(keys: str, ascii_only: bool = False) -> str:
    return " ".join(display_key(k, ascii_only) for k in keys.split(",") if k.strip())


def config_path(environ=None) -> Path:
    env = os.environ if environ is None else environ
    if env.get("INPROFUNDIS_KEYS"):
        return Path(env["INPROFUNDIS_KEYS"])
    base = env.get("XDG_CONFIG_HOME") or str(Path(env.get("HOME", "~")).expanduser() / ".config")
    return Path(base) / "inprofundis" / "keys.toml"


def _flatten(table: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in table.items():
        kid = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, kid + "."))
        else:
            out[kid] = v
    return out


def parse_keymap(text: str, path: str = "keys.toml") -> dict[str, str]:
    """The overrides in a keys.toml text: binding id -> comma-separated keys (KeymapError)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise KeymapError(f"{path}: {e}") from None
    keys = data.get("keys", {})
    if not isinstance(keys, dict):
        raise KeymapError(f"{path}: 'keys' must be a table of binding id = keys")
    extra = sorted(set(data) - {"keys"})
    if extra:
        raise KeymapError(f"{path}: unknown section {extra[0]!r} (only [keys])")
    out: dict[str, str] = {}
    for kid, value in _flatten(keys).items():
        if kid not in BY_ID:
            raise KeymapError(f"{path}: unknown binding id {kid!r} (the help screen lists them)")
        if isinstance(value, str):
            items = [s.strip() for s in value.split(",")]
        elif isinstance(value, list) and all(isinstance(s, str) for s in value):
            items = [s.strip() for s in value]
        else:
            raise KeymapError(f"{path}: {kid}: keys must be a string or a list of strings")
        if not items or any(not s for s in items):
            raise KeymapError(f"{path}: {kid}: empty key name")
        out[kid] = ",".join(items)
    return out


def load_user_keymap(path: Path | None = None) -> dict[str, str]:
    """Read the user's keys.toml if there is one (no file: no overrides)."""
    p = config_path() if path is None else Path(path)
    if not p.exists():
        return {}
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise KeymapError(f"{p}: cannot read: {getattr(e, 'strerror', None) or e}") from None
    return parse_keymap(text, str(p))


def effective_keys(overrides: dict[str, str]) -> dict[str, str]:
    """Binding id -> the keys in force (defaults with the user's overrides)."""
    return {k.id: overrides.get(k.id, k.keys) for k in KEYS}


def bindings(scope: str) -> list:
    """Textual Bindings for one scope (every binding carries its id, so keymaps apply)."""
    from textual.binding import Binding

    out = []
    for k in KEYS:
        if k.scope != scope:
            continue
        # ctrl+c quits even while an input has focus; plain q types into inputs.
        priority = k.id == "quit.now"
        out.append(Binding(k.keys, k.action, k.description, show=k.show, id=k.id,
                           priority=priority))
    return out
