"""The replay viewer: a recording played back on the game screen, paused, stepped, faster or
slower (``inprofundis replay FILE --view``).

Each step feeds the next recorded input to the game and compares the state hash with the
recorded one, so a desync shows on screen at the turn it happens.  Nothing is written: no
score, no morgue, no save.
"""

from __future__ import annotations

from rich.text import Text

from inprofundis_tui.tui import keymap
from inprofundis_tui.tui.screens.game import GameScreen
from inprofundis_tui.tui.widgets import StatusBar

SPEEDS = (1, 2, 5, 10, 20, 50, 100)  # inputs per second


class ReplayScreen(GameScreen, inherit_bindings=False):
    BINDINGS = keymap.bindings("replay")

    def __init__(self, doc: dict, game) -> None:
        super().__init__(game, None)
        self.doc = doc
        self.index = 0
        self.paused = True
        self.speed = 10
        self.desync: int | None = None
        self._timer = None

    def hang_up(self) -> bool:
        return False  # a replay writes nothing

    def on_mount(self) -> None:
        super().on_mount()
        if not self.app.options.deterministic:
            self._timer = self.set_interval(1 / self.speed, self._tick, pause=True)

    # ------------------------------------------------------------ stepping
    def step_once(self) -> bool:
        """Feed the next input; False at the end."""
        inputs = self.doc["inputs"]
        if self.index >= len(inputs):
            return False
        g = self.game
        g.act(inputs[self.index])
        if self.desync is None and g.state_hash() != self.doc["hashes"][self.index]:
            self.desync = g.turn
        self.index += 1
        return True

    def _tick(self) -> None:
        if self.paused:
            return
        if not self.step_once():
            self.set_paused(True)
        self.redraw()

    def set_paused(self, paused: bool) -> None:
        self.paused = paused
        if self._timer is not None:
            self._timer.resume() if not paused else self._timer.pause()

    def _retime(self) -> None:
        if self._timer is not None:
            self._timer.stop()
            self._timer = self.set_interval(1 / self.speed, self._tick, pause=self.paused)

    def action_pause(self) -> None:
        self.set_paused(not self.paused)
        self.redraw()

    def action_step(self) -> None:
        self.set_paused(True)
        self.step_once()
        self.redraw()

    def action_faster(self) -> None:
        higher = [s for s in SPEEDS if s > self.speed]
        self.speed = higher[0] if higher else self.speed
        self._retime()
        self.redraw()

    def action_slower(self) -> None:
        lower = [s for s in SPEEDS if s < self.speed]
        self.speed = lower[-1] if lower else self.speed
        self._retime()
        self.redraw()

    def action_close(self) -> None:
        self.app.exit(0)

    def game_over(self) -> None:  # a replay writes nothing
        pass

    def write_recording(self) -> None:
        pass

    # ------------------------------------------------------------ drawing
    def refresh_info(self, seen=None) -> None:
        super().refresh_info(seen)
        g = self.game
        state = "PAUSED" if self.paused else "PLAY"
        n = len(self.doc["inputs"])
        over = f"{g.outcome}  " if g.over else ""
        status = Text(f"REPLAY {state} {self.speed}/s  {self.index}/{n}  turn {g.turn}  "
                      f"depth {g.depth}  score {g.score}  {over}")
        if self.desync is not None:
            status.append(f"desync at turn {self.desync}", "bold reverse")
        elif self.index >= n:
            status.append("end, hash matches" if g.state_hash() == self.doc["final"]["hash"]
                          else "end, final hash differs", "bold")
        else:
            status.append("space play  . step  +/- speed  q quit", "dim")
        self.query_one("#status", StatusBar).show(status)
