"""A small app to watch a Life pattern run (``inprofundis life PATTERN --watch``).

Self-contained on purpose: its own App, screen bindings and CSS, nothing shared with the cave
screen.  The board is drawn with half blocks, two board rows per terminal row (``▀ ▄ █``), so a
cell is roughly square; a board larger than the view shows the part around the centre, and the
arrows pan.  Ticks run from a timer on the UI thread: a 1024x1024 tick takes ~0.1 ms, far below a
frame.  Keys: space pause/resume, ``.`` one tick, ``+``/``-`` speed, arrows pan (shift: x10),
``q`` quit.
"""

from __future__ import annotations

import time

import numpy as np
from rich.segment import Segment
from rich.style import Style
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.strip import Strip
from textual.widget import Widget
from textual.widgets import Static

from inprofundis_tui.simulation.life import LifeBoard

#: Ticks per second the speed keys step through.
RATES = (1, 2, 5, 10, 20, 30, 60, 120, 300, 1000, 3000, 10000)
DEFAULT_RATE = 10
FRAME_S = 1 / 30
#: Index by 2 * top + bottom.
HALF_BLOCKS = np.array([" ", "▄", "▀", "█"])
CELL_STYLE = Style(color="#9fe870", bgcolor="#0b0d12")


class LifeView(Widget):
    """The board, two rows a line; (``ox``, ``oy``) is the board cell at the view's top left."""

    DEFAULT_CSS = "LifeView { width: 1fr; height: 1fr; }"

    def __init__(self, life: LifeBoard, **kwargs) -> None:
        super().__init__(**kwargs)
        self.life = life
        self.ox = self.oy = None  # set on the first layout: centred
        self._board = life.board()

    def snapshot(self) -> None:
        """Take the board to draw (called after every batch of ticks)."""
        self._board = self.life.board()
        self.refresh()

    def clamp(self) -> None:
        vw, vh = self.size.width, self.size.height * 2
        h, w = self._board.shape
        if self.ox is None:
            self.ox, self.oy = (w - vw) // 2, (h - vh) // 2
        self.ox = max(min(self.ox, w - vw), 0) if w > vw else (w - vw) // 2
        self.oy = max(min(self.oy, h - vh), 0) if h > vh else (h - vh) // 2

    def pan(self, dx: int, dy: int) -> None:
        self.clamp()
        self.ox += dx
        self.oy += dy
        self.clamp()
        self.refresh()

    def render_line(self, y: int) -> Strip:
        self.clamp()
        vw = self.size.width
        h, w = self._board.shape
        rows = []
        for r in (self.oy + 2 * y, self.oy + 2 * y + 1):
            row = np.zeros(vw, np.intp)
            if 0 <= r < h:
                x0, x1 = max(self.ox, 0), min(self.ox + vw, w)
                if x1 > x0:
                    row[x0 - self.ox : x1 - self.ox] = self._board[r, x0:x1]
            rows.append(row)
        text = "".join(HALF_BLOCKS[2 * rows[0] + rows[1]])
        return Strip([Segment(text, CELL_STYLE)], vw)


class LifeApp(App, inherit_bindings=False):
    """Watch ``life`` run; ``life`` is left at the tick shown when the app quits."""

    CSS = """
    Screen { background: #0b0d12; }
    #life-status { height: 1; background: #1b1e2b; color: #c8c8d0; padding: 0 1; }
    """
    BINDINGS = [
        Binding("space", "pause", "pause/resume"),
        Binding("full_stop", "step", "one tick"),
        Binding("plus,equals_sign", "faster", "faster"),
        Binding("minus", "slower", "slower"),
        Binding("left", "pan(-1, 0)", show=False),
        Binding("right", "pan(1, 0)", show=False),
        Binding("up", "pan(0, -1)", show=False),
        Binding("down", "pan(0, 1)", show=False),
        Binding("shift+left", "pan(-10, 0)", show=False),
        Binding("shift+right", "pan(10, 0)", show=False),
        Binding("shift+up", "pan(0, -10)", show=False),
        Binding("shift+down", "pan(0, 10)", show=False),
        Binding("q,escape", "quit", "quit"),
    ]

    def __init__(self, life: LifeBoard, name: str = "", paused: bool = False, **kwargs) -> None:
        kwargs.setdefault("ansi_color", True)
        super().__init__(**kwargs)
        self.life = life
        self.pattern_name = name
        self.paused = paused
        self.rate = DEFAULT_RATE
        self._owed = 0.0  # ticks earned by the clock but not yet run
        self._last = time.perf_counter()

    def compose(self) -> ComposeResult:
        self.view = LifeView(self.life, id="life-view")
        self.status = Static("", id="life-status")
        yield self.view
        yield self.status

    def on_mount(self) -> None:
        self.update_status()
        self.set_interval(FRAME_S, self.frame)

    def frame(self) -> None:
        now = time.perf_counter()
        elapsed, self._last = now - self._last, now
        if self.paused:
            return
        # Ticks follow the clock, not the frame rate; a stall never causes a burst of catch-up.
        self._owed = min(self._owed + elapsed * self.rate, self.rate * 0.25 + 1)
        n = int(self._owed)
        if n:
            self._owed -= n
            self.advance(n)

    def advance(self, ticks: int) -> None:
        self.life.step(ticks)
        self.view.snapshot()
        self.update_status()

    def update_status(self) -> None:
        state = "paused" if self.paused else f"{self.rate} ticks/s"
        border = "torus" if self.life.wrap else "dead border"
        self.status.update(
            f"{self.pattern_name}  tick {self.life.tick}  population {self.life.population()}  "
            f"{self.life.width}x{self.life.height} {border}  {state}   "
            "space pause  . step  +/- speed  arrows pan  q quit"
        )

    def action_pause(self) -> None:
        self.paused = not self.paused
        self._owed = 0.0
        self.update_status()

    def action_step(self) -> None:
        self.paused = True
        self.advance(1)

    def action_faster(self) -> None:
        self.rate = next((r for r in RATES if r > self.rate), RATES[-1])
        self.update_status()

    def action_slower(self) -> None:
        self.rate = next((r for r in reversed(RATES) if r < self.rate), RATES[0])
        self.update_status()

    def action_pan(self, dx: int, dy: int) -> None:
        self.view.pan(dx, dy)
