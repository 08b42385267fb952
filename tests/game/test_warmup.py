"""The warm-up thread imports numba with ``coverage`` hidden (numba's import-time coverage hook
cost 40-60 ms here) when no coverage run is active, and shows it again afterwards."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PROBE = """
import sys
from inprofundis_tui.game.worldsource import start_warmup, wait_warmup
start_warmup(); wait_warmup()
import numba.misc.coverage_support as c
hidden_left = 'coverage' in sys.modules and sys.modules['coverage'] is None
try:
    import coverage  # noqa: F401 (installed in the test environment)
    importable = True
except ImportError:
    importable = False
print(c.coverage_available, hidden_left, importable)
"""


def _run(env):
    r = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, cwd=ROOT,
                       env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    return r.stdout.split()


def test_numba_is_imported_without_the_coverage_hook_and_coverage_comes_back():
    env = {k: v for k, v in os.environ.items() if not k.startswith("COVERAGE_")}
    env["PYTHONPATH"] = str(ROOT)
    available, hidden_left, importable = _run(env)
    assert available == "False" and hidden_left == "False"
    try:
        import coverage  # noqa: F401
    except ImportError:
        return  # not installed here: nothing more to check
    assert importable == "True"


def test_an_active_coverage_run_keeps_the_hook():
    try:
        import coverage  # noqa: F401
    except ImportError:
        return
    env = dict(os.environ, COVERAGE_PROCESS_START="/nonexistent.coveragerc",
               PYTHONPATH=str(ROOT))
    available, _, _ = _run(env)
    assert available == "True"


LEVEL_PROBE = """
from inprofundis_tui.core.levelfile import read_level
from inprofundis_tui.game import worldsource as WS
from inprofundis_tui.simulation import gases
world = read_level("levels/u_tube.txt")
done, errors = WS.start_warmup(WS.Job(world=world))
WS.wait_first_kernels()
first = (done.is_set(), len(gases.gas_tick_jit.signatures))
WS.ui_ready()
WS.wait_warmup()
print(*first, done.is_set(), len(gases.gas_tick_jit.signatures), not errors)
"""


def _probe(script: str) -> list[str]:
    """Run ``script`` in a fresh interpreter (a warm-up happens once a process); its words."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT,
                       env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    return r.stdout.split()


@pytest.mark.needs_jit  # (reads the dispatchers' compiled signatures: none with the JIT off)
def test_a_level_waits_only_for_its_first_tick_s_kernels():
    """``play LEVEL``: the loading screen waits for what the level's first tick runs (a
    water-only level: not the gas pass); every other kernel loads once the UI's first frame is
    up (``ui_ready``)."""
    assert _probe(LEVEL_PROBE) == ["False", "0", "True", "1", "True"]


RULES_PROBE = """
from inprofundis_tui.core.levelfile import read_level
from inprofundis_tui.game import worldsource as WS
from inprofundis_tui.simulation import liquids
world = read_level("levels/oil_on_water.txt")
done, errors = WS.start_warmup(WS.Job(world=world, rules="classic"))
WS.wait_first_kernels()
print(len(liquids.liquids_tick_classic.signatures), len(liquids.liquids_tick_level.signatures),
      not errors)
"""


@pytest.mark.needs_jit  # (reads the dispatchers' compiled signatures: none with the JIT off)
def test_a_level_s_first_kernels_are_those_of_its_rules():
    """``play LEVEL --rules classic`` on a level with oil: the loading screen waits for the
    classic liquids kernel, the one its first tick runs, not the default ruleset's."""
    assert _probe(RULES_PROBE) == ["1", "0", "True"]
