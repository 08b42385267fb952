"""Golden end states: every level in ``levels/`` under every ruleset, after a fixed number of
ticks, must hash exactly as recorded in ``tests/data/golden.json``.

A failure here means the simulation's results changed.  If that was deliberate (a rule change,
a new or edited level), regenerate the file with ``python tests/regen_golden.py`` and commit
it with the change, saying why.  Never regenerate to make an unexplained failure go away.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from inprofundis_tui.simulation.engine import RULESETS

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("regen_golden", HERE / "regen_golden.py")
regen = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(regen)

GOLDEN = json.loads(regen.GOLDEN.read_text(encoding="utf-8"))
LEVEL_NAMES = sorted(p.name for p in regen.LEVELS_DIR.glob("*.txt"))
#: Levels small enough for the pure-Python engine in the fast suite (cells).
PYTHON_CELLS = 2000


def test_golden_file_covers_exactly_the_shipped_levels():
    assert GOLDEN["ticks"] == regen.TICKS
    assert sorted(GOLDEN["levels"]) == LEVEL_NAMES, "run: python tests/regen_golden.py"
    for name, by_rules in GOLDEN["levels"].items():
        assert sorted(by_rules) == sorted(RULESETS), name


# With the JIT off (the coverage run) "numba" is the python engine again: the python test below
# covers the same lines.
@pytest.mark.needs_jit
@pytest.mark.parametrize("rules", sorted(RULESETS))
@pytest.mark.parametrize("name", LEVEL_NAMES)
def test_golden_end_state_numba(name, rules):
    expected = GOLDEN["levels"].get(name, {}).get(rules)
    assert expected is not None, f"{name} has no golden record: python tests/regen_golden.py"
    assert regen.record(regen.LEVELS_DIR / name, rules, "numba") == expected


def _cells(name: str) -> int:
    from inprofundis_tui.core.levelfile import read_level

    w = read_level(regen.LEVELS_DIR / name)
    return w.width * w.height


SMALL = [n for n in LEVEL_NAMES if _cells(n) <= PYTHON_CELLS]
LARGE = [n for n in LEVEL_NAMES if _cells(n) > PYTHON_CELLS]


@pytest.mark.parametrize("rules", sorted(RULESETS))
@pytest.mark.parametrize("name", SMALL)
def test_golden_end_state_python(name, rules):
    """The pure-Python engine reaches the very same recorded end state."""
    assert regen.record(regen.LEVELS_DIR / name, rules, "python") == GOLDEN["levels"][name][rules]


@pytest.mark.slow
@pytest.mark.parametrize("rules", sorted(RULESETS))
@pytest.mark.parametrize("name", LARGE)
def test_golden_end_state_python_large(name, rules):
    assert regen.record(regen.LEVELS_DIR / name, rules, "python") == GOLDEN["levels"][name][rules]


def test_golden_records_say_something():
    """The levels really do differ between the rulesets and really do move."""
    for name, by_rules in GOLDEN["levels"].items():
        if name == "sealed_reservoir.txt":
            continue  # sealed: the same end state under both rulesets by design
        if name == "oil_over_water_u_tube.txt":
            # at rest from the start without pressure: only the oil's weight moves it
            assert by_rules["level"]["hash"] != by_rules["pressure"]["hash"], name
            continue
        assert by_rules["classic"]["hash"] != by_rules["level"]["hash"], name
