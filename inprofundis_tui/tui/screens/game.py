"""The game screen: the map centred on the player, the side panel, the message log.

Turn-based: nothing moves until a key is pressed; each action runs the world's ticks for its
turns (``game.explorer``) on the UI thread -- a turn of a 160x60 cave is a few milliseconds,
so keys never queue up -- and the screen redraws at once.  No prompt ever blocks: a deadly step
asks in the status line (the same key again confirms, anything else cancels), quitting opens
a small dialog, the end of a game opens the death screen.
"""

from __future__ import annotations

import sqlite3
import time

from rich.text import Text
from textual import events
from textual.app import ComposeResult
from textual.containers import Horizontal, VerticalScroll
from textual.screen import Screen
from textual.widgets import Static

from inprofundis_tui.core import materials as M
from inprofundis_tui.game import userdata
from inprofundis_tui.game.player import MAX_BREATH, MAX_HP
from inprofundis_tui.game.record import Recorder
from inprofundis_tui.tui import keymap
from inprofundis_tui.tui.gamemap import GameHost, GameMap
from inprofundis_tui.tui.keyrepeat import RepeatFilter
from inprofundis_tui.tui.options import MIN_SIZE, PANEL_MIN_WIDTH
from inprofundis_tui.tui.widgets import Quiet, StatusBar, TooSmall

LOG_LINES = 3
DIRS = ("left", "right", "up", "down")


def bar(value: int, full: int, width: int, ascii_only: bool) -> str:
    n = max(0, min(width, round(width * value / max(1, full))))
    on, off = ("#", ".") if ascii_only else ("█", "░")
    return on * n + off * (width - n)


def direction(dx: int, dy: int, ascii_only: bool) -> str:
    h = ("L" if ascii_only else "←") if dx < 0 else ("R" if ascii_only else "→")
    v = ("U" if ascii_only else "↑") if dy < 0 else ("D" if ascii_only else "↓")
    parts = []
    if dx:
        parts.append(f"{h}{abs(dx)}")
    if dy:
        parts.append(f"{v}{abs(dy)}")
    return " ".join(parts) or "here"


class GameScreen(Screen):
    BINDINGS = keymap.bindings("game")

    def __init__(self, game, record_path: str | None = None, from_save: bool = False) -> None:
        super().__init__()
        self.game = game
        #: the game was continued from the save: when it ends, the save is played out and
        #: removed (a new game leaves the save of another game alone)
        self.from_save = from_save
        self.recorder = Recorder(game)
        self.record_path = record_path
        self.host = GameHost(game.world)
        self.pending: str | None = None  # a deadly step waiting for its confirmation
        self.question = ""
        self.finished = False
        self.morgue_path = None
        self.turn_ms: list[float] = []  # action + redraw, for the benchmark
        self._turn_before = 0  # the turn the last action started on (its messages are bold)
        self._drawn = False  # the first frame's redraw has run
        #: bool (H, W): cells seen on this depth (travel and explore use it; a save keeps it)
        self.known = getattr(game, "known", None)
        self._known_depth = game.depth if self.known is not None else 0
        self.repeats = RepeatFilter()  # held keys never queue up (tui/keyrepeat.py)
        self._explored_out = None  # (depth, cells known) when explore last had nothing left
        #: (pressed, handled, ran a turn) per turn key, when a benchmark asks (a list)
        self.key_trace: list | None = None

    # ------------------------------------------------------------ layout
    def compose(self) -> ComposeResult:
        with Horizontal(id="main"):
            yield GameMap(self.host, glyphs=self.app.glyphs, id="map")
            with VerticalScroll(id="panel"):
                yield Quiet("", id="g-stats", fixed=True)
                yield Static("Underfoot", classes="panel-head")
                yield Quiet("", id="g-under")
                yield Static("In sight", classes="panel-head")
                yield Quiet("", id="g-sights")
                yield Static("Examine", classes="panel-head look-only")
                yield Quiet("", id="g-look", classes="look-only")
        yield Quiet("", id="g-log", fixed=True)
        yield StatusBar("", id="status", fixed=True)
        yield TooSmall("", id="too-small")

    @property
    def map(self) -> GameMap:
        return self.query_one("#map", GameMap)

    def on_mount(self) -> None:
        m = self.map
        m.focus()
        self._layout_for(self.app.size.width, self.app.size.height)
        # The first redraw as soon as the map knows its size (its first Resize, from the first
        # layout), so the game's first frame joins the layouts Textual does anyway on a new
        # screen instead of following them (measured: ~30 ms sooner); else after a refresh.
        m.when_sized = self._first_frame
        self.call_after_refresh(self._first_frame)
        opts = self.app.options
        if opts.cosmetics_on:
            from inprofundis_tui.tui.cosmetics import PHASES_PER_SECOND, cosmetic_seed

            m.cosmetics_on = True
            m.cosmetic_seed = cosmetic_seed(self.game.seed)
            if not opts.deterministic:  # tests step the phase themselves
                self.set_interval(1 / PHASES_PER_SECOND, self.animate)
        if opts.realtime:
            from inprofundis_tui.game.explorer import TICKS_PER_TURN

            # A steady rate: one turn per TICKS_PER_TURN ticks at --rate ticks per second.
            # The clock's turns are "wait" inputs like any other, so a recording replays.
            self._last_input = time.monotonic()
            self._period = TICKS_PER_TURN / max(1, opts.rate)
            self.set_interval(self._period / 2, self._clock_turn)

    def _clock_turn(self) -> None:
        if self.app.screen is not self or self.game.over or self.finished:
            return  # a dialog or the help is open: the game waits for it
        now = time.monotonic()
        if now - self._last_input >= self._period:
            self._last_input = now
            self.action_move("wait")

    def animate(self) -> None:
        """The cosmetic timer: the next animation phase, redrawn (changed spans only).  The
        game is not touched: the same turns and the same world with or without it."""
        if self.app.screen is not self or self.finished:
            return
        m = self.map
        m.phase += 1
        m.sync()

    def _first_frame(self) -> None:
        if self._drawn:
            return
        self._drawn = True
        if self.known is not None:  # a continued game: what was seen, as it is now
            self.map.remember(self.known)
        self.redraw()
        from inprofundis_tui.tui.app import startup_done

        # After this frame is on screen: the collection takes ~50 ms at start-up.
        self.app.after_next_display(startup_done)

    def on_resize(self, event: events.Resize) -> None:
        self._layout_for(event.size.width, event.size.height)
        self.call_after_refresh(self.redraw)

    def _layout_for(self, width: int, height: int) -> None:
        min_w, min_h = MIN_SIZE
        tiny = width < min_w or height < min_h
        self.set_class(tiny, "-tiny")
        self.set_class(width < PANEL_MIN_WIDTH, "-narrow")
        if tiny:
            self.query_one("#too-small", TooSmall).update(
                f"Terminal too small: {width}x{height}.\n"
                f"In Profundis needs at least {min_w}x{min_h}.\nMake the window bigger, or q to quit.")

    # ------------------------------------------------------------ drawing
    def redraw(self) -> None:
        g = self.game
        m = self.map
        if m.world is not g.world:  # a new depth
            self.host.world = g.world
            m.set_world(g.world)
        m.in_sight = g.visible()
        if self.known is None or self.known.shape != m.in_sight.shape or self._known_depth != g.depth:
            self.known = m.in_sight.copy()
            self._known_depth = g.depth
        self.known |= m.in_sight
        m.treasure = g.treasure
        if m.mode != "look":
            m.follow_player(*g.player.pos)
        m.sync()
        self.refresh_info(m.in_sight)

    def refresh_info(self, seen=None) -> None:
        g = self.game
        p = g.player
        ascii_only = self.app.glyphs == "ascii"
        help_key = keymap.display_keys(self.app.effective_keys["help"], ascii_only).split()[0]
        if self.question:  # a question takes the whole line (it must be read)
            status = Text(self.question, "bold reverse")
        elif self.has_class("-narrow") or self.has_class("-tiny"):
            # No panel: what keeps the explorer alive first (the line is cut at the right).
            effects = "".join(f"  {k} {v}" for k, v in sorted(p.effects.items()))
            status = Text(f"hp {p.hp}/{MAX_HP}  breath {p.breath}/{MAX_BREATH}{effects}  "
                          f"depth {g.depth}  turn {g.turn}  score {g.score}  seed {g.seed}  ")
            status.append(f"{help_key} help", "dim")
        else:
            status = Text(f"depth {g.depth}  turn {g.turn}  score {g.score}  seed {g.seed}  "
                          f"hp {p.hp}/{MAX_HP}  breath {p.breath}/{MAX_BREATH}  ")
            status.append(f"{help_key} help", "dim")
        self.query_one("#status", StatusBar).show(status)
        log = Text()
        entries = g.log.entries[-LOG_LINES:]
        for i, msg in enumerate(entries):
            newest = msg.turn >= self._turn_before
            log.append(msg.shown(), "bold" if newest else ("#ff8a5f" if msg.danger else "dim"))
            if i < len(entries) - 1:
                log.append("\n")
        self.query_one("#g-log", Quiet).show(log)
        if self.has_class("-narrow") or self.has_class("-tiny"):
            return
        effects = "  ".join(f"{k} {v}" for k, v in sorted(p.effects.items())) or "-"
        self.query_one("#g-stats", Quiet).show(
            f"{g.name[:24]}\n"
            f"depth {g.depth}/{g.win_depth}  turn {g.turn}\n"
            f"score {g.score}  seed {g.seed}\n"
            f"HP     {bar(p.hp, MAX_HP, 10, ascii_only)} {p.hp}\n"
            f"breath {bar(p.breath, MAX_BREATH, 10, ascii_only)} {p.breath}\n"
            f"status {effects}"
        )
        self.query_one("#g-under", Quiet).show(g.underfoot())
        lines = [f"{what:<10} {direction(dx, dy, ascii_only)}"
                 for _d, what, dx, dy in g.sights(seen)]
        self.query_one("#g-sights", Quiet).show("\n".join(lines) or "nothing of note")
        if self.map.mode == "look":
            self.query_one("#g-look", Quiet).show(self.look_text())

    def look_text(self) -> str:
        g = self.game
        m = self.map
        x, y = m.cursor_x, m.cursor_y
        if m.in_sight is not None and not m.in_sight[y, x]:
            return f"x {x}  y {y}\nout of sight"
        w = g.world
        mat = int(w.mat[y, x])
        lines = [f"x {x}  y {y}", str(M.MATERIALS["describe"][mat])]
        for f, name in enumerate(M.FLUID_NAMES):
            v = int(w.fluid(f)[y, x])
            if v:
                lines.append(f"{name} {v}/8")
        if (x, y) in g.treasure:
            lines.append(f"treasure worth {g.treasure[(x, y)]}")
        if (x, y) == g.exit:
            lines.append("the exit (>)")
        return "\n".join(lines)

    # ------------------------------------------------------------ actions
    def action_move(self, name: str) -> None:
        g = self.game
        if g.over or self.finished:
            return
        m = self.map
        if m.mode == "look" and name in DIRS:
            dx, dy = {"left": (-1, 0), "right": (1, 0), "up": (0, -1), "down": (0, 1)}[name]
            m.set_cursor(m.cursor_x + dx, m.cursor_y + dy)
            m.sync()
            self.refresh_info(m.in_sight)
            return
        if not self.repeats.admit(name, self.app.key_pressed_at()):
            if self.key_trace is not None:
                self.key_trace.append((self.app.key_pressed_at(), self.app.now(), False))
            return  # a held key's repeat that queued during the last turn
        t0 = time.perf_counter()
        started = self.app.now()
        self._last_input = time.monotonic()
        self._turn_before = g.turn
        if self.pending is not None and name == self.pending:
            name = name + "!"
        self.pending = None
        self.question = ""
        q = self.recorder.act(name)
        if q:
            self.pending = name.rstrip("!")
            key = keymap.display_keys(self.app.effective_keys["game.confirm"],
                                      self.app.glyphs == "ascii").split(" ")[0]
            self.question = q.replace("or ! to confirm", f"or {key} to confirm")
        self.redraw()
        self.turn_ms.append((time.perf_counter() - t0) * 1000)
        self.repeats.done(name.rstrip("!"), started, self.app.now())
        if self.key_trace is not None:
            self.key_trace.append((self.app.key_pressed_at(), self.app.now(), True))
        if g.over:
            self.game_over()

    def action_confirm(self) -> None:
        """``!``: take the deadly step the status line asks about (as its key again would)."""
        if self.pending is not None and self.map.mode != "look":
            self.action_move(self.pending)

    def _auto(self, run) -> None:
        """Travel or explore: plain actions through the recorder, then one redraw."""
        g = self.game
        if g.over or self.finished or self.known is None:
            return
        self.pending = None
        self.question = ""
        self._turn_before = g.turn
        msg = run()
        if msg:
            g.say(msg)
        self.redraw()
        if g.over:
            self.game_over()

    def action_descend(self) -> None:
        from inprofundis_tui.game import travel

        g = self.game
        if g.exit is None or g.player.pos == g.exit or self.map.mode == "look":
            self.action_move("descend")
            return
        if not self.known[g.exit[1], g.exit[0]]:
            if self._explored_out == self._explore_key():  # x has nothing left to show
                g.say("You have not found the exit yet, and walking shows nothing more: "
                      "dig, swim or risk a drop.")
            else:
                g.say("You have not found the exit yet (x explores).")
            self.redraw()
            return
        self._auto(lambda: travel.travel_to(g, g.exit, self.known, self.recorder.act,
                                            seen=self.map.remember))

    def _explore_key(self):
        """What explore's verdict depends on: the depth and what is known (it only grows)."""
        return (self.game.depth, int(self.known.sum()) if self.known is not None else -1)

    def action_explore(self) -> None:
        from inprofundis_tui.game import travel

        def run() -> str:
            msg = travel.explore(self.game, self.known, self.recorder.act,
                                 seen=self.map.remember)
            # "Nothing left ...": until something new is seen, > will not send the player
            # back to x (the key is taken after the redraw adds what is in sight)
            self._explored_out = "run out" if msg.startswith("Nothing left") else None
            return msg

        self._auto(run)
        if self._explored_out == "run out":
            self._explored_out = self._explore_key()

    def action_look(self) -> None:
        m = self.map
        if m.mode == "look":
            self.action_leave()
            return
        m.mode = "look"
        m.cursor_x, m.cursor_y = self.game.player.pos
        self.set_class(True, "-look")
        m.sync()
        self.refresh_info(m.in_sight)

    def action_leave(self) -> None:
        self.pending = None
        self.question = ""
        self.map.mode = "play"
        self.set_class(False, "-look")
        self.redraw()

    def action_messages(self) -> None:
        from inprofundis_tui.tui.screens.gamedialogs import MessagesScreen

        self.app.push_screen(MessagesScreen(self.game.log.last(500)))

    def action_quit_game(self) -> None:
        from inprofundis_tui.tui.screens.gamedialogs import QuitGameScreen

        def done(choice: str | None) -> None:
            if choice == "save":
                err = self.save_game()
                if err:
                    self.game.say(err, danger=True)
                    self.redraw()
                    return
                self.write_recording()
                self.app.exit(0)
            elif choice == "abandon":
                self.recorder.act("quit")
                self.game_over()

        replaces = not self.from_save and userdata.save_path().exists()
        self.app.push_screen(QuitGameScreen(replaces), done)

    # ------------------------------------------------------------ ends
    def hang_up(self) -> bool:
        """The terminal is gone: save the game (unless it is over, or saving would replace
        another game's save) and write its recording.  True if it was saved."""
        if self.finished or self.game.over:
            return False
        saved = False
        if self.from_save or not userdata.save_path().exists():
            saved = self.save_game() is None
        self.write_recording()
        return saved

    def save_game(self) -> str | None:
        from inprofundis_tui.game.saves import write_save

        path = userdata.save_path()
        try:
            write_save(self.game, path, known=self.known)
        except OSError as e:
            return f"cannot save to {path}: {e.strerror or e} (nothing was changed)"
        return None

    def write_recording(self) -> None:
        if self.record_path:
            try:
                self.recorder.write(self.record_path)
            except OSError as e:
                self.app.notify(f"cannot write {self.record_path}: {e.strerror or e}",
                                severity="error")

    def game_over(self) -> None:
        """Score row, morgue file, recording; the save of this game is gone; death screen."""
        if self.finished:
            return
        self.finished = True
        from inprofundis_tui.game.morgue import morgue_text, write_morgue
        from inprofundis_tui.game.scores import add_score

        g = self.game
        # The morgue file, then the score row: neither failing (a full disk, a damaged
        # scores.sqlite3, which is left as it is) keeps the other or the end screen from us.
        try:
            self.morgue_path = write_morgue(userdata.morgue_dir(), g)
            # Deterministic mode (tests, snapshots): no temporary path or time stamp on screen.
            where = "DATA/morgue/" if self.app.options.deterministic else str(self.morgue_path)
        except OSError as e:
            where = f"(not written: {e.filename or userdata.morgue_dir()}: {e.strerror or e})"
        try:
            add_score(userdata.scores_path(), g)
        except OSError as e:
            where += (f"\nscore not recorded: {e.filename or userdata.scores_path()}: "
                      f"{e.strerror or e}")
        except sqlite3.Error as e:
            where += f"\nscore not recorded: {userdata.scores_path().name}: {e}"
        if self.from_save:
            try:
                userdata.save_path().unlink()
            except OSError:
                pass
        self.write_recording()
        from inprofundis_tui.tui.screens.gamedialogs import DeathScreen

        text = morgue_text(g, date="" if self.app.options.deterministic else None)
        self.redraw()
        self.app.push_screen(DeathScreen(g, text, where))

    def on_unmount(self) -> None:
        if not self.finished:
            self.write_recording()
