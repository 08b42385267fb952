"""Getting a world ready for the map, off the UI thread, with progress to show.

``prepare(job, report)`` runs in a worker thread while the loading screen shows ``report``'s
messages: it first makes sure the numba kernels are compiled (the first start with an empty JIT
cache takes seconds -- this is why the loading screen exists), then loads or generates the
world.  Textual-free; the engine is imported here, lazily, so the first frame does not wait for
numba to import.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

_warm: tuple[threading.Event, list] | None = None
_warm_lock = threading.Lock()


def start_warmup() -> tuple[threading.Event, list]:
    """Start importing numba and loading/compiling the kernels in a thread (once).

    ``cli/play.py`` calls this before it even imports Textual, so the JIT work overlaps the
    UI's start-up instead of following it (warm start to the first frame <= 1 s).
    """
    global _warm
    with _warm_lock:
        if _warm is None:
            done, errors = threading.Event(), []

            def run() -> None:
                try:
                    from inprofundis_tui.simulation.engine import compile_kernels

                    compile_kernels()
                except BaseException as e:  # re-raised by wait_warmup in the loading screen
                    errors.append(e)
                finally:
                    done.set()

            threading.Thread(target=run, name="jit-warmup", daemon=True).start()
            _warm = (done, errors)
        return _warm


def wait_warmup() -> None:
    done, errors = start_warmup()
    done.wait()
    if errors:
        raise errors[0]


@dataclass
class Job:
    world: object = None  # an already-loaded World
    title: str = ""
    seed: int = 0
    size: tuple[int, int] = (160, 60)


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
    report("kernels", None, "Preparing the simulation kernels (compiled on the first start, then cached)...")
    wait_warmup()
    if job.world is not None:
        return job.world, job.title
    w, h = job.size
    report("generate", None, f"Generating a {w}x{h} cave from seed {job.seed}...")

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

    world = generate_cave(job.seed, w, h, progress=on_progress)
    return world, job.title or f"cave {job.seed}"
