"""``inprofundis sim`` per SPEC section 4: the JSON summary, --out .txt/.npz, bad arguments,
determinism, and the two engines giving bit-identical worlds."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import read_level
from inprofundis_tui.simulation.engine import DEFAULT_RULES, Simulator

LEVELS_DIR = Path(__file__).resolve().parents[1] / "levels"
SMALL = LEVELS_DIR / "u_tube.txt"
REQUIRED_KEYS = {"ticks", "seconds", "water", "changed", "rules", "engine", "width", "height"}


def summary(cli, *args) -> dict:
    rc, out, err = cli("sim", *args)
    assert rc == 0, err
    assert err == ""
    lines = out.splitlines()
    assert len(lines) == 1, out  # one JSON object on one line
    return json.loads(lines[0])


def test_json_summary_has_the_spec_keys_and_true_values(cli):
    s = summary(cli, SMALL, "--ticks", "37")
    assert REQUIRED_KEYS <= set(s)
    w = read_level(SMALL)
    expect = Simulator(w, rules=DEFAULT_RULES, engine="numba").step(37)
    assert s["ticks"] == 37
    assert s["water"] == w.total_water() == read_level(SMALL).total_water()
    assert s["changed"] == int(expect[-1])
    assert (s["width"], s["height"]) == (w.width, w.height) == (20, 17)
    assert s["rules"] == DEFAULT_RULES == "pressure"
    assert s["engine"] == "numba"
    assert isinstance(s["seconds"], float) and 0 <= s["seconds"] < 60
    assert s["hash"] == w.state_hash()


def test_default_is_100_ticks(cli):
    s = summary(cli, SMALL)
    w = read_level(SMALL)
    Simulator(w).step(100)
    assert s["ticks"] == 100 and s["hash"] == w.state_hash()


def test_zero_ticks_changes_nothing(cli, tmp_path):
    out = tmp_path / "same.txt"
    s = summary(cli, SMALL, "--ticks", "0", "--out", out)
    assert s["ticks"] == 0 and s["changed"] == 0
    assert out.read_text(encoding="utf-8") == read_level_text(SMALL)


def read_level_text(path: Path) -> str:
    from inprofundis_tui.core.levelfile import format_level

    return format_level(read_level(path))


@pytest.mark.parametrize("rules", ["classic", "level", "pressure"])
def test_changed_reports_the_last_tick(cli, rules):
    s = summary(cli, LEVELS_DIR / "restless.txt", "--ticks", "500", "--rules", rules)
    assert s["rules"] == rules
    if rules == "classic":
        assert s["changed"] > 0  # restless
    else:
        assert s["changed"] == 0  # at rest


def test_out_txt_is_the_final_world(cli, tmp_path):
    out = tmp_path / "end.txt"
    s = summary(cli, SMALL, "--ticks", "60", "--rules", "classic", "--out", out)
    w = read_level(SMALL)
    Simulator(w, rules="classic").step(60)
    back = read_level(out)
    assert np.array_equal(back.mat, w.mat) and np.array_equal(back.water, w.water)
    assert (back.start, back.exit) == (w.start, w.exit)
    assert back.total_water() == s["water"]


def test_out_npz_arrays(cli, tmp_path):
    out = tmp_path / "end.npz"
    summary(cli, LEVELS_DIR / "dam.txt", "--ticks", "40", "--out", out)
    w = read_level(LEVELS_DIR / "dam.txt")
    Simulator(w).step(40)
    with np.load(out) as z:
        water, solid = z["water"], z["solid"]
        assert water.dtype == np.uint8 and water.shape == (w.height, w.width)
        assert water.min() >= 0 and water.max() <= M.CAPACITY
        assert solid.dtype == np.bool_ and solid.shape == (w.height, w.width)
        assert np.array_equal(water, w.water)
        assert np.array_equal(solid, w.solid)
        assert np.array_equal(z["flags"], w.flags)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["end.npz"]  # no temporary left


def test_seed_option_is_used_and_reported(cli, tmp_path):
    a = summary(cli, LEVELS_DIR / "bumpy_basin.txt", "--ticks", "5", "--seed", "11")
    assert a["seed"] == 11
    w = read_level(LEVELS_DIR / "bumpy_basin.txt")
    w.seed = 11
    Simulator(w).step(5)
    assert a["hash"] == w.state_hash()


# ------------------------------------------------------------------ bad arguments
@pytest.mark.parametrize(
    "args, match",
    [
        (["--ticks", "-1"], r"--ticks must be 0 or more"),
        (["--ticks", "1.5"], r"--ticks must be a whole number"),
        (["--ticks", "ten"], r"--ticks must be a whole number"),
        (["--ticks"], r"--ticks: expected one argument"),
        (["--rules", "physics"], r"unknown rules 'physics'"),
        (["--engine", "jit"], r"unknown engine 'jit'"),
        (["--seed", "-2"], r"--seed must be 0 or more"),
        # one message for every count below the least (it once said "0 or more" for -1)
        (["--threads", "0"], r"--threads must be at least 1, got 0"),
        (["--threads", "-1"], r"--threads must be at least 1, got -1"),
        (["--out", "{tmp}/end.png"], r"--out must end in .txt or .npz"),
        (["--out", "{tmp}/no/such/dir/end.txt"], r"does not exist"),
        (["--out", "{tmp}"], r"--out must end in|is a directory"),
        (["--frobnicate"], r"unrecognized arguments"),
    ],
)
def test_bad_arguments(cli_error, tmp_path, args, match):
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    cli_error("sim", SMALL, *args, match=match)
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_missing_level_argument(cli_error):
    cli_error("sim", match=r"required: level")


def test_bad_argument_leaves_an_existing_out_file_alone(cli_error, tmp_path):
    out = tmp_path / "keep.npz"
    out.write_bytes(b"precious")
    cli_error("sim", SMALL, "--ticks", "-5", "--out", out, match=r"--ticks")
    cli_error("sim", SMALL, "--engine", "gpu", "--out", out, match=r"engine")
    assert out.read_bytes() == b"precious"


def test_real_process_bad_argument():
    r = subprocess.run(
        [sys.executable, "-m", "inprofundis_tui", "sim", str(SMALL), "--rules", "nope"],
        capture_output=True, text=True, timeout=120,
    )
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr == "error: unknown rules 'nope' (choose from classic, level, pressure)\n"


# ------------------------------------------------------------------ determinism, engines
def run_to_files(cli, tmp_path: Path, tag: str, level: Path, *args) -> tuple[dict, bytes, bytes]:
    txt, npz = tmp_path / f"{tag}.txt", tmp_path / f"{tag}.npz"
    s1 = summary(cli, level, *args, "--out", txt)
    s2 = summary(cli, level, *args, "--out", npz)
    for s in (s1, s2):
        s.pop("seconds")  # wall-clock time is the one field allowed to differ
    assert s1 == s2
    return s1, txt.read_bytes(), npz.read_bytes()


@pytest.mark.parametrize("rules", ["classic", "level", "pressure"])
def test_same_inputs_same_outputs(cli, tmp_path, rules):
    args = ("--ticks", "80", "--rules", rules, "--seed", "5")
    a = run_to_files(cli, tmp_path, "a", LEVELS_DIR / "waterfall.txt", *args)
    b = run_to_files(cli, tmp_path, "b", LEVELS_DIR / "waterfall.txt", *args)
    assert a == b  # summary, .txt bytes and .npz bytes


@pytest.mark.parametrize("rules", ["classic", "level", "pressure"])
@pytest.mark.parametrize("level", ["u_tube.txt", "bumpy_basin.txt", "staircase.txt", "dam.txt"])
def test_python_engine_is_bit_identical_to_numba(cli, tmp_path, level, rules):
    args = ("--ticks", "120", "--rules", rules, "--seed", "3")
    sn, txt_n, npz_n = run_to_files(cli, tmp_path, "n", LEVELS_DIR / level, *args, "--engine", "numba")
    sp, txt_p, npz_p = run_to_files(cli, tmp_path, "p", LEVELS_DIR / level, *args, "--engine", "python")
    assert (sn.pop("engine"), sp.pop("engine")) == ("numba", "python")
    assert sn == sp
    assert txt_n == txt_p
    assert npz_n == npz_p  # water, solid, mat, flags and tick, byte for byte


def test_real_process_runs_and_prints_one_json_line(tmp_path):
    out = tmp_path / "end.txt"
    r = subprocess.run(
        [sys.executable, "-m", "inprofundis_tui", "sim", str(SMALL), "--ticks", "20", "--out", str(out)],
        capture_output=True, text=True, timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    s = json.loads(r.stdout)
    assert r.stdout.count("\n") == 1 and REQUIRED_KEYS <= set(s)
    assert read_level(out).total_water() == s["water"]


def test_threads_is_accepted_and_the_json_says_how_many_ran(cli, level_paths):
    """SPEC 10's --threads: accepted and validated, the same hash for every N; a small level
    under the default rules runs one thread and the summary says so (threads_used) rather
    than pretending (the threaded runs: ``tests/test_threads.py``)."""
    level = next(p for p in level_paths if p.name == "u_tube.txt")
    runs = {}
    for n in ("1", "2"):
        rc, out, err = cli("sim", level, "--ticks", "40", "--threads", n)
        assert rc == 0, err
        runs[n] = json.loads(out)
        assert runs[n]["threads"] == int(n) and runs[n]["threads_used"] == 1
    assert runs["1"]["hash"] == runs["2"]["hash"]
    rc, out, err = cli("sim", level, "--threads", "0")
    assert rc == 2 and err.startswith("error: ") and "--threads" in err and out == ""
