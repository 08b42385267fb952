"""The core never imports textual (SPEC section 1): world, rules, kernels, generation, level
files and game logic must run headless.  Checked in a fresh interpreter, so nothing imported by
other tests can hide an import."""

from __future__ import annotations

import json
import subprocess
import sys

CORE_PACKAGES = [
    "inprofundis_tui.core",
    "inprofundis_tui.simulation",
    "inprofundis_tui.generation",
    "inprofundis_tui.game",
]
#: Headless commands import only the core, too (``inprofundis sim`` never loads the UI).
HEADLESS_MODULES = ["inprofundis_tui.cli.main", "inprofundis_tui.cli.sim", "inprofundis_tui.cli.stress"]

PROBE = r"""
import importlib, json, pkgutil, sys
packages, extra = json.loads(sys.argv[1])
imported = []
for name in packages:
    try:
        pkg = importlib.import_module(name)
    except ModuleNotFoundError as e:
        if e.name == name:
            continue  # a package not created yet ("if present")
        raise
    imported.append(name)
    for info in pkgutil.walk_packages(pkg.__path__, prefix=name + "."):
        importlib.import_module(info.name)
        imported.append(info.name)
for name in extra:
    importlib.import_module(name)
    imported.append(name)
ui = sorted(m for m in sys.modules if m == "textual" or m.startswith("textual."))
print(json.dumps({"imported": imported, "ui": ui}))
"""


def test_core_modules_do_not_import_textual():
    r = subprocess.run(
        [sys.executable, "-c", PROBE, json.dumps([CORE_PACKAGES, HEADLESS_MODULES])],
        capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout.strip().splitlines()[-1])
    imported = result["imported"]
    # the probe really walked the packages (not a vacuous pass)
    for must in (
        "inprofundis_tui.core.world",
        "inprofundis_tui.core.levelfile",
        "inprofundis_tui.simulation.water",
        "inprofundis_tui.simulation.engine",
        "inprofundis_tui.cli.sim",
    ):
        assert must in imported, imported
    assert result["ui"] == [], f"textual imported by the core: {result['ui']}"


def test_probe_detects_textual():
    """The probe itself works: importing textual on purpose is seen."""
    r = subprocess.run(
        [sys.executable, "-c", PROBE, json.dumps([[], ["textual"]])],
        capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert "textual" in json.loads(r.stdout.strip().splitlines()[-1])["ui"]


def test_import_linter_contracts_are_kept():
    """pyproject's import-linter contracts: layers core -> simulation -> generation -> game ->
    tui -> cli point one way, and only tui imports textual or rich."""
    import subprocess
    import sys
    from pathlib import Path

    exe = Path(sys.executable).parent / "lint-imports"
    root = Path(__file__).resolve().parents[1]
    r = subprocess.run([str(exe), "--no-cache"], cwd=root, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    assert "2 kept, 0 broken" in r.stdout
