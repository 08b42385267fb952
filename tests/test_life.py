"""Conway's Life (SPEC section 8): the pattern files, the in-place placeholder kernel and the
double-buffered one against a naive reference (gliders, oscillators, a gun, random soups, both
borders), and ``inprofundis life`` (JSON, placement, --out, every bad input)."""

from __future__ import annotations

import json
from pathlib import Path

import numba
import numpy as np
import pytest

from inprofundis_tui.core.levelfile import LevelError
from inprofundis_tui.core.lifefile import (
    MAX_SIDE,
    format_cells,
    parse_cells,
    parse_pattern,
    parse_rle,
    read_pattern,
)
from inprofundis_tui.simulation.life import (
    DoubleBufferedBoard,
    FixupBoard,
    LifeBoard,
    board_hash,
    random_soup,
)

PATTERNS = Path(__file__).resolve().parents[1] / "levels" / "life"
GLIDER = PATTERNS / "glider.cells"
GUN = PATTERNS / "gosper_glider_gun.rle"


# --- the naive reference: every cell from the previous board, nothing clever -----------------

def reference_tick(board: np.ndarray, wrap: bool) -> np.ndarray:
    """B3/S23 on a whole board at once (numpy, double-buffered by construction)."""
    b = board.astype(np.int32)
    h, w = b.shape
    if wrap:
        n = sum(np.roll(b, (dy, dx), (0, 1)) for dy in (-1, 0, 1) for dx in (-1, 0, 1)
                if (dy, dx) != (0, 0))
    else:
        p = np.pad(b, 1)
        n = sum(p[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w] for dy in (-1, 0, 1)
                for dx in (-1, 0, 1) if (dy, dx) != (0, 0))
    return ((n == 3) | ((n == 2) & (b == 1))).astype(np.uint8)


def reference_pure_python(board: list[list[int]], wrap: bool) -> list[list[int]]:
    """The same rule cell by cell in plain Python (a second, independent reference)."""
    h, w = len(board), len(board[0])
    out = [[0] * w for _ in range(h)]
    for y in range(h):
        for x in range(w):
            n = 0
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    if dy == dx == 0:
                        continue
                    yy, xx = y + dy, x + dx
                    if wrap:
                        yy, xx = yy % h, xx % w
                    elif not (0 <= yy < h and 0 <= xx < w):
                        continue
                    n += board[yy][xx]
            out[y][x] = 1 if n == 3 or (n == 2 and board[y][x]) else 0
    return out


def reference_run(board, ticks, wrap):
    for _ in range(ticks):
        board = reference_tick(board, wrap)
    return board


def on_board(pattern, w, h, x0=None, y0=None):
    board = np.zeros((h, w), np.uint8)
    ph, pw = pattern.shape
    x0 = (w - pw) // 2 if x0 is None else x0
    y0 = (h - ph) // 2 if y0 is None else y0
    board[y0 : y0 + ph, x0 : x0 + pw] = pattern
    return board


KERNELS = {
    "in place": lambda b, wrap: LifeBoard(b, wrap),
    "fix-up": lambda b, wrap: FixupBoard(b, wrap),
    "double": lambda b, wrap: DoubleBufferedBoard(b, wrap),
}


def test_pure_python_reference_agrees_with_numpy_reference():
    for wrap in (False, True):
        b = random_soup(9, 7, seed=3)
        assert np.array_equal(reference_tick(b, wrap),
                              np.array(reference_pure_python(b.tolist(), wrap), np.uint8))


# --- kernels against the reference -------------------------------------------------------------

@pytest.mark.parametrize("wrap", [False, True], ids=["dead", "wrap"])
@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("size", [(1, 1), (2, 3), (5, 4), (7, 9), (8, 8), (9, 1), (13, 11),
                                  (16, 16), (63, 17), (64, 5), (65, 33)])
def test_random_soups_match_the_reference_tick_by_tick(size, kernel, wrap):
    w, h = size
    soup = random_soup(w, h, seed=w * 100 + h)
    k = KERNELS[kernel](soup, wrap)
    ref = soup
    for t in range(12):
        ref = reference_tick(ref, wrap)
        k.step(1)
        assert np.array_equal(k.board(), ref), (size, wrap, t)


@pytest.mark.needs_jit  # uncompiled, the small soups above run the same lines
@pytest.mark.parametrize("wrap", [False, True], ids=["dead", "wrap"])
@pytest.mark.parametrize("density", [0.15, 0.5, 0.85])
def test_larger_soups_many_ticks_in_one_call(wrap, density):
    soup = random_soup(150, 97, seed=7, density=density)
    ref = reference_run(soup, 60, wrap)
    for make in KERNELS.values():
        k = make(soup, wrap)
        k.step(60)
        assert np.array_equal(k.board(), ref)


@pytest.mark.parametrize("wrap", [False, True], ids=["dead", "wrap"])
def test_python_twin_runs_the_same_source_identically(wrap):
    soup = random_soup(19, 11, seed=5)
    nb = LifeBoard(soup, wrap)
    py = LifeBoard(soup, wrap, engine="python")
    dpy = DoubleBufferedBoard(soup, wrap, engine="python")
    fpy = FixupBoard(soup, wrap, engine="python")
    for _ in range(5):
        for k in (nb, py, dpy, fpy):
            k.step(1)
        assert np.array_equal(nb.board(), py.board())
        assert np.array_equal(nb.board(), dpy.board())
        assert np.array_equal(nb.board(), fpy.board())
        assert np.array_equal(nb.cells, py.cells)  # placeholders included: bit for bit


def test_split_steps_equal_one_long_step():
    soup = random_soup(40, 30, seed=11)
    for wrap in (False, True):
        a, b = LifeBoard(soup, wrap), LifeBoard(soup, wrap)
        a.step(17)
        b.step(5)
        b.step(0)
        b.step(12)
        assert np.array_equal(a.board(), b.board())
        assert a.tick == b.tick == 17


@pytest.mark.parametrize("wrap", [False, True], ids=["dead", "wrap"])
@pytest.mark.parametrize("kernel", KERNELS)
def test_glider_moves_one_cell_diagonally_every_four_ticks(kernel, wrap):
    glider = read_pattern(GLIDER)
    board = on_board(glider, 20, 20, 2, 2)
    k = KERNELS[kernel](board, wrap)
    for period in range(1, 4):
        k.step(4)
        assert np.array_equal(k.board(), on_board(glider, 20, 20, 2 + period, 2 + period))
        assert np.array_equal(k.board(), reference_run(board, 4 * period, wrap))


def test_glider_on_a_torus_comes_back_and_against_a_dead_border_becomes_a_block():
    glider = read_pattern(GLIDER)
    board = on_board(glider, 12, 12, 0, 0)
    k = LifeBoard(board, wrap=True)
    k.step(4 * 12)  # crosses every edge and corner of the torus
    assert np.array_equal(k.board(), board)
    d = LifeBoard(board, wrap=False)
    d.step(100)
    ref = reference_run(board, 100, False)
    assert np.array_equal(d.board(), ref)
    assert d.population() == 4  # the glider dies into a block in the corner
    assert not np.array_equal(d.board(), board)


@pytest.mark.parametrize("name, period, pop", [("blinker.cells", 2, 3), ("pulsar.cells", 3, 48)])
@pytest.mark.parametrize("wrap", [False, True], ids=["dead", "wrap"])
def test_oscillators_have_their_period(name, period, pop, wrap):
    pattern = read_pattern(PATTERNS / name)
    board = on_board(pattern, pattern.shape[1] + 6, pattern.shape[0] + 6)
    for make in KERNELS.values():
        k = make(board, wrap)
        seen = []
        for t in range(1, 2 * period + 1):
            k.step(1)
            seen.append(k.board())
            assert np.array_equal(seen[-1], reference_run(board, t, wrap))
        for t in range(1, period):
            assert not np.array_equal(seen[t - 1], board), f"period {period} has a shorter one"
        assert np.array_equal(seen[period - 1], board)
        assert np.array_equal(seen[2 * period - 1], board)
        assert int(board.sum()) == pop


@pytest.mark.parametrize("wrap", [False, True], ids=["dead", "wrap"])
def test_gosper_gun_matches_the_reference_and_fires_a_glider_every_30_ticks(wrap):
    gun = read_pattern(GUN)
    assert gun.shape == (9, 36) and int(gun.sum()) == 36
    board = on_board(gun, 120, 90, 4, 4)
    ref = board
    k = LifeBoard(board, wrap)
    d = DoubleBufferedBoard(board, wrap)
    for n in range(1, 7):
        ref = reference_run(ref, 30, wrap)
        k.step(30)
        d.step(30)
        assert k.population() == int(ref.sum())
        assert np.array_equal(k.board(), ref) and np.array_equal(d.board(), ref)
        if n <= 4:  # gliders still in flight, nothing hit yet: gun + one glider per period
            assert k.population() == 36 + 5 * n


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="1103 ticks of 1024x1024: hours uncompiled")
def test_r_pentomino_reaches_its_known_final_population():
    # LifeWiki: the R-pentomino settles at generation 1103 with 116 cells (gliders included)
    # on an unbounded plane; 1024x1024 is big enough that its gliders meet nothing by then.
    pattern = read_pattern(PATTERNS / "r_pentomino.rle")
    k = LifeBoard(on_board(pattern, 1024, 1024), wrap=False)
    k.step(1103)
    assert k.population() == 116


# --- pattern files -----------------------------------------------------------------------------

def test_plaintext_comments_alive_chars_short_rows_and_blank_rows():
    text = "!Name: x\r\n!\r\n.O\r\n\r\n*o.O  \r\n\r\n\r\n"
    got = parse_cells(text)
    assert got.tolist() == [[0, 1, 0, 0], [0, 0, 0, 0], [1, 1, 0, 1]]
    assert parse_pattern("\ufeff" + text).tolist() == got.tolist()


def test_rle_counts_rows_rule_spellings_and_what_follows_the_end():
    text = "#N t\n#C c\nx = 5, y = 4, rule = b3/s23\n2o$\n3bo  b\n2$o!ignored\nmore"
    assert parse_rle(text).tolist() == [
        [1, 1, 0, 0, 0], [0, 0, 0, 1, 0], [0, 0, 0, 0, 0], [1, 0, 0, 0, 0]]
    for header in ("x=3,y=1", "x = 3, y = 1, rule = 23/3", "x = 3, y = 1, rule = B3/S23"):
        assert parse_pattern(header + "\n3o!\n").tolist() == [[1, 1, 1]]
    assert parse_pattern("x = 4, y = 2\nbo!\n").tolist() == [[0, 1, 0, 0], [0, 0, 0, 0]]
    # The header's keys in any case, like the rule (LifeWiki's readers accept "X = 3").
    assert parse_pattern("X = 3, Y = 1, RULE = B3/S23\n3o!\n").tolist() == [[1, 1, 1]]
    # A plaintext pattern that only uses 'o' for alive stays plaintext.
    assert parse_pattern("o.o\n.o.\n").tolist() == [[1, 0, 1], [0, 1, 0]]


def test_shipped_patterns_parse_both_formats_alike():
    assert read_pattern(GUN).shape == (9, 36)
    pent = read_pattern(PATTERNS / "r_pentomino.rle")
    assert pent.tolist() == parse_cells(".OO\nOO.\n.O.\n").tolist()
    for p in sorted(PATTERNS.iterdir()):
        assert read_pattern(p).sum() > 0, p


def test_format_cells_round_trips():
    board = random_soup(13, 7, seed=2)
    text = format_cells(board)
    assert text.count("\n") == 7 and all(len(r) == 13 for r in text.splitlines())
    assert np.array_equal(parse_pattern(text), board)


BAD_PATTERNS = [
    # (file bytes, regex the one-line message must match)
    (b"", r"empty pattern"),
    (b"!only a comment\n\n", r"empty pattern"),
    (b".O.\n.X.\n", r":2:2: unknown cell character 'X'"),
    (b"!c\n.O\tO\n", r":2:3: unknown cell character U\+0009"),
    (b".O\xff\n", r":1:3: bytes are not valid UTF-8"),
    (b"#C no header\n", r"RLE without a header"),
    (b"x = 3\n3o!\n", r":1:1: bad RLE header"),
    # A header missing its x was read as plaintext: "unknown cell character 'y'"; a
    # header-less RLE body likewise ("unknown cell character 'b'").
    (b"y = 3\nbo$2bo$3o!\n", r":1:1: bad RLE header"),
    (b"rule = B3/S23\n3o!\n", r":1:1: bad RLE header"),
    (b"bo$2bo$3o!\n", r":1:1: RLE without a header line"),
    (b"\n3b2o$bo!\n", r":2:1: RLE without a header line"),
    (b"x = 3, y = 1, rule = B36/S23\n3o!\n", r":1:22: unsupported rule 'B36/S23'"),
    (b"x = 3, y = 1, rule = B3/S23:T10,10\n3o!\n", r"unsupported rule"),
    (b"x = 0, y = 0\n!\n", r"empty pattern"),
    (b"x = 3, y = 1\n3o\n", r":3:1: RLE ends without '!'"),
    (b"x = 3, y = 1\n4o!\n", r":2:2: row 1 is wider than the header's x = 3"),
    (b"x = 3, y = 1\no$o!\n", r":2:3: more rows than the header's y = 1"),
    (b"x = 3, y = 1\n2o3$!\n", r"more rows than the header's y = 1"),
    (b"x = 3, y = 1\no0b!\n", r":2:2: run count 0"),
    (b"x = 3, y = 1\nozo!\n", r":2:2: unknown RLE tag 'z'"),
    (b"x = 3, y = 1\no2 o!\n", r":2:3: a space inside a run"),
    (b"x = 3, y = 1\no2\no!\n", r":2:2: a run count at the end of a line"),
    (b"x = 3, y = 1\no2!\n", r":2:2: a run count before '!'"),
    (f"x = {MAX_SIDE + 1}, y = 1\no!\n".encode(), rf"limit is {MAX_SIDE}"),
    (b"O" * (MAX_SIDE + 1) + b"\n", rf":1:{MAX_SIDE + 1}: row is {MAX_SIDE + 1} cells wide"),
]


@pytest.mark.parametrize("data, match", BAD_PATTERNS, ids=[m for _, m in BAD_PATTERNS])
def test_bad_pattern_files_one_line_exit_2_nothing_written(cli_error, tmp_path, data, match):
    f = tmp_path / "bad.rle"
    f.write_bytes(data)
    out = tmp_path / "out.cells"
    line = cli_error("life", f, "--out", out, match=match)
    assert line.startswith(f"error: {f}")
    assert not out.exists()
    with pytest.raises(LevelError):
        read_pattern(f)


def test_too_many_rows_is_refused_at_the_first_row_past_the_limit():
    with pytest.raises(LevelError, match=rf":{MAX_SIDE + 1}:1: pattern has {MAX_SIDE + 1} rows"):
        parse_cells(".\n" * (MAX_SIDE + 1), "p")


def test_missing_file_and_directory(cli_error, tmp_path):
    cli_error("life", tmp_path / "nope.cells", match=r"nope\.cells: no such file$")
    cli_error("life", tmp_path, match=r"is a directory")


def test_bad_arguments_exit_2_and_keep_an_existing_out_file(cli_error, tmp_path):
    out = tmp_path / "keep.cells"
    out.write_text("precious\n")
    cases = [
        (["--width", "2"], r"the pattern is 3x3 cells, larger than the 2x35 board"),
        (["--height", "2", "--width", "10"], r"larger than the 10x2 board"),
        (["--width", "0"], r"--width must be at least 1"),
        (["--height", str(MAX_SIDE + 1)], r"over the limit"),
        (["--ticks", "-1"], r"--ticks must be 0 or more"),
        (["--ticks", "x"], r"--ticks must be a whole number"),
    ]
    for extra, match in cases:
        cli_error("life", GLIDER, *extra, "--out", out, match=match)
        assert out.read_text() == "precious\n"
    cli_error("life", GLIDER, "--out", tmp_path / "final.txt", match=r"must end in \.cells")
    cli_error("life", GLIDER, "--out", tmp_path / "no" / "x.cells", match=r"does not exist")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.cells"]


# --- the command ------------------------------------------------------------------------------

def life_json(cli, *args) -> dict:
    rc, out, err = cli("life", *args)
    assert rc == 0, err
    assert err == ""
    lines = out.splitlines()
    assert len(lines) == 1, out
    return json.loads(lines[0])


def test_json_fields_match_the_reference(cli):
    s = life_json(cli, GUN, "--ticks", "45")
    assert {"ticks", "population", "width", "height", "seconds", "hash", "wrap"} <= set(s)
    board = on_board(read_pattern(GUN), 36 + 32, 9 + 32)
    ref = reference_run(board, 45, False)
    assert (s["ticks"], s["width"], s["height"], s["wrap"]) == (45, 68, 41, False)
    assert s["population"] == int(ref.sum())
    assert s["hash"] == board_hash(ref)
    assert isinstance(s["seconds"], float) and 0 <= s["seconds"] < 60
    w = life_json(cli, GUN, "--ticks", "45", "--wrap", "--width", "50", "--height", "20")
    ref = reference_run(on_board(read_pattern(GUN), 50, 20), 45, True)
    assert w["wrap"] is True and (w["width"], w["height"]) == (50, 20)
    assert w["hash"] == board_hash(ref) and w["population"] == int(ref.sum())


def test_default_ticks_and_determinism(cli):
    a = life_json(cli, PATTERNS / "r_pentomino.rle")
    b = life_json(cli, PATTERNS / "r_pentomino.rle", "--ticks", "100")
    assert a["ticks"] == 100 and a["hash"] == b["hash"]


@pytest.mark.parametrize("w, h", [(35, 35), (36, 36), (10, 7), (3, 3), (4, 3)])
def test_placement_rule_and_out_file(cli, tmp_path, w, h):
    pattern = read_pattern(GLIDER)  # 3x3
    out = tmp_path / "board.cells"
    s = life_json(cli, GLIDER, "--ticks", "0", "--width", w, "--height", h, "--out", out)
    lines = out.read_text(encoding="utf-8").splitlines()
    assert len(lines) == h and all(len(r) == w for r in lines)  # W x H, one row per line
    got = read_pattern(out)
    expect = np.zeros((h, w), np.uint8)
    x0, y0 = (w - 3) // 2, (h - 3) // 2
    expect[y0 : y0 + 3, x0 : x0 + 3] = pattern
    assert np.array_equal(got, expect)
    assert s["population"] == 5 and s["hash"] == board_hash(expect)


def test_default_board_is_the_pattern_plus_16_on_every_side(cli, tmp_path):
    out = tmp_path / "b.cells"
    s = life_json(cli, GLIDER, "--ticks", "0", "--out", out)
    assert (s["width"], s["height"]) == (35, 35)
    got = read_pattern(out)
    assert np.array_equal(got[16:19, 16:19], read_pattern(GLIDER)) and got.sum() == 5


def test_out_round_trip_continues_the_run(cli, tmp_path):
    out = tmp_path / "half.cells"
    whole = life_json(cli, GUN, "--ticks", "80", "--wrap")
    half = life_json(cli, GUN, "--ticks", "40", "--wrap", "--out", out)
    rest = life_json(cli, out, "--ticks", "40", "--wrap", "--width", half["width"],
                     "--height", half["height"])
    assert rest["hash"] == whole["hash"] and rest["population"] == whole["population"]


def test_headless_life_never_loads_the_ui():
    import subprocess
    import sys

    probe = (
        "import sys; from inprofundis_tui.cli.main import main; "
        f"rc = main(['life', {str(GLIDER)!r}, '--ticks', '3']); "
        "ui = [m for m in sys.modules if m.split('.')[0] in ('textual', 'rich')]; "
        "print(rc, len(ui))"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.splitlines()[-1] == "0 0", out.stdout
