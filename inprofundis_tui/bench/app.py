"""The app benchmark scene: frame cost, frame rate, bytes to the terminal, warm start.

``app_table(quick)`` returns records (dicts) for ``inprofundis bench``:

- ``app.frame_ms``: one frame of a 200x60 view of a flowing cave, headless: a tick, the map's
  strips (``CaveScreen.frame``), and the compositor's update rendered to terminal bytes in 256
  colours (``Screen._on_timer_update`` with the display hooked, through the app's
  ``SpanUpdate`` and ``SgrFilter``).  Median, p99, min-max; garbage
  collector pauses during the run are measured separately (``app.gc_pause_ms``).
- ``app.fps``: frames actually composed per second with ``--fps 60 --rate 60`` on the real event
  loop (headless).
- ``app.bytes_per_frame``: bytes per frame of a scripted wet cave (``wet_cave_world``, a fifth
  of the open cells wet) at 120x40 in 256 colours, one tick per frame: deterministic.
- ``app.pty_kib_s`` / ``app.pty_kib_s_wet``: bytes per second the real program writes to a real
  pty (``pty.fork``) at 120x40, ``TERM=xterm-256color``, while water flows across the view (the
  tank cascade below; the wet cave).
- ``app.idle_cpu_pct``: CPU share of the real program (every thread, ``/proc/PID/stat``) over
  5 s on a settled generated 4096x2048 cave, default frame and tick rates.
- ``app.warm_start_s``: from spawning ``inprofundis play LEVEL`` (JIT cache warm) to the first
  frame of the map on the pty.

The scene is built here, deterministically: a tank on a ledge whose wall is open, so water
cascades down steps and spreads over a bumpy floor for many hundreds of ticks.
"""

from __future__ import annotations

import asyncio
import gc
import os
import select
import signal
import statistics
import struct
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World

VIEW = (200, 60)
PTY_SIZE = (120, 40)
PANEL = 26  # side panel width (app.tcss #panel)


def bench_world(width: int = 200, height: int = 60, seed: int = 7) -> World:
    """A cave where water keeps flowing across the whole width for a long time."""
    w = World.empty(width, height, seed)
    m = w.mat
    m[0, :] = m[-1, :] = M.ROCK
    m[:, 0] = m[:, -1] = M.ROCK
    rng = np.random.Generator(np.random.PCG64(seed))
    # bumpy floor
    floor = (height - 4 - (rng.integers(0, 4, width // 4 + 1)).repeat(4)[:width])
    for x in range(width):
        m[floor[x]:, x] = M.ROCK
    # a staircase of ledges from the top-left tank towards the right
    steps = 5
    for i in range(steps):
        y = 14 + i * 7
        x0, x1 = 2 + i * (width // (steps + 2)), (i + 2) * (width // (steps + 2))
        if y < height - 8:
            m[y, x0:x1] = M.ROCK
            m[y - 1, x1 - 1] = M.ROCK  # a lip that holds a puddle before spilling
    # the tank: full water, top-left, over the first ledge
    w.water[2:13, 1 : width // 4] = M.CAPACITY
    w.water[m != M.AIR] = 0
    w.start = (2, 1)  # the view opens on the tank, where the water flows first
    w.exit = (width - 3, height - 9) if m[height - 9, width - 3] == M.AIR else None
    w.validate()
    return w


def wet_cave_world(width: int = 200, height: int = 60, seed: int = 3,
                   wet_share: float = 0.2) -> World:
    """A 4-5-rule random cave with ``wet_share`` of its open cells holding 1..8 water units:
    water rains down everywhere in the view for many ticks (the app's worst case for bytes)."""
    from inprofundis_tui.generation.cellular import RULE_45, smooth

    rng = np.random.Generator(np.random.PCG64(seed))
    open_ = smooth((rng.random((height, width)) >= 0.45).astype(np.uint8), RULE_45, 5) != 0
    w = World.empty(width, height, seed)
    w.mat[~open_] = M.ROCK
    fill = open_ & (rng.random((height, width)) < wet_share)
    w.water[fill] = rng.integers(1, M.CAPACITY + 1, size=int(fill.sum()), dtype=np.uint8)
    w.validate()
    return w



def compose_now(screen) -> None:
    """What the widgets' idle handlers and the screen's update timer do after a change, done
    synchronously (Textual posts messages for this, handled on the next turn): the compose
    part of a frame, timed by the app and game benches."""
    for node in screen.walk_children(with_self=False):
        if node._layout_required:
            node._check_refresh()
            screen._layout_required = True
        elif node._repaint_required:
            node._repaint_required = False
            screen._dirty_widgets.add(node)
    if screen._layout_required or screen._dirty_widgets:
        screen._on_timer_update()

async def scripted_output(world: World, frames: int, size=PTY_SIZE, far_every: int | None = None,
                          on_frame=None) -> tuple[str, list[str]]:
    """What the app writes for a scripted scene, deterministically: one tick then one frame
    (the frame timer's kind), ``frames`` times, on a headless app.  Returns the first full
    screen and each frame's output as written (``SpanUpdate`` + ``SgrFilter``, 256 colours).
    ``on_frame(screen)`` runs once before the first tick and after each frame (tests check the
    map's state there)."""
    from rich.console import Console
    from textual._compositor import ChopsUpdate

    from inprofundis_tui.tui.app import InProfundisApp
    from inprofundis_tui.tui.options import Options
    from inprofundis_tui.tui.sgr import SgrFilter
    from inprofundis_tui.tui.spans import SpanUpdate

    app = InProfundisApp(Options(world=world, start="play", title="bench", deterministic=True))
    console = Console(color_system="256", force_terminal=True, file=open(os.devnull, "w"),
                      width=size[0], height=size[1])
    filt = SgrFilter()
    out: list[str] = []

    def display(screen, renderable) -> None:
        if renderable is None:
            return
        if type(renderable) is ChopsUpdate:
            renderable = SpanUpdate.of(renderable)
        out.append(filt.feed(renderable.render_segments(console)))

    async with app.run_test(size=size) as pilot:
        await _first_frame(app, pilot)
        screen = app.screen
        if far_every is not None:
            screen.map.far_every = far_every
        first = filt.feed(screen._compositor.render_update(full=True).render_segments(console))
        app._display = display
        if on_frame is not None:
            on_frame(screen)  # the screen as first drawn
        for _ in range(frames):
            n = len(out)
            screen.runner.step_now(1)
            screen.frame()  # the frame timer's frame: may defer far rows
            await pilot.pause()
            if len(out) == n:  # nothing was written this frame
                out.append("")
            elif len(out) > n + 1:  # one frame, one write: join what Textual split
                out[n:] = ["".join(out[n:])]
            if on_frame is not None:
                on_frame(screen)
        app._display = lambda *a: None
        await pilot.press("q")
    return first, out


def _summary(name: str, unit: str, values, target: str, ok: bool | None, **extra) -> dict:
    v = sorted(values)
    rec = {
        "scene": "app",
        "name": name,
        "unit": unit,
        "n": len(v),
        "median": round(statistics.median(v), 4) if v else None,
        "p99": round(v[min(len(v) - 1, int(0.99 * len(v)))], 4) if v else None,
        "min": round(v[0], 4) if v else None,
        "max": round(v[-1], 4) if v else None,
        "target": target,
        "ok": ok,
    }
    rec.update(extra)
    return rec


# ---------------------------------------------------------------- headless frame cost

async def _first_frame(app, pilot, tries: int = 200) -> None:
    """Wait until the cave screen has drawn its first frame (at most ~4 s)."""
    for _ in range(tries):
        await pilot.pause()
        if type(app.screen).__name__ == "CaveScreen" and app.screen.map.frames:
            return
        await asyncio.sleep(0.02)

async def _frame_cost(frames: int) -> dict:
    from rich.console import Console

    from inprofundis_tui.tui.app import InProfundisApp
    from inprofundis_tui.tui.options import Options

    world = bench_world(*VIEW)
    opts = Options(world=world, start="play", title="bench", paused=True, fps=60, rate=60)
    app = InProfundisApp(opts)
    console = Console(color_system="256", force_terminal=True, file=open(os.devnull, "w"),
                      width=VIEW[0] + PANEL, height=VIEW[1] + 1)
    written = []
    from textual._compositor import ChopsUpdate

    from inprofundis_tui.tui.sgr import SgrFilter
    from inprofundis_tui.tui.spans import SpanUpdate

    sgr = SgrFilter()

    def display(screen, renderable) -> None:  # what the app's driver would write
        if renderable is not None:
            if type(renderable) is ChopsUpdate:
                renderable = SpanUpdate.of(renderable)
            written.append(len(sgr.feed(renderable.render_segments(console)).encode("utf-8")))

    size = (VIEW[0] + PANEL, VIEW[1] + 1)
    async with app.run_test(size=size) as pilot:
        await _first_frame(app, pilot)
        screen = app.screen
        assert screen.map.size == VIEW, f"map view is {screen.map.size}, wanted {VIEW}"
        runner = screen.runner
        app._display = display
        timer = screen._timer
        timer.pause()  # the bench drives the frames itself
        screen._update_timer.pause()
        pauses: list[float] = []
        gc_t = [0.0]

        by_gen = [0, 0, 0]

        def gc_cb(phase, info):
            if phase == "start":
                gc_t[0] = time.perf_counter()
            else:
                pauses.append((time.perf_counter() - gc_t[0]) * 1000)
                by_gen[info.get("generation", 0)] += 1

        gc.callbacks.append(gc_cb)
        tick_ms, strip_ms, compose_ms, frame_ms, changed = [], [], [], [], []
        try:
            for i in range(frames):
                t0 = time.perf_counter()
                runner.step_now(1)
                t1 = time.perf_counter()
                screen.frame()
                t2 = time.perf_counter()
                compose_now(screen)
                t3 = time.perf_counter()
                tick_ms.append((t1 - t0) * 1000)
                strip_ms.append((t2 - t1) * 1000)
                compose_ms.append((t3 - t2) * 1000)
                frame_ms.append((t3 - t0) * 1000)
                changed.append(runner.last_changed)
                if i % 20 == 0:
                    await asyncio.sleep(0)  # let the app breathe like a real loop would
        finally:
            gc.callbacks.remove(gc_cb)
        await pilot.press("q")
    flowing = sum(1 for c in changed if c > 0)
    med = statistics.median(frame_ms)
    p99 = sorted(frame_ms)[int(0.99 * len(frame_ms))]
    recs = [
        _summary("frame_ms", "ms", frame_ms, "median <= 5, p99 <= 25", med <= 5 and p99 <= 25,
                 view=f"{VIEW[0]}x{VIEW[1]}", ticks_flowing=flowing,
                 tick_median=round(statistics.median(tick_ms), 4),
                 strips_median=round(statistics.median(strip_ms), 4),
                 compose_median=round(statistics.median(compose_ms), 4),
                 bytes_per_frame_median=int(statistics.median(written)) if written else 0),
        _summary("gc_pause_ms", "ms", pauses or [0.0], "informative", None,
                 collections=len(pauses), by_generation=by_gen,
                 note="after gc.freeze() at start-up (CaveScreen._first_frame)"),
    ]
    return recs


# ---------------------------------------------------------------- headless frame rate
async def _frame_rate(seconds: float) -> dict:
    from inprofundis_tui.tui.app import InProfundisApp
    from inprofundis_tui.tui.options import Options

    world = bench_world(*VIEW)
    app = InProfundisApp(Options(world=world, start="play", title="bench", fps=60, rate=60))
    size = (VIEW[0] + PANEL, VIEW[1] + 1)
    async with app.run_test(size=size) as pilot:
        await _first_frame(app, pilot)
        m = app.screen.map
        f0, k0, t0 = m.frames, world.tick, time.perf_counter()
        # Frames over the span between the first and the last frame seen (each frame stamps its
        # own time): a fixed window would count N*60 +- 1 frames and read the counting boundary
        # as a missed frame.
        stamps = []  # (time, frame count) whenever the count moved
        last = m.frames
        while time.perf_counter() - t0 < seconds:
            await asyncio.sleep(0.001)
            if m.frames != last:
                last = m.frames
                stamps.append((m.last_sync, last))  # stamped by the frame itself
        f1, k1, t1 = m.frames, world.tick, time.perf_counter()
        await pilot.press("q")
    if len(stamps) > 1:
        fps = (stamps[-1][1] - stamps[0][1]) / (stamps[-1][0] - stamps[0][0])
    else:
        fps = 0.0
    tps = (k1 - k0) / (t1 - t0)
    # The frames' own event-loop jitter (a few ms at either end of a 3-6 s span) limits the
    # resolution to about 0.05 frames/s, so the rate is judged to one decimal.
    return _summary("fps", "frames/s", [fps], ">= 60 with --fps 60", round(fps, 1) >= 60.0,
                    ticks_per_s=round(tps, 1), asked_fps=60, asked_rate=60,
                    window_s=round(t1 - t0, 2), frames=f1 - f0)


# ---------------------------------------------------------------- real pty
def _spawn(argv, cols, rows, env):
    import pty

    pid, fd = pty.fork()
    if pid == 0:  # child
        try:
            os.execve(argv[0], argv, env)
        finally:
            os._exit(127)
    import fcntl
    import termios

    fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
    return pid, fd


def _read(fd, timeout):
    r, _, _ = select.select([fd], [], [], timeout)
    if not r:
        return b""
    try:
        return os.read(fd, 65536)
    except OSError:
        return None


def pty_run(level: Path | None, seconds: float, cols=PTY_SIZE[0], rows=PTY_SIZE[1], extra=(),
            command: str = "sandbox", marker=(b"tick", b"water"), env_extra=None,
            quit_keys: bytes = b"q"):
    """Run the real program on a pty; returns (start_s, bytes after first frame, secs, rc).

    The first frame is the first time every ``marker`` has been written (the sandbox's status
    bar by default)."""
    env = {k: v for k, v in os.environ.items() if k not in ("NO_COLOR", "COLORTERM", "TMUX")}
    env.update(TERM="xterm-256color", COLUMNS=str(cols), LINES=str(rows), **(env_extra or {}))
    argv = [sys.executable, "-m", "inprofundis_tui", command,
            *([str(level)] if level is not None else []), *extra]
    t0 = time.perf_counter()
    pid, fd = _spawn(argv, cols, rows, env)
    buf = b""
    first = None
    counted = 0
    deadline = t0 + 30
    try:
        while time.perf_counter() < deadline:
            chunk = _read(fd, 0.05)
            if chunk is None:
                break
            if first is None:
                buf += chunk
                if all(m in buf for m in marker):  # the status bar: the screen is drawn
                    first = time.perf_counter()
                    deadline = first + seconds
            else:
                counted += len(chunk)
        measured = time.perf_counter() - (first or t0)
        os.write(fd, quit_keys)
        end = time.perf_counter() + 5
        while time.perf_counter() < end:
            if _read(fd, 0.05) is None:
                break
        _, status = os.waitpid(pid, 0)
        rc = os.waitstatus_to_exitcode(status)
    except BaseException:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        raise
    finally:
        os.close(fd)
    start = (first - t0) if first else None
    return start, counted, measured, rc


def _proc_cpu_s(pid: int) -> float:
    """User + system CPU seconds of process ``pid`` so far, every thread (/proc/PID/stat)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def pty_idle_cpu(level: Path, seconds: float = 5.0, settle_s: float = 2.0,
                 cols=PTY_SIZE[0], rows=PTY_SIZE[1]) -> tuple[float | None, int]:
    """CPU share (% of one core) of the real program showing ``level`` on a pty at its default
    frame and tick rates, over ``seconds`` after ``settle_s`` from its first frame; and its exit
    status.  None when no frame came within 120 s."""
    env = {k: v for k, v in os.environ.items() if k not in ("NO_COLOR", "COLORTERM", "TMUX",
                                                           "SSH_CONNECTION")}
    env.update(TERM="xterm-256color", COLUMNS=str(cols), LINES=str(rows))
    argv = [sys.executable, "-m", "inprofundis_tui", "sandbox", str(level)]
    pid, fd = _spawn(argv, cols, rows, env)
    buf, pct = b"", None
    try:
        deadline = time.perf_counter() + 120
        while time.perf_counter() < deadline:
            chunk = _read(fd, 0.05)
            if chunk is None:
                break
            buf = (buf + chunk)[-4096:]
            if b"tick" in buf and b"water" in buf:
                break
        else:
            chunk = None
        if chunk is not None:
            def drain(until):
                while time.perf_counter() < until:
                    _read(fd, 0.05)

            drain(time.perf_counter() + settle_s)
            c0, t0 = _proc_cpu_s(pid), time.perf_counter()
            drain(t0 + seconds)
            pct = 100 * (_proc_cpu_s(pid) - c0) / (time.perf_counter() - t0)
        os.write(fd, b"q")
        end = time.perf_counter() + 10
        while time.perf_counter() < end:
            if _read(fd, 0.05) is None:
                break
        done, status = os.waitpid(pid, os.WNOHANG)
        if not done:  # did not quit on q: never hang the bench
            os.kill(pid, signal.SIGKILL)
            _, status = os.waitpid(pid, 0)
        rc = os.waitstatus_to_exitcode(status)
    except BaseException:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        raise
    finally:
        os.close(fd)
    return pct, rc


IDLE_SIZE = (4096, 2048)


def _idle_record(tmp: Path) -> dict:
    """``app.idle_cpu_pct``: the app at rest on a settled generated 4096x2048 cave."""
    from inprofundis_tui.core.levelfile import write_level
    from inprofundis_tui.generation.settle import make_cave

    level = tmp / "idle.txt"
    write_level(make_cave(1, *IDLE_SIZE, depth=1, settle=True), level)
    pct, rc = pty_idle_cpu(level)
    return _summary("idle_cpu_pct", "% of a core", [pct if pct is not None else float("inf")],
                    "<= 5 at rest, 4096x2048", pct is not None and pct <= 5 and rc == 0,
                    world=f"{IDLE_SIZE[0]}x{IDLE_SIZE[1]}", seconds=5.0, exit_status=rc,
                    note="default fps and rate, after 2 s on screen; every thread of the process")


def _bytes_record(frames: int) -> dict:
    """``app.bytes_per_frame``: the scripted wet scene (deterministic), bytes per frame."""
    _, out = asyncio.run(scripted_output(wet_cave_world(), frames))
    sizes = [len(o.encode()) for o in out]
    per_s = statistics.mean(sizes) * 30 / 1024
    return _summary("bytes_per_frame", "B", sizes, "mean <= 5120 (150 KiB/s at 30/s)",
                    statistics.mean(sizes) <= 5120, mean=round(statistics.mean(sizes)),
                    kib_s_at_30fps=round(per_s, 1), world="wet_cave_world 200x60, view 94x39",
                    note="one tick per frame, deterministic")


def _pty_records(quick: bool) -> list[dict]:
    from inprofundis_tui.core.levelfile import write_level
    from inprofundis_tui.simulation.engine import compile_kernels

    compile_kernels()  # warm the JIT cache: the start measured is a warm start
    recs = []
    with tempfile.TemporaryDirectory() as tmp:
        level = Path(tmp) / "bench.txt"
        write_level(bench_world(*VIEW), level)
        seconds = 3.0 if quick else 8.0
        start, nbytes, secs, rc = pty_run(level, seconds, extra=("--fps", "30", "--rate", "30"))
        kib_s = nbytes / 1024 / max(secs, 1e-9)
        recs.append(_summary("pty_kib_s", "KiB/s", [kib_s], "<= 150 at 120x40, 256 colours",
                             kib_s <= 150 and rc == 0, seconds=round(secs, 2), bytes=nbytes,
                             fps=30, rate=30, exit_status=rc, world="tank cascade"))
        wet = Path(tmp) / "wet.txt"
        write_level(wet_cave_world(), wet)
        # 3 s: the wet cave's first 90 ticks, while it rains (from ~2700 cells changing a tick
        # down to ~300; by 240 ticks it is ~40, a puddle's ripple)
        _, nbytes, secs, rc = pty_run(wet, 3.0, extra=("--fps", "30", "--rate", "30"))
        kib_s = nbytes / 1024 / max(secs, 1e-9)
        recs.append(_summary("pty_kib_s_wet", "KiB/s", [kib_s], "<= 150 at 120x40, 256 colours",
                             kib_s <= 150 and rc == 0, seconds=round(secs, 2), bytes=nbytes,
                             fps=30, rate=30, exit_status=rc,
                             world="wet_cave_world: a fifth of the open cells wet"))
        starts = [start] if start is not None else []
        for _ in range(1 if quick else 4):
            s, _, _, rc2 = pty_run(level, 0.2)
            if s is not None:
                starts.append(s)
        recs.append(_summary("warm_start_s", "s", starts or [float("inf")], "<= 1",
                             bool(starts) and statistics.median(starts) <= 1.0))
        recs.append(_idle_record(Path(tmp)))
    return recs


def app_table(quick: bool = False) -> list[dict]:
    """Every app benchmark record (see module doc).  ``quick``: fewer frames, shorter runs."""
    recs = asyncio.run(_frame_cost(300 if quick else 1500))
    recs.append(asyncio.run(_frame_rate(3.0 if quick else 6.0)))
    recs.append(_bytes_record(60 if quick else 150))
    recs += _pty_records(quick)
    return recs


_COMMON = ("scene", "name", "unit", "n", "median", "p99", "min", "max", "target", "ok")


def format_app(records: list[dict]) -> str:
    """A Markdown table of the records: the common columns, then each record's extras."""

    def cell(v) -> str:
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    head = ["measure", "unit", "n", "median", "p99", "min-max", "target", "ok", "details"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in records:
        extra = ", ".join(f"{k}={cell(v)}" for k, v in r.items() if k not in _COMMON)
        ok = {True: "yes", False: "NO", None: "-"}[r.get("ok")]
        lines.append("| " + " | ".join([
            f"app.{r['name']}", r["unit"], cell(r["n"]), cell(r["median"]), cell(r["p99"]),
            f"{cell(r['min'])}-{cell(r['max'])}", r["target"], ok, extra,
        ]) + " |")
    return "\n".join(lines)


if __name__ == "__main__":  # python -m inprofundis_tui.bench.app [--quick] [--json]
    import json

    recs = app_table(quick="--quick" in sys.argv)
    if "--json" in sys.argv:
        for r in recs:
            print(json.dumps(r))
    else:
        print(format_app(recs))
