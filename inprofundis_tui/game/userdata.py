"""Where the game keeps its files (SPEC 9): ``$XDG_DATA_HOME/inprofundis/``, by default
``~/.local/share/inprofundis/`` -- the save, ``scores.sqlite3`` and ``morgue/``."""

from __future__ import annotations

import os
from pathlib import Path


def data_dir(environ=None) -> Path:
    env = os.environ if environ is None else environ
    base = env.get("XDG_DATA_HOME") or ""
    if not base or not os.path.isabs(base):  # the XDG rule: a relative value is ignored
        base = str(Path(env.get("HOME") or Path.home()) / ".local" / "share")
    return Path(base) / "inprofundis"


def ensure_dir(path: Path) -> Path:
    path.mkdir(parents=True, exist_ok=True)
    return path


def save_path(environ=None) -> Path:
    return data_dir(environ) / "save.inprofundis"


def scores_path(environ=None) -> Path:
    return data_dir(environ) / "scores.sqlite3"


def morgue_dir(environ=None) -> Path:
    return data_dir(environ) / "morgue"
