"""Progress of a long warm-up: the info type callers receive, and a terminal progress line.

``Progress`` is what ``generation.settle`` passes to a ``progress`` callable (at most about ten
times a second).  ``TerminalProgress`` is such a callable for the command line: it draws one
line on stderr -- phase, a bar when the share done is known, ticks, cells still changing, the
estimated time left -- but only once the run has lasted ``DELAY`` seconds, so quick runs stay
silent.  A small thread redraws the elapsed time while a long kernel runs (kernels release the
GIL); it never touches the world.  The app (a later issue) passes its own callable instead.
"""

from __future__ import annotations

import sys
import threading
import time
from dataclasses import dataclass

#: Show nothing for runs shorter than this (seconds).
DELAY = 0.5
#: Callbacks and redraws at most this often (seconds).
INTERVAL = 0.1


@dataclass(frozen=True)
class Progress:
    phase: str  # "generate: terrain", ..., "place water", "settling"
    ticks: int = 0  # ordinary ticks run so far
    changed: int = -1  # cells changed in the last tick (-1: no tick yet)
    elapsed: float = 0.0  # seconds since the work started
    eta: float | None = None  # estimated seconds left, None when unknown
    fraction: float | None = None  # share of the work done, None when unknown


class Throttle:
    """Calls ``fn`` at most every INTERVAL seconds (``force=True`` always calls)."""

    def __init__(self, fn, start: float | None = None):
        self.fn = fn
        self.start = time.perf_counter() if start is None else start
        self._last = -1.0

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def __call__(self, phase: str, force: bool = False, **info) -> None:
        if self.fn is None:
            return
        now = time.perf_counter()
        if not force and now - self._last < INTERVAL:
            return
        self._last = now
        self.fn(Progress(phase=phase, elapsed=now - self.start, **info))


def _fmt_seconds(s: float) -> str:
    if s < 60:
        return f"{s:.1f}s"
    return f"{int(s // 60)}m{int(s % 60):02d}s"


class TerminalProgress:
    """A progress line on a terminal stream; use as ``with TerminalProgress() as p: f(progress=p)``."""

    def __init__(self, stream=None, delay: float = DELAY, width: int = 20):
        self.stream = sys.stderr if stream is None else stream
        self.delay = delay
        self.width = width
        self.start = time.perf_counter()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._latest: Progress | None = None
        self._at = self.start
        self._shown = False
        self._last_line = 0.0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="progress", daemon=True)
        self._thread.start()

    # -- the callable the warm-up calls
    def __call__(self, info: Progress) -> None:
        with self._lock:
            self._latest = info
            self._at = time.perf_counter()
        self._draw()

    def render(self, info: Progress, elapsed: float) -> str:
        parts = [info.phase]
        if info.fraction is not None:
            done = int(max(0.0, min(1.0, info.fraction)) * self.width)
            parts.append("[" + "#" * done + "." * (self.width - done) + "]")
        if info.ticks:
            parts.append(f"ticks {info.ticks}")
        if info.changed >= 0:
            parts.append(f"changing {info.changed}")
        parts.append(_fmt_seconds(elapsed))
        if info.eta is not None:
            parts.append(f"ETA ~{_fmt_seconds(max(info.eta - (elapsed - info.elapsed), 0.0))}")
        return "  ".join(parts)

    def _draw(self) -> None:
        with self._lock:
            info = self._latest
            if info is None:
                return
            now = time.perf_counter()
            elapsed = now - self.start
            if elapsed < self.delay:
                return
            # Elapsed of the work as seen by the caller, advanced by the time since its report.
            shown = Progress(info.phase, info.ticks, info.changed,
                             info.elapsed + (now - self._at), info.eta, info.fraction)
            line = self.render(shown, shown.elapsed)
            if self.tty:
                self.stream.write("\r\x1b[2K" + line)
            elif now - self._last_line >= 2.0:  # logs: a plain line now and then
                self.stream.write(line + "\n")
                self._last_line = now
            else:
                return
            self.stream.flush()
            self._shown = True

    def _run(self) -> None:
        while not self._stop.wait(INTERVAL):
            self._draw()

    def close(self) -> None:
        self._stop.set()
        self._thread.join()
        with self._lock:
            if self._shown and self.tty:
                self.stream.write("\r\x1b[2K")
                self.stream.flush()

    def __enter__(self) -> "TerminalProgress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
