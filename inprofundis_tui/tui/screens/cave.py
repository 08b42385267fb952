"""The cave screen: the map, the side panel, the status bar, and every sandbox action.

The frame loop (``frame``) runs at the frame cap: it syncs the map (dirty spans only) and, at
most four times a second, the status bar and the panel -- numbers that change every tick would
otherwise cost bytes every frame.  The simulation itself runs on the runner's clock thread.

In deterministic mode (tests, snapshots) there is no clock thread: the simulation starts
paused, advances only by ``step``, and the status bar shows no wall-clock numbers.
"""

from __future__ import annotations

from textual.timer import Timer

import os
import time
from pathlib import Path

from rich.text import Text
from textual import events
from textual.app import ComposeResult
from textual.containers import Horizontal, VerticalScroll
from textual.screen import Screen
from textual.widgets import Static

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import write_level
from inprofundis_tui.tui import keymap
from inprofundis_tui.tui.governor import FrameGovernor, writer_backlog
from inprofundis_tui.tui.mapview import MapView
from inprofundis_tui.tui.options import MIN_SIZE, PANEL_MIN_WIDTH
from inprofundis_tui.game.clock import SimRunner
from inprofundis_tui.game.sandbox import BRUSH_SIZES, TOOLS, is_fluid_tool
from inprofundis_tui.tui.widgets import (
    Quiet,
    StatusBar,
    TooSmall,
    ledger_text,
    legend_text,
    look_text,
    minimap_text,
)

PANEL_PERIOD = 0.25  # seconds between status/panel refreshes while running
#: Seconds between whole-world sums (fluid ledger, total water) unless an action asks: on a
#: 4096x2048 world they cost ~15 ms, at four a second 6% of a core with nothing moving.
LEDGER_PERIOD = 1.0
#: At rest the frame loop slows down: after IDLE_AFTER seconds with no map row redrawn and no
#: cell changed by the simulation, frames come IDLE_FPS times a second (the status bar still
#: updates several times a second) until a row is drawn, a tick changes something or an
#: action redraws -- then the full rate at once.  Idle CPU on a settled 4096x2048 cave was
#: 4.0-5.2% of a core at 30 frames/s, most of it the frame loop.
IDLE_FPS = 6
IDLE_AFTER = 1.0
MESSAGE_SECONDS = 4.0
MINIMAP_SIZE = (22, 7)


class CaveScreen(Screen):
    BINDINGS = keymap.bindings("cave")

    def __init__(self, world, title: str = "", source: str | None = None) -> None:
        super().__init__()
        opts = self.app.options
        self.world = world
        self.world_title = title
        self.source = source  # level path it came from, if any
        self.runner = SimRunner(world, rules=opts.rules, engine=opts.engine, rate=opts.rate,
                                threaded=not opts.deterministic,
                                threads=opts.threads or os.cpu_count() or 1)
        self.tool = "rock"
        self._message = ""
        self._message_at = 0.0
        self._last_panel = 0.0
        self._last_ledger = -1e9
        self._ledger_cache = ("", 0)  # (ledger text, total water)
        self._fps_samples: list[float] = []
        self._timer = None
        self._governor: FrameGovernor | None = None  # over SSH: frames follow the link
        self._full_fps = opts.fps  # the rate asked (or the governor's), when not idle
        self._timer_fps = 0  # the rate the frame timer runs at now
        self._busy_at = 0.0  # the last frame that drew a row or saw a tick change cells

    # ------------------------------------------------------------ layout
    def compose(self) -> ComposeResult:
        with Horizontal(id="main"):
            yield MapView(self.runner, glyphs=self.app.glyphs, id="map")
            with VerticalScroll(id="panel"):
                yield Quiet("", id="where", fixed=True)
                yield Quiet("", id="minimap", fixed=True)
                yield Static("Tool", classes="panel-head")
                yield Quiet("", id="tool", fixed=True)
                yield Static("Look", classes="panel-head look-only")
                yield Quiet("", id="look", classes="look-only")
                yield Static("Fluids", classes="panel-head")
                yield Quiet("", id="ledger", fixed=True)
                yield Static("Legend", classes="panel-head")
                yield Quiet("", id="legend")
        yield StatusBar("", id="status", fixed=True)
        yield TooSmall("", id="too-small")

    @property
    def map(self) -> MapView:
        return self.query_one("#map", MapView)

    def on_mount(self) -> None:
        self.map.focus()
        self._layout_for(self.app.size.width, self.app.size.height)
        self.query_one("#legend", Quiet).show(legend_text(self.map.palette))
        self.runner.start()
        if not (self.app.options.deterministic or self.app.options.paused):
            self.runner.set_paused(False)  # runs as soon as the map shows
        if not self.app.options.deterministic:
            # Deterministic mode has no frame timer: nothing changes by itself there, and every
            # action redraws at once (after_change), so the screen is exactly what was done.
            # A Timer that does not skip: set_interval drops a deadline that passed while the
            # previous frame ran, which measured 59.93 frames/s when 60 were asked; without
            # skipping a late frame is drawn late instead, so the asked rate is kept on average.
            self._start_frame_timer(self.app.options.fps)
            if os.environ.get("SSH_CONNECTION"):
                self._governor = FrameGovernor(self.app.options.fps)
        self.call_after_refresh(self._first_frame)

    def _start_frame_timer(self, fps: int) -> None:
        self._timer_fps = fps
        if self._timer is not None:
            self._timer.stop()
            self._timers.discard(self._timer)
        self._timer = Timer(self, 1 / max(1, fps), name="frame", callback=self.frame, skip=False)
        self._timer._start()
        self._timers.add(self._timer)

    def _first_frame(self) -> None:
        self.map.follow_cursor()
        self.frame(force_panel=True)
        from inprofundis_tui.tui.app import startup_done

        # After this frame is on screen: the collection takes ~50 ms at start-up.
        self.app.after_next_display(startup_done)

    def on_unmount(self) -> None:
        self.runner.stop()

    def on_resize(self, event: events.Resize) -> None:
        self._layout_for(event.size.width, event.size.height)
        self.call_after_refresh(self.after_change)  # the status bar's content depends on width

    def _layout_for(self, width: int, height: int) -> None:
        """Collapse the panel when narrow; show 'too small' below the minimum size."""
        min_w, min_h = MIN_SIZE
        tiny = width < min_w or height < min_h
        self.set_class(tiny, "-tiny")
        self.set_class(width < PANEL_MIN_WIDTH, "-narrow")
        if tiny:
            self.query_one("#too-small", TooSmall).update(
                f"Terminal too small: {width}x{height}.\n"
                f"In Profundis needs at least {min_w}x{min_h}.\nMake the window bigger, or q to quit."
            )
        self._last_panel = 0.0

    # ------------------------------------------------------------ frame loop
    def frame(self, force_panel: bool = False) -> None:
        """One frame.  The frame timer's frames (``force_panel`` False) may leave far-off map
        rows for the next frame (``MapView.sync(defer_far=True)``); an action's never does."""
        if self.runner.error is not None:
            err, self.runner.error = self.runner.error, None
            self.runner.set_paused(True)
            self.say(f"simulation stopped: {type(err).__name__}: {err}")
        m = self.map
        drawn = m.sync(defer_far=not force_panel)
        now = time.monotonic()
        if drawn or force_panel or self.runner.last_changed:
            self._busy_at = now
        if self._timer is not None:
            want = self._full_fps
            if now - self._busy_at >= IDLE_AFTER:
                want = min(want, IDLE_FPS)
            if want != self._timer_fps:
                self._start_frame_timer(want)
        self._fps_samples.append(now)
        if len(self._fps_samples) > 90:
            del self._fps_samples[:30]
        if force_panel or now - self._last_panel >= PANEL_PERIOD:
            self._last_panel = now
            if self._governor is not None:
                fps = self._governor.observe(writer_backlog(self.app), now)
                if fps is not None:
                    self._full_fps = fps
                    self._start_frame_timer(fps)
            self.refresh_info(force_ledger=force_panel)

    def fps(self) -> float:
        s = [t for t in self._fps_samples if self._fps_samples[-1] - t <= 1.0]
        if len(s) < 2 or s[-1] <= s[0]:
            return 0.0
        return (len(s) - 1) / (s[-1] - s[0])

    def say(self, text: str) -> None:
        self._message = text
        self._message_at = time.monotonic()
        self._last_panel = 0.0

    def refresh_info(self, force_ledger: bool = True) -> None:
        """Status bar and side panel (only widgets whose text changed get redrawn).  The
        whole-world sums are redone every LEDGER_PERIOD, or at once when ``force_ledger``."""
        opts = self.app.options
        r = self.runner
        m = self.map
        wd = self.world
        now = time.monotonic()
        with r.lock:
            tick = wd.tick
            if force_ledger or opts.deterministic or now - self._last_ledger >= LEDGER_PERIOD:
                self._last_ledger = now
                # under the lock: the clock thread's pour books into the same arrays
                units = r.sandbox.units()
                self._ledger_cache = (ledger_text(units, r.sandbox.ledger, r.reactions()),
                                      int(units[M.WATER]))
            ledger, total = self._ledger_cache
            look = look_text(wd, m.cursor_x, m.cursor_y) if m.mode == "look" else ""
        narrow = self.has_class("-narrow")
        state = "PAUSED" if r.paused else "RUN"
        parts = [f"{state} tick {tick}"]
        if opts.deterministic:
            parts.append(f"{r.rate} t/s")
        else:
            parts.append(f"{r.measured_rate():.0f}/{r.rate} t/s")
            parts.append(f"{self.fps():.0f} fps")
        parts.append(f"water {total}")
        parts.append(f"moving {r.last_changed}")
        parts += r.region_parts(m.view_origin())  # tells the runner the view; "simulating view ± M"
        if narrow:
            parts.append(f"@{m.cursor_x},{m.cursor_y} {self.tool}{m.brush}")
        msg = self._message
        if msg and not opts.deterministic and time.monotonic() - self._message_at > MESSAGE_SECONDS:
            msg = self._message = ""
        help_key = keymap.display_keys(self.app.effective_keys["help"], self.app.glyphs == "ascii")
        status = Text(" | ".join(parts))
        tail = msg or (look.replace("\n", ", ") if (look and narrow) else f"{help_key.split()[0]} help")
        status.append("  ")
        status.append(tail, "bold" if msg else "dim")
        self.query_one("#status", StatusBar).show(status)
        if narrow or self.has_class("-tiny"):
            return
        ox, oy, vw, vh = m.view_origin()
        self.query_one("#where", Quiet).show(
            f"{self.world_title[:24]}\n{wd.width}x{wd.height}  cursor {m.cursor_x},{m.cursor_y}"
        )
        mw, mh = MINIMAP_SIZE
        with r.lock:
            mini = minimap_text(wd, (ox, oy, vw, vh), (m.cursor_x, m.cursor_y), mw, mh, m.glyphs)
        self.query_one("#minimap", Quiet).show(mini)
        pour = r.pour_fluid if r.pour_at is not None else "off"
        self.query_one("#tool", Quiet).show(
            f"paint {self.tool}  brush {m.brush}\npour {pour}   mode {m.mode}"
        )
        self.query_one("#look", Quiet).show(look)
        self.query_one("#ledger", Quiet).show(ledger)

    def after_change(self) -> None:
        """Redraw now after an action (do not wait for the next frame)."""
        self.frame(force_panel=True)

    # ------------------------------------------------------------ cursor
    def action_cursor(self, dx: int, dy: int) -> None:
        self.map.move_cursor(dx, dy)
        self._cursor_moved()

    def _cursor_moved(self) -> None:
        m = self.map
        if self.runner.pour_at is not None:
            self.runner.pour_at = (m.cursor_x, m.cursor_y, m.brush)
        self.after_change()

    def action_center(self) -> None:
        self.map.follow_cursor(center=True)
        self.after_change()

    def action_goto_start(self) -> None:
        start = self.world.start or (self.world.width // 2, self.world.height // 2)
        self.map.set_cursor(*start)
        self._cursor_moved()

    # ------------------------------------------------------------ simulation
    def action_pause(self) -> None:
        paused = self.runner.toggle_pause()
        self.say("paused" if paused else "running")
        self.after_change()

    def action_step(self) -> None:
        self.runner.set_paused(True)
        self.runner.step_now(1)
        self.after_change()

    def action_faster(self) -> None:
        self.say(f"{self.runner.faster()} ticks per second")
        self.after_change()

    def action_slower(self) -> None:
        self.say(f"{self.runner.slower()} ticks per second")
        self.after_change()

    # ------------------------------------------------------------ sandbox
    def _edit(self, fn) -> None:
        with self.runner.lock:
            res = fn(self.runner.sandbox)
        self.runner.poke()  # the clock thread leaves rest mode: the edit starts flowing now
        if res.message:
            self.say(res.message)
        self.after_change()

    def action_paint(self) -> None:
        m = self.map
        self._edit(lambda sb: sb.paint(m.cursor_x, m.cursor_y, m.brush, self.tool))

    def action_erase(self) -> None:
        m = self.map
        self._edit(lambda sb: sb.paint(m.cursor_x, m.cursor_y, m.brush, "air"))

    def action_material(self, step: int) -> None:
        self.tool = TOOLS[(TOOLS.index(self.tool) + step) % len(TOOLS)]
        self.say(f"material: {self.tool}")
        self.after_change()

    def action_pick(self, name: str) -> None:
        if name in TOOLS:
            self.tool = name
            self.say(f"material: {self.tool}")
            self.after_change()

    def action_brush(self, step: int) -> None:
        m = self.map
        i = BRUSH_SIZES.index(m.brush) if m.brush in BRUSH_SIZES else 0
        m.brush = BRUSH_SIZES[min(max(0, i + step), len(BRUSH_SIZES) - 1)]
        if self.runner.pour_at is not None:
            self.runner.pour_at = (m.cursor_x, m.cursor_y, m.brush)
        self.say(f"brush {m.brush}")
        self.after_change()

    def action_pour(self) -> None:
        m = self.map
        with self.runner.lock:
            if self.runner.pour_at is None:
                # the hose pours the fluid picked as the tool, else water
                fluid = self.tool if is_fluid_tool(self.tool) else "water"
                self.runner.pour_fluid = fluid
                self.runner.pour_at = (m.cursor_x, m.cursor_y, m.brush)
                m.mode = "pour"
                self.say(f"pouring {fluid} at the cursor (w again stops)")
            else:
                self.runner.pour_at = None
                m.mode = "paint"
                self.say("pouring stopped")
        self.after_change()

    def action_open_dam(self) -> None:
        m = self.map
        self._edit(lambda sb: sb.open_dam(m.cursor_x, m.cursor_y, m.brush))

    def action_undo(self) -> None:
        self._edit(lambda sb: sb.undo())

    def action_look(self) -> None:
        m = self.map
        if m.mode == "look":
            m.mode = "pour" if self.runner.pour_at is not None else "paint"
        else:
            m.mode = "look"
        self.set_class(m.mode == "look", "-look")
        self.after_change()

    def action_leave(self) -> None:
        m = self.map
        with self.runner.lock:
            self.runner.pour_at = None
        m.mode = "paint"
        self.set_class(False, "-look")
        self.after_change()

    def action_to_title(self) -> None:
        self.app.back_to_title()

    # ------------------------------------------------------------ save
    def default_save_path(self) -> str:
        stem = Path(self.source).stem if self.source else f"cave-{self.world.seed}"
        folder = self.app.options.save_dir or Path(".")
        return str(Path(folder) / f"{stem}-t{self.world.tick}.txt")

    def save_to(self, path: Path) -> str | None:
        """Write the world to ``path``; an error message, or None when saved."""
        with self.runner.lock:
            snapshot = self.world.copy()
        parent = path.parent if str(path.parent) else Path(".")
        if not parent.is_dir():
            return f"cannot save: folder {parent} does not exist"
        try:
            write_level(snapshot, path)
        except OSError as e:
            return f"cannot write {path}: {e.strerror or e} (nothing was changed)"
        except ValueError as e:  # a world the level format cannot hold (the writer refuses it)
            return f"cannot save: {e} (nothing was written)"
        return None

    def action_save(self) -> None:
        from inprofundis_tui.tui.screens.save import SaveScreen

        was_paused = self.runner.paused
        self.runner.set_paused(True)  # what is saved is what the dialog opened on

        def done(result: str | None) -> None:
            if result:
                self.say(f"saved {result}")
            self.runner.set_paused(was_paused)
            self.after_change()

        self.app.push_screen(SaveScreen(self.default_save_path(), self.save_to), done)

    # ------------------------------------------------------------ mouse
    def on_map_view_pointer(self, msg: MapView.Pointer) -> None:
        sb = self.runner.sandbox
        m = self.map
        if msg.kind == "up":
            sb.end_stroke()
            return
        if msg.kind == "down":
            sb.begin_stroke()
        m.set_cursor(msg.x, msg.y)
        if m.mode == "look":
            self._cursor_moved()
            return
        if msg.button == 1:
            tool = self.tool
        elif msg.button == 3:
            tool = "air"
        else:
            self._cursor_moved()
            return
        if self.runner.pour_at is not None:
            self.runner.pour_at = (m.cursor_x, m.cursor_y, m.brush)
            self.after_change()
            return
        self._edit(lambda s: s.paint(m.cursor_x, m.cursor_y, m.brush, tool))
