"""Held keys never queue up: of the repeats of a turn key that arrive while its last turn runs,
one is kept (it runs next: no idle gap, and a quick double press is two steps) and the rest are
dropped, as roguelikes do -- a held arrow walks as fast as turns complete and stops when let
go, at most one turn late; never a string of turns queued behind it.

A terminal sends a held key as a stream of repeats (about 30 a second).  A turn runs on the UI
thread (its world ticks and its redraw), so repeats that arrive meanwhile wait in the app's
queue; were each one a turn, a player letting go of the key would watch the explorer walk on
for as many turns as were queued.  The rule, per key, against the last turn that ran (the
same action; from ``start`` to ``end``):

- pressed before ``start``: it was already waiting when that turn began -> dropped (stale);
- pressed between ``start`` and ``end``: the first such key is kept, any other dropped;
- pressed after ``end``, or another action, or not from a key (the real-time clock): runs.

So at most one key of a held stream waits at any time, and the wait is at most about a turn.
Three presses of one key within one slow turn count as two.

Pure logic, no Textual: times are plain seconds on one clock (the key event's stamp, and the
clock read when a turn starts and ends: ``tui/app.py`` uses Textual's).
"""

from __future__ import annotations

import math


class RepeatFilter:
    """Decides, per key, whether its action runs (``admit``); told of each turn (``done``)."""

    def __init__(self) -> None:
        self.last_action: str | None = None
        self.start = -math.inf  # when the last turn began
        self.end = -math.inf  # when it (and its redraw) finished
        self.kept = False  # a key pressed during the last turn was kept already
        self.dropped = 0
        self.admitted = 0

    def admit(self, action: str, pressed_at: float | None) -> bool:
        """Run ``action`` for a key pressed at ``pressed_at``?  (None: not from a key -- the
        real-time clock, a command -- always runs.)"""
        if pressed_at is not None and action == self.last_action and pressed_at < self.end:
            if pressed_at < self.start or self.kept:
                self.dropped += 1
                return False
            self.kept = True
        self.admitted += 1
        return True

    def done(self, action: str, started_at: float, finished_at: float) -> None:
        """The turn of ``action`` ran from ``started_at`` to ``finished_at`` (its redraw too)."""
        self.last_action = action
        self.start = started_at
        self.end = finished_at
        self.kept = False
