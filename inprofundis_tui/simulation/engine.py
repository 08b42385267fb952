"""The simulation engine: runs the automaton's kernels on a World.

Two engines share one source of rules (``simulation/water.py``):
- ``numba``: the kernels compiled with ``jitconfig.kernel`` (cache=True, nogil=True);
- ``python``: the very same function objects' code run by the interpreter, with their globals
  (the hash) bound to the plain-Python versions -- no JIT anywhere.

Usage::

    sim = Simulator(world, rules="level", engine="numba")
    changed = sim.step(10)        # numpy array, changed-cell count of each tick
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import hashing

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation import water as W

ENGINES = ("numba", "python")
RULESETS = tuple(W.RULESET_NAMES)
DEFAULT_RULES = W.DEFAULT_RULES
DEFAULT_ENGINE = "numba"


# The python engine: the kernels' own code objects, run by the interpreter.
_water_ticks_py = W.python_ticks()


def seed32(seed: int) -> int:
    """Fold any non-negative seed into the 32 bits the hash consumes."""
    seed = int(seed)
    out = 0
    while True:
        out ^= seed & hashing.MASK32
        seed >>= 32
        if seed == 0:
            return out


class Simulator:
    """Steps a World in place with one ruleset and one engine, keeping its scratch buffers."""

    def __init__(self, world: World, rules: str = DEFAULT_RULES, engine: str = DEFAULT_ENGINE):
        if rules not in W.RULESET_NAMES:
            raise ValueError(f"unknown rules {rules!r} (choose from {', '.join(RULESETS)})")
        if engine not in ENGINES:
            raise ValueError(f"unknown engine {engine!r} (choose from {', '.join(ENGINES)})")
        self.world = world
        self.rules = rules
        self.engine = engine
        self._rules_id = W.RULESET_NAMES[rules]
        self._solid = M.SOLID.copy()
        self._resize()

    def _resize(self) -> None:
        w = self.world.width
        self._mark = np.zeros(w, np.int64)
        self._touch = np.zeros((8, w), np.int64)
        self._tcnt = np.zeros(2, np.int64)
        self._segstate = np.zeros((7, self.world.height + 1, (w + W.SEG - 1) // W.SEG), np.int64)

    def step(self, ticks: int = 1) -> np.ndarray:
        """Advance ``ticks`` ticks; returns the changed-cell count of each tick (int64 array)."""
        wd = self.world
        if self._mark.shape[0] != wd.width or self._segstate.shape[1] != wd.height + 1:
            self._resize()
        out = np.zeros(ticks, np.int64)
        if ticks <= 0:
            return out
        s = seed32(wd.seed)
        ticks_fn = W.water_ticks_jit if self.engine == "numba" else _water_ticks_py
        ticks_fn(
            wd.mat, wd.water, wd.flags, self._solid, s, wd.tick, self._rules_id,
            self._mark, self._touch, self._tcnt, self._segstate, out,
        )
        wd.tick += ticks
        return out


def compile_kernels() -> None:
    """Make sure every numba kernel is compiled or loaded from the on-disk cache."""
    tiny = World.empty(4, 3)
    tiny.water[0, 1] = 3
    for rules in RULESETS:
        Simulator(tiny.copy(), rules=rules, engine="numba").step(1)

