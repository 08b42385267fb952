"""The loading screen: shows progress while kernels compile and a cave is generated.

The work runs in a thread worker (``worldsource.prepare``); the thread only stores the latest
progress, and a UI timer shows it (no call into the UI per settle tick).
"""

from __future__ import annotations

import threading
import time

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.screen import Screen
from textual.widgets import ProgressBar, Static

from inprofundis_tui.game.worldsource import Job, prepare


class LoadingScreen(Screen):
    def __init__(self, job: Job) -> None:
        super().__init__()
        self.job = job
        self._latest = ("start", None, "Starting...")
        self._lock = threading.Lock()
        self._shown = None

    def compose(self) -> ComposeResult:
        with Vertical(id="loading-box"):
            yield Static("In Profundis", id="loading-title")
            yield Static("Starting...", id="loading-text")
            yield ProgressBar(total=None, show_eta=False, id="loading-bar")

    def on_mount(self) -> None:
        self._t0 = time.monotonic()
        self.set_interval(0.1, self._show)
        self.run_worker(self._work, thread=True, exclusive=True, name="prepare-world")

    def _report(self, stage, fraction, text) -> None:
        with self._lock:
            self._latest = (stage, fraction, text)

    def _show(self) -> None:
        with self._lock:
            latest = self._latest
        # Whole seconds elapsed: the text visibly moves even while one step takes long.
        seconds = int(time.monotonic() - self._t0)
        if (latest, seconds) == self._shown:
            return
        self._shown = (latest, seconds)
        _, fraction, text = latest
        self.query_one("#loading-text", Static).update(f"{text}\n{seconds} s")
        bar = self.query_one("#loading-bar", ProgressBar)
        if fraction is None:
            bar.update(total=None)
        else:
            bar.update(total=100, progress=round(100 * fraction))

    def _work(self) -> None:
        if self.job.world is None:  # generating: a long job that allocates, collect as usual
            import gc

            gc.enable()
        try:
            world, title = prepare(self.job, self._report)
        except Exception as e:  # shown, never a traceback over the terminal
            self.app.call_from_thread(self.app.loading_failed, f"{type(e).__name__}: {e}")
            return
        self.app.call_from_thread(self.app.show_cave, world, title)
