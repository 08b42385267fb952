"""`inprofundis play` argument and input errors: one line, exit status 2, no traceback."""

import pytest

from inprofundis_tui.cli.main import main

from .helpers import DATA_LEVELS


def run(argv, capsys):
    code = main(argv)
    err = capsys.readouterr().err
    return code, err


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["play", "no/such/level.txt"], "no/such/level.txt: no such file"),
        (["play", "--glyphs", "klingon"], "unknown glyphs 'klingon'"),
        (["play", "--fps", "0"], "--fps must be between 1 and"),
        (["play", "--rate", "-3"], "--rate must be between 1 and"),
        (["play", "--fps", "-1"], "--fps must be between 1 and"),
        (["play", "--seed", "x"], "--seed must be a whole number"),
        (["play", "--size", "10"], "--size must look like WIDTHxHEIGHT"),
        (["play", "--rules", "nope"], "unknown rules 'nope'"),
        (["play", "--threads", "0"], "--threads must be at least 1"),
        (["sandbox", "--threads", "two"], "--threads must be a whole number"),
    ],
)
def test_bad_arguments(argv, needle, capsys):
    code, err = run(argv, capsys)
    assert code == 2
    assert err.startswith("error: ") and needle in err and err.count("\n") == 1, err


def test_bad_level_file_reports_line_and_column(tmp_path, capsys):
    bad = tmp_path / "bad.txt"
    bad.write_text("###\n#?#\n", encoding="utf-8")
    code, err = run(["play", str(bad)], capsys)
    assert code == 2 and f"{bad}:2:2: unknown character '?'" in err


def test_bad_keys_toml_is_reported_before_the_terminal_is_touched(tmp_path, capsys, monkeypatch):
    cfg = tmp_path / "inprofundis"
    cfg.mkdir()
    (cfg / "keys.toml").write_text("[keys]\nfly = 'f'\n", encoding="utf-8")
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    monkeypatch.delenv("INPROFUNDIS_KEYS", raising=False)
    code, err = run(["play", str(DATA_LEVELS / "pond.txt")], capsys)
    assert code == 2 and "keys.toml: unknown binding id 'fly'" in err


def test_play_needs_a_terminal(capsys, monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    code, err = run(["play", str(DATA_LEVELS / "pond.txt")], capsys)  # pytest's stdout: no tty
    assert code == 2 and "needs a terminal" in err


def test_defaults_follow_the_terminal(monkeypatch):
    from inprofundis_tui.tui.options import default_fps, default_glyphs

    assert default_glyphs({"TERM": "linux"}) == "ascii"
    assert default_glyphs({"TERM": "xterm-256color"}) == "unicode"
    assert default_fps({"SSH_CONNECTION": "1 2 3 4"}) < default_fps({})


def test_no_cosmetics_reaches_the_options():
    from inprofundis_tui.cli.main import build_parser
    from inprofundis_tui.cli.play import build_options

    args = build_parser("play").parse_args(["play", "--no-cosmetics"])
    assert build_options(args).cosmetics_on is False
    args = build_parser("play").parse_args(["play"])
    opts = build_options(args)
    assert opts.cosmetics is None and opts.cosmetics_on is True
