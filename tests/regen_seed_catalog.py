"""Regenerate tests/data/seed_catalog.json (run it only when a generator change is deliberate).

    /work/venv/bin/python tests/regen_seed_catalog.py

Each entry summarises one generated, pre-settled cave (``make_cave``): the world's state hash,
a hash of its level text, the count of each material, the water, and the start and exit.
``tests/test_generation.py::test_seed_catalog`` regenerates every entry and compares.  Bump
``GENERATOR_VERSION`` in generation/caves.py when you regenerate after a change.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

CATALOG = Path(__file__).resolve().parent / "data" / "seed_catalog.json"

#: (seed, width, height, depth): 5 seeds at 80x24, 3 at 200x60, 2 at 512x256, and two deeper.
CASES = (
    [(s, 80, 24, 1) for s in (0, 1, 2, 3, 42)]
    + [(s, 200, 60, 1) for s in (1, 7, 2024)]
    + [(s, 512, 256, 1) for s in (1, 99)]
    + [(5, 200, 60, 8), (2**64 + 3, 120, 40, 3)]
)


def summarise(seed: int, width: int, height: int, depth: int) -> dict:
    import numpy as np

    from inprofundis_tui.core import materials as M
    from inprofundis_tui.core.levelfile import format_level
    from inprofundis_tui.generation.caves import GENERATOR_VERSION
    from inprofundis_tui.generation.settle import make_cave

    world = make_cave(seed, width, height, depth)
    counts = np.bincount(world.mat.ravel(), minlength=len(M.MATERIALS))
    text = format_level(world)
    return {
        "seed": str(seed),  # JSON numbers cannot hold every seed exactly
        "width": width,
        "height": height,
        "depth": depth,
        "generator": GENERATOR_VERSION,
        "state_hash": world.state_hash(),
        "level_sha256": hashlib.sha256(text.encode("utf-8")).hexdigest()[:16],
        "materials": {str(M.MATERIALS["name"][i]): int(counts[i])
                      for i in range(len(M.MATERIALS)) if counts[i]},
        "units": {k: v for k, v in world.units().items() if v},
        "water_units": world.total_water(),
        "water_cells": int((world.water > 0).sum()),
        "start": list(world.start),
        "exit": list(world.exit),
        "attempt": world.meta["attempt"],
    }


def build() -> list[dict]:
    return [summarise(*case) for case in CASES]


def main() -> int:
    entries = build()
    CATALOG.parent.mkdir(parents=True, exist_ok=True)
    # One entry per line: a change to one cave is a one-line diff.
    lines = ",\n".join(" " + json.dumps(e) for e in entries)
    CATALOG.write_text("[\n" + lines + "\n]\n", encoding="utf-8")
    print(f"wrote {len(entries)} entries to {CATALOG}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
