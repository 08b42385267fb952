"""Shared test fixtures (kept small on purpose: add only what several test files need)."""

from __future__ import annotations

import os
import re
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import parse_level

# CI (CI=true) explores the same hypothesis examples on every run, so a landing never depends on
# a lucky draw; local runs keep exploring new examples (and remember failures in .hypothesis/).
settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI"):
    settings.load_profile("ci")

REPO = Path(__file__).resolve().parents[1]

# The coverage run (README, Tests; .ci/run) sets NUMBA_DISABLE_JIT=1, so every kernel runs as
# plain Python, about a hundred times slower.  It measures which lines run, not how many
# examples pass, so there: (a) property tests draw a tenth of their examples (at least
# UNCOMPILED_MIN_EXAMPLES; the test command, compiled, draws them all), and (b) tests marked
# ``needs_jit`` (long games, the seed catalog, big golden levels: lines the rest already runs)
# are skipped.
UNCOMPILED = os.environ.get("NUMBA_DISABLE_JIT", "") not in ("", "0")
UNCOMPILED_EXAMPLES_DIVISOR = 10
UNCOMPILED_MIN_EXAMPLES = 5


def uncompiled_settings(s: settings) -> settings:
    """``s`` with the coverage run's share of its examples."""
    n = max(UNCOMPILED_MIN_EXAMPLES, s.max_examples // UNCOMPILED_EXAMPLES_DIVISOR)
    return settings(s, max_examples=min(n, s.max_examples))


def pytest_collection_modifyitems(config, items):
    if not UNCOMPILED:
        return
    skip = pytest.mark.skip(reason="needs_jit: too slow with numba's JIT off (the test command "
                                   "runs it compiled)")
    scaled = set()
    for item in items:
        if item.get_closest_marker("needs_jit"):
            item.add_marker(skip)
            continue
        fn = getattr(item, "obj", None)
        # Hypothesis keeps a test's settings here (hypothesis is pinned in pyproject.toml; a test
        # in tests/test_conftest_budget.py fails if this stops working).
        s = getattr(fn, "_hypothesis_internal_use_settings", None)
        if s is not None and id(fn) not in scaled:
            scaled.add(id(fn))
            fn._hypothesis_internal_use_settings = uncompiled_settings(s)
LEVELS_DIR = REPO / "levels"
LEVEL_PATHS = sorted(LEVELS_DIR.glob("*.txt"))


def is_water_level(path) -> bool:
    """Only water among the fluids and no active material (sand, boulder, moss, fire): the
    levels the water rules' own tests (rock unchanged, rest, fast settle) are about."""
    from inprofundis_tui.simulation.presence import present

    here = present(parse_level(Path(path).read_text("utf-8")), "python")
    return not any(here[k] for k in ("oil", "lava", "steam", "gas") + tuple(
        str(M.MATERIALS["name"][m]) for m in M.ACTIVE_MATERIALS))


WATER_LEVEL_PATHS = [p for p in LEVEL_PATHS if is_water_level(p)]


@pytest.fixture
def level_paths() -> list[Path]:
    """Every shipped level file, sorted by name."""
    assert LEVEL_PATHS, f"no levels in {LEVELS_DIR}"
    return list(LEVEL_PATHS)


@pytest.fixture
def water_level_paths() -> list[Path]:
    """The shipped levels holding only rock, dirt and water."""
    assert WATER_LEVEL_PATHS
    return list(WATER_LEVEL_PATHS)


@pytest.fixture
def grid():
    """Build a World from an indented level-file picture (use '.' for air, see levels/README)."""

    def build(picture: str, seed: int = 0):
        world = parse_level(textwrap.dedent(picture).strip("\n") + "\n", "<test>")
        world.seed = seed
        return world

    return build


@pytest.fixture
def cli(capsys):
    """Run ``inprofundis ARGS...`` in-process: returns (exit status, stdout, stderr)."""
    from inprofundis_tui.cli.main import main

    def run(*argv: str) -> tuple[int, str, str]:
        capsys.readouterr()  # drop anything printed before
        rc = main([str(a) for a in argv])
        out, err = capsys.readouterr()
        return rc, out, err

    return run


@pytest.fixture
def cli_error(cli):
    """Run a command that must fail: checks exit 2, one ``error:`` line on stderr, nothing on
    stdout, no traceback, and that the line matches the regex ``match``.  Returns the line."""

    def run(*argv: str, match: str) -> str:
        rc, out, err = cli(*argv)
        lines = err.splitlines()
        assert rc == 2, (rc, out, err)
        assert out == "", out
        assert len(lines) == 1, err
        assert "Traceback" not in err
        assert lines[0].startswith("error: "), lines[0]
        assert re.search(match, lines[0]), (match, lines[0])
        return lines[0]

    return run


def rest_violations(world) -> list[str]:
    """What keeps a world from being "level within one unit" at rest under the level rules.

    A cell is *supported* when it is open and the cell under it is solid, full of water, or the
    world's floor.  At rest (i) no unsupported cell holds water (it would fall or pour), and
    (ii) along every maximal horizontal run of supported open cells in a row the levels differ by
    at most one unit (so in particular no adjacent supported pair differs by 2 or more); and
    (iii) no two horizontally adjacent open cells differ by 2 or more anywhere.
    Returns a list of human-readable violations (empty = level).
    """
    solid = world.solid
    water = world.water.astype(np.int64)
    h, w = water.shape
    below_ok = np.ones((h, w), bool)
    below_ok[:-1] = solid[1:] | (water[1:] == M.CAPACITY)
    supported = ~solid & below_ok
    out = []
    for y, x in zip(*np.nonzero((water > 0) & ~supported)):
        out.append(f"unsupported water {water[y, x]} at x={x} y={y}")
    for y in range(h):
        x = 0
        while x < w:
            if not supported[y, x]:
                x += 1
                continue
            x0 = x
            while x < w and supported[y, x]:
                x += 1
            run = water[y, x0:x]
            if run.max() - run.min() >= 2:
                out.append(f"row {y} x={x0}..{x - 1} supported surface not level: {run.tolist()}")
        pair = ~solid[y, :-1] & ~solid[y, 1:] & (np.abs(np.diff(water[y])) >= 2)
        for x in np.nonzero(pair)[0]:
            out.append(f"row {y} x={x},{x + 1} differ by 2 or more: {water[y, x]} {water[y, x + 1]}")
    return out


@pytest.fixture(scope="session")
def level_check():
    """``rest_violations`` as a fixture (see its docstring)."""
    return rest_violations
