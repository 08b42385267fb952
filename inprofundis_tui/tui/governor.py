"""Frame rate adapted to a slow link (used when ``SSH_CONNECTION`` is set).

Textual writes each frame through a queue that a thread drains to the terminal (at most 30
writes queued; when it is full the event loop itself blocks, and keys stall).  When the link
is slower than the frames, writes pile up in that queue: the *backlog*.  ``FrameGovernor``
looks at it a few times a second and

- halves the frame rate (not below ``floor``) whenever two or more writes are waiting;
- after ``calm_s`` seconds with nothing waiting, raises it by half again, up to the cap.

So on a fast link nothing changes, and on a slow one the picture stays current (frames are
dropped, never queued).  Pure: the caller passes the backlog and the time (tests step it).
"""

from __future__ import annotations


class FrameGovernor:
    def __init__(self, cap: int, floor: int = 5, calm_s: float = 2.0) -> None:
        self.cap = max(1, int(cap))
        self.floor = min(self.cap, max(1, int(floor)))
        self.calm_s = calm_s
        self.fps = self.cap
        self._calm_since: float | None = None

    def observe(self, backlog: int, now: float) -> int | None:
        """Record the writes waiting at time ``now``; the new frame rate if it changes."""
        old = self.fps
        if backlog >= 2:
            self.fps = max(self.floor, self.fps // 2)
            self._calm_since = now
        elif backlog == 1 or self._calm_since is None:
            self._calm_since = now
        elif now - self._calm_since >= self.calm_s and self.fps < self.cap:
            self.fps = min(self.cap, self.fps + max(1, self.fps // 2))
            self._calm_since = now
        return self.fps if self.fps != old else None


def writer_backlog(app) -> int:
    """Writes waiting in the Textual driver's output queue (0 when it has none: headless)."""
    thread = getattr(getattr(app, "_driver", None), "_writer_thread", None)
    queue = getattr(thread, "_queue", None)
    try:
        return int(queue.qsize()) if queue is not None else 0
    except (AttributeError, NotImplementedError):
        return 0
