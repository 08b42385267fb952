"""Level files (SPEC section 3): the reader, the writer, the exact round trip, and every bad
input -- through ``read_level`` and through ``inprofundis sim`` (exit 2, one ``error:`` line,
nothing written)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inprofundis_tui.core import levelfile as LF
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import (
    MAX_HEIGHT,
    MAX_WIDTH,
    LevelError,
    format_level,
    parse_level,
    read_level,
    write_level,
)
from inprofundis_tui.core.world import World

# PATH:LINE:COL: message (LINE and COL where they apply).
ERROR_FORM = re.compile(r"^(?P<path>.+?)(:(?P<line>\d+)(:(?P<col>\d+))?)?: (?P<msg>.+)$")


def same_world(a: World, b: World) -> bool:
    """Everything a level file holds: cells, markers, seed (flags are not part of the format)."""
    return (
        np.array_equal(a.mat, b.mat)
        and np.array_equal(a.water, b.water)
        and a.start == b.start
        and a.exit == b.exit
        and a.seed == b.seed
    )


def level_error(text_or_bytes, tmp_path: Path, name: str = "bad.txt") -> LevelError:
    p = tmp_path / name
    if isinstance(text_or_bytes, bytes):
        p.write_bytes(text_or_bytes)
    else:
        p.write_text(text_or_bytes, encoding="utf-8")
    with pytest.raises(LevelError) as info:
        read_level(p)
    return info.value


# ------------------------------------------------------------------ the legend
def test_every_legend_character():
    w = parse_level("#% .12345678~@>\n")
    assert w.width == 15 and w.height == 1
    assert list(w.mat[0]) == [M.ROCK, M.DIRT] + [M.AIR] * 13
    assert list(w.water[0]) == [0, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 8, 0, 0]
    assert w.start == (13, 0) and w.exit == (14, 0)
    assert not w.flags.any()
    assert M.MATERIALS["solid"][M.DIRT] and M.MATERIALS["diggable"][M.DIRT]


def test_space_and_dot_are_both_air():
    a = parse_level("#  #\n#..#\n")
    b = parse_level("#..#\n#  #\n")
    assert np.array_equal(a.mat, b.mat) and np.array_equal(a.water, b.water)
    assert (a.mat[:, 1:3] == M.AIR).all() and not a.water.any()


def test_tilde_is_eight_units_and_written_as_tilde():
    a, b = parse_level("~\n"), parse_level("8\n")
    assert a.water[0, 0] == b.water[0, 0] == M.CAPACITY == 8
    assert format_level(b) == "~\n"


def test_short_rows_are_padded_with_air():
    w = parse_level("#\n###\n\n##\n")
    assert (w.width, w.height) == (3, 4)
    assert w.mat.tolist() == [[1, 0, 0], [1, 1, 1], [0, 0, 0], [1, 1, 0]]
    assert not w.water.any()


def test_crlf_and_missing_final_newline_read_the_same():
    a = parse_level("#1#\r\n#~#\r\n")
    b = parse_level("#1#\n#~#")
    assert same_world(a, b) and (a.width, a.height) == (3, 2)


def test_a_trailing_blank_line_is_a_row_of_air_and_round_trips():
    w = parse_level("###\n\n")
    assert w.height == 2 and (w.mat[1] == M.AIR).all()
    assert same_world(parse_level(format_level(w)), w)


# ------------------------------------------------------------------ metadata
def test_metadata_lines_at_the_top():
    text = "; a comment\n; seed 42\n; start 1 0\n;exit 2 1\n;\n#3~#\n#~5#\n"
    w = parse_level(text)
    assert (w.width, w.height) == (4, 2)
    assert w.seed == 42 and w.start == (1, 0) and w.exit == (2, 1)
    assert w.water[0, 1] == 3 and w.water[1, 2] == 5  # markers on wet cells keep their water


def test_comment_lines_never_change_a_plain_grid():
    plain = "#@ >#\n#~~1#\n"
    assert same_world(parse_level("; just a note\n;\n" + plain), parse_level(plain))


def test_markers_on_wet_cells_are_written_as_metadata():
    w = parse_level("; start 1 0\n; exit 2 0\n#12#\n")
    text = format_level(w)
    assert "; start 1 0" in text and "; exit 2 0" in text
    assert text.endswith("#12#\n")
    assert same_world(parse_level(text), w)


def test_seed_is_written_only_when_nonzero():
    w = parse_level("##\n")
    assert not format_level(w).startswith(";")
    w.seed = 7
    assert format_level(w).startswith("; seed 7\n")
    assert parse_level(format_level(w)).seed == 7


@pytest.mark.parametrize(
    "text, line, col, what",
    [
        ("##\n; seed 3\n", 2, 1, "unknown character ';'"),  # ';' only counts at the very top
        ("; start 1\n#\n", 1, 1, "start"),
        ("; exit a b\n#\n", 1, 1, "exit"),
        ("; seed -4\n#\n", 1, 1, "seed"),
        ("; start 0 0\n; start 0 0\n \n", 2, 1, "twice"),
        ("; start 0 0\n@\n", 2, 1, "second player start"),
        ("@ @\n", 1, 3, "second player start"),
        ("> \n >\n", 2, 2, "second exit"),
    ],
)
def test_bad_metadata_and_markers(text, line, col, what):
    with pytest.raises(LevelError) as info:
        parse_level(text, "m.txt")
    e = info.value
    assert (e.line, e.col) == (line, col), str(e)
    assert what in e.message
    assert str(e).startswith(f"m.txt:{line}:{col}: ")


@pytest.mark.parametrize("text", ["; start 5 0\n##\n", "; exit 0 3\n##\n", "; start 0 0\n#.\n"])
def test_metadata_markers_outside_the_grid_or_in_rock(text):
    with pytest.raises(LevelError, match="outside the grid|inside a solid cell"):
        parse_level(text, "m.txt")


# ------------------------------------------------------------------ round trip
def test_shipped_levels_round_trip_exactly(level_paths, tmp_path):
    for p in level_paths:
        w = read_level(p)
        text = format_level(w)
        again = parse_level(text, "again")
        assert same_world(again, w), p.name
        assert format_level(again) == text, p.name  # the writer's text is a fixed point
        out = tmp_path / p.name
        write_level(w, out)
        assert out.read_text(encoding="utf-8") == text
        assert same_world(read_level(out), w), p.name


@st.composite
def worlds(draw, max_w=16, max_h=12):
    """Random worlds a level file can hold: air/rock/dirt, water 0..8 in open cells, optional
    markers on open cells (wet or dry, possibly the same cell), any seed."""
    w = draw(st.integers(1, max_w))
    h = draw(st.integers(1, max_h))
    cells = draw(st.lists(st.integers(0, 10), min_size=w * h, max_size=w * h))
    codes = np.array(cells, np.int64).reshape(h, w)
    world = World.empty(w, h, seed=draw(st.one_of(st.just(0), st.integers(0, 2**64))))
    world.mat[:] = np.where(codes == 9, M.ROCK, np.where(codes == 10, M.DIRT, M.AIR))
    world.water[:] = np.where(codes <= 8, codes, 0)
    open_cells = list(zip(*np.nonzero(world.mat == M.AIR)))
    if open_cells:
        pick = st.sampled_from(open_cells).map(lambda yx: (int(yx[1]), int(yx[0])))
        world.start = draw(st.one_of(st.none(), pick))
        world.exit = draw(st.one_of(st.none(), pick))
    return world


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(worlds())
def test_random_worlds_round_trip_exactly(world):
    text = format_level(world)
    again = parse_level(text, "rt")
    assert same_world(again, world)
    assert not again.flags.any()
    assert format_level(again) == text


def test_write_level_is_atomic_on_failure(tmp_path, monkeypatch):
    target = tmp_path / "keep.txt"
    target.write_text("old\n", encoding="utf-8")

    def boom(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        write_level(parse_level("#~#\n"), target)
    assert target.read_text(encoding="utf-8") == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.txt"]  # no temporary left


def test_writer_refuses_worlds_it_cannot_give_back():
    w = parse_level("# #\n")
    w.start = (0, 0)  # inside rock
    with pytest.raises(ValueError):
        format_level(w)
    w.start = (-1, 0)  # off the grid (negative indices must not wrap around)
    with pytest.raises(ValueError):
        format_level(w)
    w.start = None
    w.water[0, 0] = 3  # water inside rock
    with pytest.raises(ValueError):
        format_level(w)


# ------------------------------------------------------------------ bad input: read_level
def test_missing_file(tmp_path):
    p = tmp_path / "nope.txt"
    with pytest.raises(LevelError) as info:
        read_level(p)
    assert str(info.value) == f"{p}: no such file"


def test_directory(tmp_path):
    with pytest.raises(LevelError) as info:
        read_level(tmp_path)
    assert str(info.value).startswith(f"{tmp_path}: ") and "directory" in str(info.value)


def test_unreadable_file(tmp_path, monkeypatch):
    p = tmp_path / "locked.txt"
    p.write_text("#\n", encoding="utf-8")

    def denied(self):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(Path, "read_bytes", denied)
    with pytest.raises(LevelError) as info:
        read_level(p)
    assert str(info.value) == f"{p}: cannot read: Permission denied"


@pytest.mark.parametrize(
    "data, line, col",
    [
        (b"#\xff#\n", 1, 2),
        (b"###\n#\n##\x80\n", 3, 3),
        (b"\xc3\xa9\xff\n", 1, 2),  # COL counts characters: the bad byte follows one 'e-acute'
        (b"~~~\n~\xe2\x82", 2, 2),  # a multi-byte character cut short at the end of the file
    ],
)
def test_bytes_that_are_not_utf8(tmp_path, data, line, col):
    e = level_error(data, tmp_path)
    assert (e.line, e.col) == (line, col)
    assert str(e) == f"{tmp_path / 'bad.txt'}:{line}:{col}: bytes are not valid UTF-8"


@pytest.mark.parametrize(
    "text, line, col, shown",
    [
        ("##\n#x#\n", 2, 2, "'x'"),
        ("#\t#\n", 1, 2, "U+0009"),
        ("; note\n###\n##é\n", 3, 3, "'é'"),
        ("#~~\n#0\n", 2, 2, "'0'"),  # 0 is not a water digit: dry air is ' ' or '.'
        ("#9\n", 1, 2, "'9'"),
        ("#\r#\n", 1, 2, "U+000D"),  # a lone CR is not a line end
    ],
)
def test_unknown_character(tmp_path, text, line, col, shown):
    e = level_error(text, tmp_path)
    assert (e.line, e.col) == (line, col)
    assert str(e) == f"{tmp_path / 'bad.txt'}:{line}:{col}: unknown character {shown}"


def test_unknown_character_reports_the_first_one(tmp_path):
    e = level_error("###\n#xy\n", tmp_path)
    assert (e.line, e.col) == (2, 2)


@pytest.mark.parametrize("text", ["", "\n", "\n\n\n", "; only metadata\n; seed 3\n"])
def test_empty_grid(tmp_path, text):
    e = level_error(text, tmp_path)
    assert "empty grid" in e.message


def test_size_limit_is_inclusive():
    wide = parse_level("#" * MAX_WIDTH + "\n")
    tall = parse_level("#\n" * MAX_HEIGHT)
    assert wide.width == MAX_WIDTH and tall.height == MAX_HEIGHT


def test_over_the_size_limit(tmp_path):
    e = level_error("##\n" + "#" * (MAX_WIDTH + 1) + "\n", tmp_path)
    assert (e.line, e.col) == (2, MAX_WIDTH + 1) and str(MAX_WIDTH) in e.message
    e = level_error("; comment\n" + "#\n" * (MAX_HEIGHT + 1), tmp_path)
    assert (e.line, e.col) == (MAX_HEIGHT + 2, 1) and str(MAX_HEIGHT) in e.message


def test_oversized_file_is_refused_before_reading(tmp_path, monkeypatch):
    monkeypatch.setattr(LF, "MAX_BYTES", 10)
    e = level_error("#" * 11 + "\n", tmp_path)
    assert "bytes" in e.message and e.line is None


def test_bom_is_tolerated(tmp_path):
    p = tmp_path / "bom.txt"
    p.write_bytes("\ufeff#~#\n".encode("utf-8"))
    w = read_level(p)
    assert w.width == 3 and w.water[0, 1] == 8


# ------------------------------------------------------------------ bad input: the CLI
BAD_FILES = [
    # (name, bytes or None for "do not create", regex the error line must match)
    ("missing.txt", None, r"^error: {p}: no such file$"),
    ("utf8.txt", b"###\n#\xfe#\n", r"^error: {p}:2:2: bytes are not valid UTF-8$"),
    ("char.txt", b"###\n#~#\n#?#\n", r"^error: {p}:3:2: unknown character '\?'$"),
    ("empty.txt", b"", r"^error: {p}: empty grid"),
    ("wide.txt", b"#" * (MAX_WIDTH + 1), r"^error: {p}:1:%d: row is" % (MAX_WIDTH + 1)),
    ("meta.txt", b"; start x y\n#\n", r"^error: {p}:1:1: metadata 'start'"),
]


@pytest.mark.parametrize("out_name", ["out.txt", "out.npz"])
@pytest.mark.parametrize("name, data, pattern", BAD_FILES)
def test_cli_bad_level_writes_nothing(cli_error, tmp_path, name, data, pattern, out_name):
    p = tmp_path / name
    if data is not None:
        p.write_bytes(data)
    out = tmp_path / out_name
    cli_error("sim", p, "--out", out, match=pattern.format(p=re.escape(str(p))))
    assert not out.exists()
    assert sorted(q.name for q in tmp_path.iterdir()) == ([name] if data is not None else [])


@pytest.mark.parametrize("name, data, pattern", BAD_FILES[:3])
def test_cli_bad_level_leaves_an_existing_out_file_alone(cli_error, tmp_path, name, data, pattern):
    p = tmp_path / name
    if data is not None:
        p.write_bytes(data)
    out = tmp_path / "keep.txt"
    out.write_bytes(b"precious\n")
    before = out.stat().st_mtime_ns
    cli_error("sim", p, "--out", out, match=pattern.format(p=re.escape(str(p))))
    assert out.read_bytes() == b"precious\n" and out.stat().st_mtime_ns == before


def test_cli_directory(cli_error, tmp_path):
    cli_error("sim", tmp_path, match=rf"^error: {re.escape(str(tmp_path))}: is a directory")


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root can read any file")
def test_cli_unreadable_file(cli_error, tmp_path):
    p = tmp_path / "locked.txt"
    p.write_text("#\n", encoding="utf-8")
    p.chmod(0)
    try:
        cli_error("sim", p, match=rf"^error: {re.escape(str(p))}: cannot read")
    finally:
        p.chmod(0o600)


def test_cli_over_height_limit(cli_error, tmp_path):
    p = tmp_path / "tall.txt"
    p.write_text("#\n" * (MAX_HEIGHT + 1), encoding="utf-8")
    cli_error("sim", p, match=rf"^error: {re.escape(str(p))}:{MAX_HEIGHT + 1}:1: grid has")


def test_real_process_bad_level(tmp_path):
    """The same contract from a real process: status 2, one stderr line, no traceback."""
    p = tmp_path / "bad.txt"
    p.write_bytes(b"##\n#\x00#\n")
    out = tmp_path / "o.txt"
    r = subprocess.run(
        [sys.executable, "-m", "inprofundis_tui", "sim", str(p), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2, r
    assert r.stdout == ""
    assert r.stderr == f"error: {p}:2:2: unknown character U+0000\n"
    assert not out.exists()


# ------------------------------------------------------------------ the shipped levels
def test_shipped_levels_are_documented_and_playable(level_paths):
    readme = (level_paths[0].parent / "README.md").read_text(encoding="utf-8")
    assert len(level_paths) >= 8
    for p in level_paths:
        assert f"`{p.name}`" in readme, f"{p.name} is not described in levels/README.md"
        w = read_level(p)
        w.validate()
        assert w.start is not None and w.exit is not None and w.start != w.exit, p.name
        assert w.liquid_total().sum() > 0, p.name  # some liquid to move (water, oil or lava)
    for ch in ["#", "%", "space", "`.`", "`~`", "`@`", "`>`", "`1` … `8`", "`;"]:
        assert ch in readme, ch
    assert f"{MAX_WIDTH} columns × {MAX_HEIGHT} rows" in readme
    # every cell character the reader accepts is in the legend
    for ch in LF.CHAR_TABLE:
        if ch not in " 12345678":
            assert f"`{ch}`" in readme, ch


def test_atomic_write_gives_normal_permissions(tmp_path):
    """A new file gets open()'s mode under the umask (not the temp file's 0600); a replaced
    file keeps the mode it had."""
    from inprofundis_tui.core.levelfile import atomic_write_text

    umask = os.umask(0o022)
    try:
        new = tmp_path / "new.txt"
        atomic_write_text(new, "#\n")
        assert new.stat().st_mode & 0o777 == 0o644
        old = tmp_path / "old.txt"
        old.write_text("x\n")
        old.chmod(0o640)
        atomic_write_text(old, "#\n")
        assert old.stat().st_mode & 0o777 == 0o640
        assert old.read_text() == "#\n"
    finally:
        os.umask(umask)


@pytest.mark.parametrize(
    "text, line",
    [
        # str.isdigit() accepts '²' and other non-ASCII digits, which int() then refused with
        # a traceback (or, for '١', read as 1): metadata numbers are ASCII digits only.
        ("; start \u00b2 1\n    \n####\n", 1),
        ("; seed \u00b2\n    \n####\n", 1),
        ("; cell 1 0 water=\u00b2\n    \n####\n", 1),
        ("; exit \u0661 0\n    \n####\n", 1),
    ],
)
def test_metadata_numbers_are_ascii_digits(text, line):
    with pytest.raises(LevelError) as info:
        parse_level(text, "m.txt")
    assert info.value.line == line and str(info.value).startswith(f"m.txt:{line}:1: ")


@pytest.mark.parametrize("text, line", [("; start 0 1\n    \n####\n", 1),
                                        ("; seed 3\n; exit 9 0\n    \n####\n", 2)])
def test_metadata_marker_errors_name_their_line(text, line):
    with pytest.raises(LevelError, match="outside the grid|inside a solid cell") as info:
        parse_level(text, "m.txt")
    assert str(info.value).startswith(f"m.txt:{line}:1: ")
