#!/usr/bin/env python3
"""One entry point for a fresh machine with only Python >= 3.11.

    python3 run.py            install what is missing, then start the game (`inprofundis`)
    python3 run.py test       install what is missing (with test pins), then run the test suite

Anything after the first word is passed on (`python3 run.py play levels/u_tube.txt`,
`python3 run.py test -m slow`, `python3 run.py bench --quick`).  The environment lives in
`.venv/` beside this file and is refreshed when pyproject.toml changes.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"


def _python() -> Path:
    return VENV / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def ensure_env(with_tests: bool) -> Path:
    if sys.version_info < (3, 11):
        sys.exit("error: Python 3.11 or newer is needed")
    extra = "test" if with_tests else "base"
    stamp_text = hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest() + extra
    stamp = VENV / ".installed"
    py = _python()
    if not py.exists():
        print("run.py: creating .venv", file=sys.stderr)
        venv.EnvBuilder(with_pip=True).create(VENV)
    have = stamp.read_text().split() if stamp.exists() else []
    if stamp_text not in have:
        target = ".[test]" if with_tests else "."
        print(f"run.py: installing {target} into .venv", file=sys.stderr)
        subprocess.run([str(py), "-m", "pip", "install", "-q", "--upgrade", "pip"], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", "-e", target], cwd=ROOT, check=True)
        keep = [h for h in have if h[:64] == stamp_text[:64]]
        stamp.write_text(" ".join(keep + [stamp_text]))
    return py


def main(argv: list[str]) -> int:
    if argv and argv[0] == "test":
        py = ensure_env(with_tests=True)
        return subprocess.call([str(py), "-m", "pytest", *argv[1:]], cwd=ROOT)
    py = ensure_env(with_tests=False)
    return subprocess.call([str(py), "-m", "inprofundis_tui", *argv], cwd=os.getcwd())


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
