"""Regenerate the golden end states of every level: ``python tests/regen_golden.py``.

Writes ``tests/data/golden.json``: for each level in ``levels/`` and each ruleset, the
``World.state_hash()`` after ``TICKS`` ticks (plus the total water, the last tick's changed
count and the first tick that changed nothing, to make a diff readable).  Run it only after a
deliberate rule change or a new level, and say so in the commit.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
LEVELS_DIR = REPO / "levels"
GOLDEN = Path(__file__).resolve().parent / "data" / "golden.json"
TICKS = 200


def record(path: Path, rules: str, engine: str = "numba") -> dict:
    """The golden record of one level under one ruleset."""
    from inprofundis_tui.core.levelfile import read_level
    from inprofundis_tui.simulation.engine import Simulator

    world = read_level(path)
    changed = Simulator(world, rules=rules, engine=engine).step(TICKS)
    quiet = np.nonzero(changed == 0)[0]
    return {
        "hash": world.state_hash(),
        "water": world.total_water(),
        "changed_last_tick": int(changed[-1]),
        "first_quiet_tick": int(quiet[0]) + 1 if len(quiet) else None,
    }


def compute(levels_dir: Path = LEVELS_DIR, engine: str = "numba") -> dict:
    from inprofundis_tui.simulation.engine import RULESETS

    levels = {}
    for p in sorted(levels_dir.glob("*.txt")):
        levels[p.name] = {rules: record(p, rules, engine) for rules in sorted(RULESETS)}
    return {"ticks": TICKS, "levels": levels}


def main() -> int:
    data = compute()
    GOLDEN.parent.mkdir(parents=True, exist_ok=True)
    GOLDEN.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    print(f"wrote {GOLDEN.relative_to(REPO)}: {len(data['levels'])} levels x rulesets, "
          f"{TICKS} ticks")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    raise SystemExit(main())
