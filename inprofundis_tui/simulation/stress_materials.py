"""Material worlds of ``inprofundis stress``: every cell material and every fluid, checked.

``simulation/stress.py`` runs the water-only worlds through the compiled checked loop
(``invariants.checked_ticks``); worlds holding sand, boulders, wood, moss, fire, the player,
oil, lava, steam or gas need the whole pass pipeline, which this module drives.

Layouts (``MATERIAL_LAYOUTS``): ``mix`` (every material at random, mixed fluids within the
capacities), ``mix_full`` (every cell open and full: 8 liquid units and 8 gas units, mixed),
``mix_solid`` (every cell a solid: rock, dirt, sand, boulders, wood, the player), ``mix_checker``
(sand and boulders on one colour, full mixed-fluid cells on the other), ``sand_rain`` (a cave
with sand and boulders over oil and water pools), ``quiet`` (no fire, moss, lava or steam:
the random processes are absent, so the level/pressure rules promise rest), ``burning`` (wood,
moss, fire, oil, gas), ``lava`` (lava, water, steam, rock).

How the ticks are driven, and why: one ``Simulator.step(1)`` call per tick, then one compiled
check (``invariants.check_tick``, the same kernel the water loop uses, plus ``check_mats``
here).  The pipeline is a Python loop over per-pass compiled kernels anyway, so a compiled
per-tick hook inside a multi-tick call would save only the call overhead (one
``active_passes`` scan and a snapshot copy per tick); the one thing a multi-tick call keeps
-- the water pass's sleeping within the call -- is covered by the second run, which does the
same world in ONE ``step(n)`` call and must give the same counts and end state
(``step(n) == n x step(1)``, and a rerun through the shipped path in one).

Checked after every tick of the primary run (numba): the ``invariants.INVARIANTS`` (every
fluid's ledger exact against ``Simulator.ledger``, liquids <= 8 and gases <= 8 per cell, no
fluid in a solid, no flow flags on a dry cell, the changed count exact), plus ``material``
(every ``mat`` id a known material: ``World.validate``'s remaining fact) and ``player`` (the
player cells exactly the start's: never moved or overwritten by the simulation), and
``rest_kept`` where rest is promised.  Tiny worlds also run on the python engine, one
``step(1)`` per tick, compared with the primary run's state after every tick.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.jitconfig import kernel
from inprofundis_tui.core.world import World
from inprofundis_tui.simulation import invariants as I
from inprofundis_tui.simulation.engine import Simulator

MATERIAL_LAYOUTS = ("mix", "mix_full", "mix_solid", "mix_checker", "sand_rain", "quiet",
                    "burning", "lava")
#: Layouts holding none of the random processes (fire, steam condensing, moss growing, lava
#: boiling water): under the level and pressure rules they must come to rest.
REST_LAYOUTS = ("quiet", "mix_solid")
MATERIAL_CHECKS = ("material", "player")
MATERIAL, PLAYER = 1, 2
FAULT_TICK = 10  # --inject-fault: one oil unit appears before this tick (index in the world)


@kernel
def check_mats(mat, player0, ncell, player, report):
    """0, or MATERIAL (an unknown id) / PLAYER (a player cell appeared or vanished) with its
    cell in report[2:4] and (got, want) in report[4:6]."""
    H = mat.shape[0]
    W_ = mat.shape[1]
    for y in range(H):
        row = mat[y]
        p0 = player0[y]
        bad = 0
        for x in range(W_):
            m = np.int32(row[x])
            bad |= np.int32(m >= ncell) | (np.int32(m == player) ^ np.int32(p0[x]))
        if bad != 0:
            for x in range(W_):
                m = np.int32(row[x])
                if m >= ncell or (m == player) != (p0[x] != 0):
                    report[2] = x
                    report[3] = y
                    report[4] = m
                    report[5] = player if p0[x] != 0 else -1
                    return MATERIAL if m >= ncell else PLAYER
    return 0


def _split(rng, total: np.ndarray, parts: int) -> list[np.ndarray]:
    """Random whole-unit split of each cell's ``total`` into ``parts`` amounts."""
    out, left = [], total.astype(np.int64)
    for _ in range(parts - 1):
        a = (rng.random(total.shape) * (left + 1)).astype(np.int64)
        out.append(a)
        left = left - a
    out.append(left)
    order = rng.permutation(parts)  # no fluid always first in line
    return [out[i] for i in order]


def _pick(rng, shape, table: dict) -> np.ndarray:
    ids = np.array(list(table), np.uint8)
    p = np.array(list(table.values()), float)
    return rng.choice(ids, shape, p=p / p.sum())


def make_material_world(spec) -> World:
    """The world a material spec describes (a pure function of the spec)."""
    from inprofundis_tui.simulation.stress import _cave

    rng = np.random.default_rng([spec.seed, 2])
    h, w, lay = spec.height, spec.width, spec.layout
    world = World.empty(w, h, seed=spec.seed)
    world.tick = int(rng.integers(0, 2**33))
    yy, xx = np.indices((h, w))
    liquids = (M.WATER, M.OIL, M.LAVA)
    gases = (M.STEAM, M.GAS)
    liq_total = rng.integers(0, M.CAPACITY + 1, (h, w))
    gas_total = rng.integers(0, M.CAPACITY + 1, (h, w))
    wet_p, gas_p = 0.6, 0.3
    if lay == "mix":
        mat = _pick(rng, (h, w), {M.AIR: 45, M.ROCK: 8, M.DIRT: 5, M.SAND: 12, M.BOULDER: 8,
                                  M.WOOD: 6, M.MOSS: 6, M.FIRE: 4, M.PLAYER: 3})
    elif lay == "mix_full":
        mat = _pick(rng, (h, w), {M.AIR: 90, M.MOSS: 5, M.FIRE: 5})
        liq_total[:] = M.CAPACITY
        gas_total[:] = M.CAPACITY
        wet_p = gas_p = 1.0
    elif lay == "mix_solid":
        mat = _pick(rng, (h, w), {M.ROCK: 3, M.DIRT: 2, M.SAND: 3, M.BOULDER: 3, M.WOOD: 2,
                                  M.PLAYER: 1})
    elif lay == "mix_checker":
        mat = np.where((yy + xx) % 2 == 0, _pick(rng, (h, w), {M.SAND: 1, M.BOULDER: 1}),
                       M.AIR).astype(np.uint8)
        liq_total[:] = M.CAPACITY
        wet_p = 1.0
    elif lay == "sand_rain":
        mat = np.where(_cave(rng, h, w), M.ROCK, M.AIR).astype(np.uint8)
        top = (yy < h * 0.5) & (mat == M.AIR)
        mat[top & (rng.random((h, w)) < 0.3)] = M.SAND
        mat[top & (rng.random((h, w)) < 0.08)] = M.BOULDER
        liquids = (M.WATER, M.OIL)
        wet_p = 0.5
        liq_total = np.where(yy >= h * 0.5, liq_total, 0)
        gases = (M.GAS,)
    elif lay == "quiet":
        mat = _pick(rng, (h, w), {M.AIR: 55, M.ROCK: 8, M.DIRT: 4, M.SAND: 14, M.BOULDER: 9,
                                  M.WOOD: 6, M.PLAYER: 4})
        liquids = (M.WATER, M.OIL)
        gases = (M.GAS,)
    elif lay == "burning":
        mat = _pick(rng, (h, w), {M.AIR: 40, M.ROCK: 6, M.WOOD: 20, M.MOSS: 15, M.FIRE: 8,
                                  M.SAND: 4, M.PLAYER: 2})
        liquids = (M.WATER, M.OIL)
        gases = (M.GAS, M.STEAM)
        wet_p = 0.35
    elif lay == "lava":
        mat = _pick(rng, (h, w), {M.AIR: 70, M.ROCK: 15, M.WOOD: 5, M.SAND: 5, M.BOULDER: 5})
        liquids = (M.WATER, M.LAVA, M.OIL)
        gases = (M.STEAM,)
    else:
        raise ValueError(f"unknown material layout {lay!r}")
    open_ = M.SOLID[mat] == 0
    liq_total = np.where(open_ & (rng.random((h, w)) < wet_p), liq_total, 0)
    gas_total = np.where(open_ & (rng.random((h, w)) < gas_p), gas_total, 0)
    world.mat[:] = mat
    for f, a in zip(liquids, _split(rng, liq_total, len(liquids))):
        world.fluid(f)[:] = a
    for f, a in zip(gases, _split(rng, gas_total, len(gases))):
        world.fluid(f)[:] = a
    wet = liq_total > 0
    world.flags[:] = np.where(wet, rng.choice(np.array([0, 1, 3], np.uint8), (h, w)), 0)
    burning = mat == M.FIRE
    world.timer[:] = np.where(burning, rng.integers(0, 41, (h, w)), 0)
    world.validate()
    return world


def material_fault_for(spec):
    """(tick index, x, y) of an open cell with room for one more liquid unit, or None."""
    world = make_material_world(spec)
    room = ~world.solid & (world.liquid_total() < M.CAPACITY)
    if not room.any():
        return None
    y, x = np.argwhere(room)[0]
    return (FAULT_TICK, int(x), int(y))


class MaterialRun:
    """One material world's primary run: numba, ``step(1)`` per tick, checked after each."""

    def __init__(self, world: World, rules: str, record: bool, rest_promised: bool = False):
        self.world = world
        self.sim = Simulator(world, rules, "numba")
        self.start = np.array([world.fluid(f).sum(dtype=np.int64) for f in range(M.NFLUID)])
        self.prev = world.cells.copy()
        self.player0 = (world.mat == M.PLAYER).astype(np.uint8)
        w = world.width
        self.scratch = [np.zeros(w, np.int32) for _ in range(3)]
        self.report = np.zeros(I.REPORT_LEN, np.int64)
        self.counts: list[int] = []
        self.hist: list[np.ndarray] | None = [] if record else None
        self.rest_promised = rest_promised  # check rest_kept after a quiet tick
        self.rest = False

    def tick(self, fault=None):
        """One tick and its checks; returns (changed, violation dict or None)."""
        wd = self.world
        t = wd.tick
        if fault is not None:
            wd.fluid(M.OIL)[fault[2], fault[1]] += 1  # the self-test: one unit from nowhere
        c = int(self.sim.step(1)[0])
        self.counts.append(c)
        if self.hist is not None:
            self.hist.append(wd.cells.copy())
        expect = self.start + self.sim.ledger[:, 0] - self.sim.ledger[:, 1]
        rep = self.report
        code = I.check_tick(wd.cells, I.FLUID_PLANES, I.IS_GAS, I.SOLID_BITS, self.prev, expect,
                            c, *self.scratch, rep)
        name = None
        if code != 0:
            name = I.INVARIANTS[code - 1]
        else:
            code = check_mats(wd.mat, self.player0, M.NCELL, M.PLAYER, rep)
            if code != 0:
                name = MATERIAL_CHECKS[code - 1]
            elif self.rest and c != 0:
                name, rep[2:] = "rest_kept", (-1, -1, c, 0)
        if c == 0 and self.rest_promised:
            self.rest = True
        if name is None:
            return c, None
        x, y = int(rep[2]), int(rep[3])
        bad = {"invariant": name, "tick": t, "x": x if x >= 0 else None,
               "y": y if y >= 0 else None, "got": int(rep[4]), "want": int(rep[5])}
        if name == "ledger":  # name the fluid
            units = np.array([wd.fluid(f).sum(dtype=np.int64) for f in range(M.NFLUID)])
            bad["fluid"] = M.FLUID_NAMES[int(np.argmax(units != expect))]
        return c, bad
