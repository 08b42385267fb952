"""Other versions of simulation modules, importable beside this tree's: what the A/B timing
scripts (``tests/ab_*.py``) compare against.  Not a test.

``load_modules(names, ref=...)`` writes each module of ``inprofundis_tui/simulation`` named in
``names`` as of git revision ``ref`` (or as given in ``sources``) into a folder of its own under
the temporary directory, named by a hash of those sources (so numba's cache beside them stays
valid from run to run), and imports it as ``ab_<tag>_<name>``.  Imports between the loaded
modules are rewritten to point at each other (a revision's ``water.py`` loaded with its
``pressure.py`` uses that ``pressure.py``); every other import stays this tree's.
"""

from __future__ import annotations

import hashlib
import importlib
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PKG = "inprofundis_tui.simulation"


def revision_source(name: str, ref: str) -> str:
    """``inprofundis_tui/simulation/<name>.py`` as of git revision ``ref``."""
    path = f"{PKG.replace('.', '/')}/{name}.py"
    return subprocess.run(["git", "-C", str(REPO), "show", f"{ref}:{path}"], check=True,
                          capture_output=True, text=True).stdout


def _rewrite(src: str, names, tag: str) -> str:
    for n in names:
        mod = f"ab_{tag}_{n}"
        src = src.replace(f"from {PKG} import {n} as ", f"import {mod} as ")
        src = src.replace(f"from {PKG} import {n}\n", f"import {mod} as {n}\n")
        src = src.replace(f"from {PKG}.{n} import", f"from {mod} import")
    return src


def load_modules(names, ref: str | None = None, sources: dict[str, str] | None = None,
                 tag: str = "ref", folder: str = "ab") -> dict:
    """{name: module} for the simulation modules ``names``: their sources from ``sources``
    (name -> text) where given, else from git revision ``ref``."""
    names = list(names)
    sources = dict(sources or {})
    for n in names:
        if n not in sources:
            if ref is None:
                raise ValueError(f"no source for {n}: give a revision or the text")
            sources[n] = revision_source(n, ref)
    srcs = {n: _rewrite(sources[n], names, tag) for n in names}
    key = hashlib.sha256("\0".join(f"{n}\0{srcs[n]}" for n in names).encode()).hexdigest()[:16]
    d = Path(tempfile.gettempdir()) / folder / f"{tag}_{key}"
    d.mkdir(parents=True, exist_ok=True)
    for n, src in srcs.items():
        path = d / f"ab_{tag}_{n}.py"
        if not path.exists() or path.read_text() != src:
            path.write_text(src)
    if str(d) not in sys.path:
        sys.path.insert(0, str(d))
    return {n: importlib.import_module(f"ab_{tag}_{n}") for n in names}


def ab_arguments(ticks: int = 47, reps: int = 3):
    """The options every A/B script takes: the revision to compare with, the world's size, the
    ticks (states) and the repeats of each measure."""
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("--ref", default="main")
    ap.add_argument("--width", type=int, default=1024)
    ap.add_argument("--height", type=int, default=512)
    ap.add_argument("--ticks", type=int, default=ticks)
    ap.add_argument("--reps", type=int, default=reps)
    return ap
