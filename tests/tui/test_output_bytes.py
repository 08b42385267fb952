"""Bytes to the terminal: minimal SGR transitions, exact dirty spans, deferred far rows.

Deterministic: a fixed scripted scene (``bench.app.wet_cave_world``: a fifth of the open cells
holding water, raining down across the whole view) stepped one tick per frame by the test,
bytes counted per frame (no wall clock).  Every stream is replayed on a small terminal
emulator (``vt.py``) and compared cell by cell with what Textual's own full redraw shows.
"""

from __future__ import annotations

import asyncio
import random
import statistics

import numpy as np
import pytest
from rich.console import Console
from rich.style import Style

from inprofundis_tui.bench.app import PTY_SIZE, scripted_output, wet_cave_world
from inprofundis_tui.tui.mapview import FAR_EVERY, far_rows_due, row_spans
from inprofundis_tui.tui.sgr import RESET, SgrFilter, parse_sgr, transition

from .vt import Term

FRAMES = 40
#: 150 KiB/s at 30 frames per second (the issue's goal at 120x40, 256 colours).
BUDGET_PER_FRAME = 150 * 1024 / 30


# ---------------------------------------------------------------- the SGR filter
def _render(segments, color_system="256") -> str:
    console = Console(color_system=color_system, force_terminal=True, width=200)
    return "".join(st.render(t, color_system=console._color_system) if st else t
                   for t, st in segments)


STYLES = [None, Style(color="#6fb8ff", bgcolor="#0c0d14"), Style(color="#3f7fff", bgcolor="#0c0d14"),
          Style(color="#8a7f74", bgcolor="#3a332d"), Style(bgcolor="#0c0d14"),
          Style(color="#ffd700", bgcolor="#000000", bold=True, reverse=True),
          Style(color="#ffffff", bold=True), Style(underline=True, color="red"),
          Style(dim=True, italic=True), Style(strike=True, bgcolor="blue")]


@pytest.mark.parametrize("system", ["256", "truecolor", "standard"])
def test_filter_draws_every_cell_as_rich_asked(system):
    rnd = random.Random(5)
    for trial in range(30):
        segs, x = [], 0
        parts = []
        for _ in range(rnd.randint(1, 60)):
            if rnd.random() < 0.1:
                parts.append(f"\x1b[{rnd.randint(1, 20)};{rnd.randint(1, 70)}H")
                continue
            text = rnd.choice([" ", "  ", "▁▂", "▓▓▓", "a", " x "])
            parts.append(_render([(text, rnd.choice(STYLES))], system))
        raw = "".join(parts)
        f = SgrFilter()
        got = "".join(f.feed(raw[i:i + 37]) for i in range(0, len(raw), 37))  # split writes
        assert Term(80, 24).feed(got).cells() == Term(80, 24).feed(raw).cells(), trial
        assert len(got) <= len(raw)


def test_filter_leaves_the_terminal_as_asked_and_passes_unknown_codes():
    f = SgrFilter()
    out = f.feed("\x1b[38;5;69;48;5;16m▁\x1b[0m\x1b[38;5;75;48;5;16m▂\x1b[0m")
    assert out == "\x1b[38;5;69;48;5;16m▁\x1b[38;5;75m▂\x1b[0m"  # fg only; reset at the end
    assert f.cur == RESET
    # erase uses the background: the style is brought up to date before it
    assert f.feed("\x1b[48;5;16m\x1b[2J") == "\x1b[48;5;16m\x1b[2J"
    assert f.feed("\x1b[0m") == "\x1b[0m"  # the end of a write: the style as asked
    # an SGR it does not parse goes through verbatim; then the next change is a full reset
    out = f.feed("\x1b[4:3m~\x1b[0m\x1b[1mx\x1b[0m")
    assert "\x1b[4:3m" in out and out.index("\x1b[4:3m") < out.index("~")
    assert "\x1b[0m" in out[out.index("~"):]


def test_transition_is_never_longer_than_a_full_restatement():
    a = parse_sgr("1;7;38;5;220;48;5;16", RESET)
    b = parse_sgr("38;5;75;48;5;16", RESET)
    t = transition(a, b)
    assert len(t) <= len("\x1b[0;38;5;75;48;5;16m")
    assert parse_sgr(t[2:-1], a) == b
    assert transition(b, b) == ""


def test_row_spans_merge_small_gaps_only():
    row = np.zeros(90, bool)
    row[[3, 5, 30, 31, 60]] = True
    assert row_spans(row, gap=8) == [(3, 6), (30, 32), (60, 61)]
    assert row_spans(row, gap=30) == [(3, 61)]
    assert row_spans(np.zeros(5, bool)) == []


def test_far_rows_each_get_their_turn():
    rows = np.arange(40)
    seen = np.zeros(40, bool)
    for frame in range(FAR_EVERY):
        seen |= far_rows_due(rows, cursor_row=20, frame=frame)
    assert seen.all()
    assert far_rows_due(rows, 20, 0)[12:29].all()  # near the cursor: every frame


# ---------------------------------------------------------------- the whole pipeline
@pytest.fixture(scope="module")
def scene():
    """The scripted wet scene's output, the map's staleness per frame, and a final redraw."""
    stale = []

    def on_frame(screen):
        m = screen.map
        now = m.compose_codes()
        prev = stale[-1][0] if stale else None
        stale.append((now, m._codes.copy(), prev))

    world = wet_cave_world()
    first, out = asyncio.run(scripted_output(world, FRAMES, on_frame=on_frame))
    return first, out, stale


def test_byte_budget_per_frame(scene):
    _, out, _ = scene
    sizes = [len(o.encode()) for o in out]
    assert sum(1 for s in sizes if s > 0) >= FRAMES - 2  # the water really moves all along
    assert statistics.mean(sizes) <= BUDGET_PER_FRAME, sizes


def test_far_rows_are_at_most_one_frame_stale(scene):
    _, _, stale = scene
    assert FAR_EVERY == 2
    deferred_somewhere = False
    for now, drawn, prev in stale:
        for r in range(now.shape[0]):
            if (drawn[r] == now[r]).all():
                continue
            deferred_somewhere = True
            assert prev is not None and (drawn[r] == prev[r]).all(), r  # last frame's picture
    assert deferred_somewhere  # the scene exercises the deferral


def test_final_frame_after_the_sim_stops_equals_a_full_redraw():
    from rich.console import Console as C
    from textual._compositor import ChopsUpdate

    from inprofundis_tui.tui.app import InProfundisApp
    from inprofundis_tui.tui.options import Options
    from inprofundis_tui.tui.spans import SpanUpdate

    async def run():
        app = InProfundisApp(Options(world=wet_cave_world(), start="play", title="bench",
                                     deterministic=True))
        console = C(color_system="256", force_terminal=True, width=PTY_SIZE[0],
                    height=PTY_SIZE[1])
        f = SgrFilter()
        term = Term(*PTY_SIZE)

        def display(screen, r):
            if r is not None:
                if type(r) is ChopsUpdate:
                    r = SpanUpdate.of(r)
                term.feed(f.feed(r.render_segments(console)))

        async with app.run_test(size=PTY_SIZE) as pilot:
            from inprofundis_tui.bench.app import _first_frame

            await _first_frame(app, pilot)
            s = app.screen
            term.feed(f.feed(s._compositor.render_update(full=True).render_segments(console)))
            app._display = display
            for _ in range(15):
                s.runner.step_now(1)
                s.frame()
                await pilot.pause()
            stale_rows = s.map.rows_deferred
            s.frame()  # the sim stopped: one more timer frame, the far rows' turn
            await pilot.pause()
            app._display = lambda *a: None
            s.map.sync(full=True)  # the truth: every map row rebuilt from the world now
            await pilot.pause()
            full = Term(*PTY_SIZE).feed(
                SgrFilter().feed(s._compositor.render_update(full=True).render_segments(console)))
            await pilot.press("q")
        return term, full, stale_rows

    term, full, stale_rows = asyncio.run(run())
    assert stale_rows > 0  # the last running frame did leave far rows behind
    assert term.cells() == full.cells()
