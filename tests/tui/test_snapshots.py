"""Snapshot tests (pytest-textual-snapshot; SVGs under __snapshots__/).

Deterministic by construction: fixed terminal sizes, the simulation paused and stepped only by
the keys pressed here, no clock thread, no wall-clock numbers on screen (deterministic mode
hides ticks/s and frames/s), no cursor blink.  Regenerate with ``--snapshot-update`` and look
at the SVGs before committing them.
"""

import pytest

from .helpers import DATA_LEVELS, cave_app, demo_levels, title_app, wait_cave

POND = DATA_LEVELS / "pond.txt"


async def _cave(pilot):
    await wait_cave(pilot)


def test_title_screen(snap_compare):
    assert snap_compare(title_app(), terminal_size=(80, 24))


@pytest.mark.parametrize("level", demo_levels(), ids=lambda p: p.stem)
def test_demo_level(snap_compare, level):
    """Each demo level in levels/ after five ticks, at 80x24."""
    assert snap_compare(cave_app(level), press=["full_stop"] * 5, terminal_size=(80, 24),
                        run_before=_cave)


def test_help_screen(snap_compare):
    assert snap_compare(cave_app(POND), press=["question_mark"], terminal_size=(80, 24),
                        run_before=_cave)


def test_look_mode(snap_compare):
    assert snap_compare(cave_app(POND), press=["j", "l", "l", "l", "l", "semicolon"],
                        terminal_size=(80, 24), run_before=_cave)


def test_paint_tools(snap_compare):
    """Brush 3 painting rock, then water chosen, then pouring with the brush shown."""
    keys = ["l"] * 8 + ["j", "j", "j", "right_square_bracket", "right_square_bracket", "enter",
                        "k", "k", "l", "l", "l", "l", "4", "enter", "full_stop", "full_stop"]
    assert snap_compare(cave_app(POND), press=keys, terminal_size=(80, 24), run_before=_cave)


def test_pour_mode(snap_compare):
    keys = ["l"] * 12 + ["w", "full_stop", "full_stop", "full_stop", "full_stop"]
    assert snap_compare(cave_app(POND), press=keys, terminal_size=(80, 24), run_before=_cave)


def test_large_terminal(snap_compare):
    assert snap_compare(cave_app(POND), press=["full_stop"] * 3, terminal_size=(160, 50),
                        run_before=_cave)


def test_narrow_terminal_panel_collapsed(snap_compare):
    assert snap_compare(cave_app(POND), press=["full_stop"], terminal_size=(60, 20),
                        run_before=_cave)


def test_terminal_too_small(snap_compare):
    assert snap_compare(cave_app(POND), terminal_size=(36, 10), run_before=_cave)


def test_ascii_glyphs(snap_compare):
    assert snap_compare(cave_app(POND, glyphs="ascii"), press=["full_stop"] * 3,
                        terminal_size=(80, 24), run_before=_cave)


def test_no_color(snap_compare, monkeypatch):
    monkeypatch.setenv("NO_COLOR", "1")
    app = cave_app(POND)  # NO_COLOR is read when the app is built
    assert snap_compare(app, press=["full_stop"] * 3, terminal_size=(80, 24), run_before=_cave)


def test_save_dialog(snap_compare, tmp_path):
    app = cave_app(POND)  # the default path is relative: ./pond-t0.txt
    assert snap_compare(app, press=["s"], terminal_size=(80, 24), run_before=_cave)


# ---------------------------------------------------------------- every material and fluid
# A level holding every cell material and fluid (partial levels and mixtures from '; cell'
# lines), at tick 0: what is drawn depends only on the palette, never on how the kernels move
# things.  NO_COLOR snapshots show that each one is told apart by its glyph alone.
EVERY = DATA_LEVELS / "every_material.txt"


def test_every_material_unicode(snap_compare):
    assert snap_compare(cave_app(EVERY), terminal_size=(80, 24), run_before=_cave)


def test_every_material_ascii(snap_compare):
    assert snap_compare(cave_app(EVERY, glyphs="ascii"), terminal_size=(80, 24),
                        run_before=_cave)


def test_every_material_no_color(snap_compare, monkeypatch):
    monkeypatch.setenv("NO_COLOR", "1")
    assert snap_compare(cave_app(EVERY), terminal_size=(80, 24), run_before=_cave)


def test_every_material_no_color_ascii(snap_compare, monkeypatch):
    monkeypatch.setenv("NO_COLOR", "1")
    assert snap_compare(cave_app(EVERY, glyphs="ascii"), terminal_size=(80, 24),
                        run_before=_cave)


def test_every_material_look_and_ledger(snap_compare):
    """Look mode on a mixture cell (water 4, oil 2, gas 3), the whole fluid ledger and legend."""
    async def look(pilot):
        cave = await wait_cave(pilot)
        cave.map.set_cursor(8, 5)

    assert snap_compare(cave_app(EVERY), press=["semicolon"], terminal_size=(100, 50),
                        run_before=look)
