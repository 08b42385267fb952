"""Held keys never queue up: a repeated turn key pressed while the last turn was still being
computed is dropped, as roguelikes do (a held arrow walks as fast as turns complete, and
stops when it is let go -- never a string of turns queued behind it).

A terminal sends a held key as a stream of repeats (about 30 a second).  A turn runs on the UI
thread (its world ticks and its redraw), so while it runs the repeats wait in the app's
queue; were each one a turn, a player letting go of the key would watch the explorer walk on
for as many turns as were queued.  So: a key whose action is the same as the last turn's and
which was pressed before that turn finished is a repeat that arrived during it -> dropped.
Anything else is kept: another action, or the same key pressed after the turn was on screen
(a player can't press one key twice within a turn of ~10 ms; at worst, on a slow machine,
a deliberate double press during one slow turn becomes one turn -- the convention, e.g.
Brogue CE and DCSS flushing keys typed ahead).

Pure logic, no Textual: times are plain seconds on one clock (the key event's stamp and the
clock read when a turn ends must be the same clock: ``tui/app.py`` uses Textual's).
"""

from __future__ import annotations

import math


class RepeatFilter:
    """Decides, per key, whether its action runs (``admit``); told when a turn ends (``done``)."""

    def __init__(self) -> None:
        self.last_action: str | None = None
        self.busy_until = -math.inf  # when the last turn (and its redraw) finished
        self.dropped = 0
        self.admitted = 0

    def admit(self, action: str, pressed_at: float | None) -> bool:
        """Run ``action`` for a key pressed at ``pressed_at``?  (None: not from a key -- the
        real-time clock, a command -- always runs.)"""
        if pressed_at is not None and action == self.last_action and pressed_at < self.busy_until:
            self.dropped += 1
            return False
        self.admitted += 1
        return True

    def done(self, action: str, finished_at: float) -> None:
        """The turn of ``action`` is finished (world ticks and redraw) at ``finished_at``."""
        self.last_action = action
        self.busy_until = finished_at
