"""Getting a world ready for the map, off the UI thread, with progress to show.

``prepare(job, report)`` runs in a worker thread while the loading screen shows ``report``'s
messages: it first makes sure the numba kernels are compiled (the first start with an empty JIT
cache takes seconds -- this is why the loading screen exists), then loads or generates the
world.  Textual-free; the engine is imported here, lazily, so the first frame does not wait for
numba to import.

Warm start (``play --seed S``, JIT cache warm, <= 1 s to the game's first frame): the numba
work is Python-heavy and holds the GIL (measured: a thread loading the cached kernels gets
~5% of the interpreter while another thread runs Python), so overlapping it with Textual's
start-up saves little; what counts is doing less before the first frame.  ``start_warmup(job)``
therefore starts generating the first cave at once, in a thread started before Textual is even
imported, loading only the kernels generation needs (numba loads each on its first call); the
rest of ``compile_kernels`` (the other rulesets, passes the cave did not use yet) waits until
the UI says its first frame is up (``ui_ready``), so it does not compete with that frame.  A
level file (``play LEVEL``, ``sandbox LEVEL``: ``job.world`` given) does the same: the thread
first loads the kernels that world's first tick needs (one tick of a copy), which is all the
loading screen waits for (``wait_first_kernels``); loading every kernel before the first frame
cost 0.37 s of a 1.05 s warm start (measured 22 Dec, ``bench.app.pty_run`` medians).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

_warm: tuple[threading.Event, list] | None = None
_warm_lock = threading.Lock()
_prefetch: "Prefetch | None" = None
_ui_ready = threading.Event()
#: Set once the kernels a level's first tick needs are loaded (or the warm-up ended), when
#: ``start_warmup`` was given a level (``_first_level``).
_first_ready = threading.Event()
_first_level = False
#: The rest of the kernels wait at most this long for the UI's first frame.
UI_READY_WAIT = 3.0


def _hide_coverage_from_numba() -> bool:
    """numba imports ``coverage`` whenever it is installed (to extend a coverage run to jitted
    code): measured here, that made ``import numba`` 40-60 ms slower (more under load) in the
    project's test environment, for nothing unless a coverage run is active.  When none is
    (coverage not imported, no COVERAGE_* variable) and numba is not imported yet, hide it until
    numba has been imported (the caller restores it: ``_show_coverage``)."""
    import os
    import sys

    if "coverage" in sys.modules or "numba" in sys.modules or any(
            k.startswith("COVERAGE_") for k in os.environ):
        return False
    sys.modules["coverage"] = None  # `import coverage` raises ImportError meanwhile
    return True


def _show_coverage() -> None:
    import sys

    if "coverage" in sys.modules and sys.modules["coverage"] is None:
        del sys.modules["coverage"]


def start_warmup(job: "Job | None" = None) -> tuple[threading.Event, list]:
    """Start importing numba and loading/compiling the kernels in a thread (once).

    ``cli/play.py`` calls this before it even imports Textual, so the JIT work overlaps the
    UI's start-up instead of following it.  With ``job`` (a generated cave: ``world`` None) the
    thread first prepares that job's world (``claim_prefetch(job)`` hands it over), then waits for
    ``ui_ready()`` before compiling the remaining kernels.
    """
    global _warm, _prefetch, _first_level
    with _warm_lock:
        if _warm is None:
            done, errors = threading.Event(), []
            pf = Prefetch(job) if job is not None and job.world is None else None
            _prefetch = pf
            level = job.world if job is not None and job.world is not None else None
            level_rules = job.rules if job is not None else None
            _first_level = level is not None
            hidden = _hide_coverage_from_numba()

            def run() -> None:
                try:
                    if hidden:
                        try:
                            import numba  # noqa: F401
                        finally:
                            _show_coverage()
                    if pf is not None:
                        pf.run()
                        _ui_ready.wait(UI_READY_WAIT)
                    elif level is not None:
                        _first_kernels(level, level_rules)
                        _first_ready.set()
                        _ui_ready.wait(UI_READY_WAIT)
                    from inprofundis_tui.simulation.engine import compile_kernels

                    compile_kernels()
                except BaseException as e:  # re-raised by wait_warmup in the loading screen
                    errors.append(e)
                finally:
                    _first_ready.set()
                    done.set()

            threading.Thread(target=run, name="jit-warmup", daemon=True).start()
            _warm = (done, errors)
        return _warm


def wait_warmup() -> None:
    done, errors = start_warmup()
    done.wait()
    if errors:
        raise errors[0]


def _first_kernels(world, rules: str | None = None) -> None:
    """Load (numba: from the cache, or compile) what one tick of ``world`` under ``rules``
    (None: the default ruleset) runs, on a copy."""
    from inprofundis_tui.simulation.engine import DEFAULT_RULES, Simulator

    Simulator(world.copy(), rules=rules or DEFAULT_RULES).step(1)


def wait_first_kernels() -> None:
    """Wait for the kernels a level's first tick needs (``start_warmup`` given that level),
    else for every kernel (``wait_warmup``)."""
    done, errors = start_warmup()
    if not _first_level:
        wait_warmup()
        return
    _first_ready.wait()
    if errors:
        raise errors[0]


def ui_ready() -> None:
    """The UI's first frame is up: the warm-up thread may load the remaining kernels now."""
    _ui_ready.set()


class Prefetch:
    """The first job's world, generated in the warm-up thread from the process's start.

    ``latest`` is the last progress report (stage, fraction, text) for a loading screen to
    show; ``done`` is set when ``world`` (or ``error``) is there.
    """

    def __init__(self, job: "Job") -> None:
        self.job = job
        self.done = threading.Event()
        self.world = None
        self.error: BaseException | None = None
        self.latest = ("kernels", None, "Preparing the simulation kernels...")

    def report(self, stage, fraction, text) -> None:
        self.latest = (stage, fraction, text)  # one tuple store: atomic under the GIL

    def run(self) -> None:
        try:
            self.world = _generate(self.job, self.report, compiles=True)
        except Exception as e:  # handed to whoever takes the world
            self.error = e
        finally:
            self.done.set()

    def take(self, report=None, poll: float = 0.1):
        """Wait for the world (relaying progress to ``report``) and return it, or raise."""
        shown = None
        while not self.done.wait(poll):
            if report is not None and self.latest != shown:
                shown = self.latest
                report(*shown)
        if self.error is not None:
            raise self.error
        return self.world


def claim_prefetch(job: "Job") -> Prefetch | None:
    """The prefetch preparing exactly ``job``'s world, if ``start_warmup`` was given it; once
    only (a later game on the same seed must not get the world the first one played on)."""
    global _prefetch
    with _warm_lock:
        pf = _prefetch
        if pf is None or job.world is not None:
            return None
        if (pf.job.seed, tuple(pf.job.size)) != (job.seed, tuple(job.size)):
            return None
        _prefetch = None
        return pf


@dataclass
class Job:
    world: object = None  # an already-loaded World
    title: str = ""
    seed: int = 0
    size: tuple[int, int] = (160, 60)
    prefetch: object = None  # a claimed Prefetch making this job's world
    #: The ruleset the world will run (None: the default), so a level's warm-up loads the
    #: kernels of the rules it is played under (the pipeline compiles one set per ruleset).
    rules: str | None = None


def generate_cave(seed: int, width: int, height: int, progress=None):
    """A pre-settled generated cave (``generation.settle.make_cave``)."""
    from inprofundis_tui.generation.settle import make_cave

    return make_cave(seed, width, height, depth=1, settle=True, progress=progress)


def _fmt_eta(eta) -> str:
    if eta is None:
        return ""
    try:
        return f", about {max(0.0, float(eta)):.0f} s left"
    except (TypeError, ValueError):
        return ""


def prepare(job: Job, report):
    """Compile kernels, then load or generate; ``report(stage, fraction|None, text)``."""
    if job.prefetch is not None:  # started with the process: wait for it
        return job.prefetch.take(report), job.title or f"cave {job.seed}"
    report("kernels", None, "Preparing the simulation kernels (compiled on the first start, then cached)...")
    if job.world is not None:
        wait_first_kernels()  # the rest load after the first frame (start_warmup)
        return job.world, job.title
    wait_warmup()
    return _generate(job, report), job.title or f"cave {job.seed}"


def _generate(job: Job, report, compiles: bool = False):
    """``job``'s generated cave, with progress reports (kernels load on their first call:
    ``compiles`` says the kernels may not be ready yet, so the text warns of the wait)."""
    w, h = job.size
    first = " (the first start compiles the kernels: a minute or two, then cached)" if compiles \
        else ""
    report("generate", None, f"Generating a {w}x{h} cave from seed {job.seed}{first}...")

    def on_progress(p) -> None:  # generation.progress.Progress
        phase = str(getattr(p, "phase", "settling"))
        ticks = getattr(p, "ticks", 0)
        changed = getattr(p, "changed", -1)
        elapsed = float(getattr(p, "elapsed", 0.0) or 0.0)
        eta = getattr(p, "eta", None)
        frac = getattr(p, "fraction", None)
        if frac is None and eta is not None:
            try:
                frac = elapsed / max(1e-9, elapsed + float(eta))
            except (TypeError, ValueError):
                frac = None
        if phase.startswith("generate"):
            text = f"Generating a {w}x{h} cave from seed {job.seed}: {phase.partition(': ')[2] or phase}"
        elif phase == "place water":
            text = "Placing the water where it comes to rest..."
        else:
            moving = f", {changed} cells still moving" if changed >= 0 else ""
            text = f"Settling the water: tick {ticks}{moving}{_fmt_eta(eta)}"
        report(phase, frac, text)

    return generate_cave(job.seed, w, h, progress=on_progress)
