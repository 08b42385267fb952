"""Naive reference implementations, written from the rules text -- readable, not fast.

The engine's water kernel (``simulation/water.py``) is heavily optimised: sleeping row segments,
8-cell word skips, bit masks and first-write logs.  The ``python`` engine runs that same source
uncompiled, so comparing the two engines tests the compiler, not the rule.  This module is the
independent side of the comparison: a plain per-cell, full-scan implementation of each ruleset,
taken from SPEC section 5 and the choices the kernel documents in its module docstring and
comments (visit order, nocalc, flow flags, tie-breaks, the level ruleset's gradient, plateau
transfer and stop conditions).  It shares no structure with the kernel: the grid is plain
Python lists, every cell is visited every tick, nocalc is a set, and the changed count comes
from comparing the state before and after the tick.

Also here: naive region labelling and reachability (generation/regions.py), as plain BFS.

Extending: new materials (oil, lava, gases, sand, ...) and new rulesets (pressure) are added as
new functions beside ``water_cell_classic`` / ``water_cell_level`` -- one function per rule,
taking a ``Grid`` and a cell -- plus an entry in ``CELL_RULES`` (or a new per-material table).
Keep them naive: one cell at a time, no cleverness, the rules text in the docstring.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from inprofundis_tui.core.hashing import hash5
from inprofundis_tui.simulation.engine import seed32

FULL = 8  # units in a full cell (SPEC section 2)
# Flow flags (core.world): bit 0 "has a direction", bit 1 "the direction is right".
NO_FLAG = 0
FLOW_LEFT = 1
FLOW_RIGHT = 3
PURPOSE_TIE = 1  # the hash stream used to break left/right ties


@dataclass
class Grid:
    """One world as plain Python lists, changed in place by a tick (no second grid)."""

    water: list[list[int]]
    flags: list[list[int]]
    solid: list[list[bool]]
    seed: int  # already folded to 32 bits, as the hash consumes it
    tick: int
    nocalc: set = field(default_factory=set)  # (x, y) that received water this tick

    @property
    def height(self) -> int:
        return len(self.water)

    @property
    def width(self) -> int:
        return len(self.water[0])

    @classmethod
    def from_world(cls, world) -> "Grid":
        return cls(
            water=[[int(v) for v in row] for row in world.water],
            flags=[[int(v) for v in row] for row in world.flags],
            solid=[[bool(v) for v in row] for row in world.solid],
            seed=seed32(world.seed),
            tick=int(world.tick),
        )

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(water, flags) as uint8 arrays, to compare with a World."""
        return np.array(self.water, np.uint8), np.array(self.flags, np.uint8)

    # ------------------------------------------------------------- cell questions
    def inside(self, x: int, y: int) -> bool:
        return 0 <= x < self.width and 0 <= y < self.height

    def is_open(self, x: int, y: int) -> bool:
        """Open: inside the world and not solid (the border is solid)."""
        return self.inside(x, y) and not self.solid[y][x]

    def supported(self, x: int, y: int) -> bool:
        """The cell under (x, y) is the floor, solid, or full: water here cannot fall."""
        if y + 1 >= self.height:
            return True
        return self.solid[y + 1][x] or self.water[y + 1][x] == FULL

    def prefers_right(self, x: int, y: int) -> bool:
        """Tie-break between left and right: the cell's flow flag, else the counter hash."""
        f = self.flags[y][x]
        if f == FLOW_RIGHT:
            return True
        if f == FLOW_LEFT:
            return False
        return hash5(self.seed, self.tick, x, y, PURPOSE_TIE) & 1 == 1


# ------------------------------------------------------------------------- the rules
def fall(g: Grid, x: int, y: int) -> bool:
    """Steps 1 and 2: water over an open, non-full cell falls into it (whole, if it fits).

    A body falling into an empty cell takes its flow flag along; the cell it left is empty and
    carries no flags.  Pouring into a partly filled cell leaves that cell's flag alone.  Returns
    True when the cell is done (emptied), False when water is left for step 3.
    """
    if not g.is_open(x, y + 1) or g.water[y + 1][x] == FULL:
        return False
    below = g.water[y + 1][x]
    v = g.water[y][x]
    moved = min(v, FULL - below)
    if below == 0:
        g.flags[y + 1][x] = g.flags[y][x]
    g.water[y + 1][x] = below + moved
    g.water[y][x] = v - moved
    if g.water[y][x] == 0:
        g.flags[y][x] = NO_FLAG
        return True
    return False


def side_level(g: Grid, x: int, y: int):
    """The water level of a side neighbour, or None when it is solid or the border."""
    return g.water[y][x] if g.is_open(x, y) else None


def spread_sideways(g: Grid, x: int, y: int, gradient: int) -> bool:
    """Step 3: below is solid or full; move water to the sides that are lower by ``gradient``.

    ``gradient`` is 1 for classic (any lower side) and 2 for level (a side one unit lower cannot
    take).  With one side able to take: move half the difference to it -- rounded up for
    classic ("half, rounded", the restless units), down for level.  With both sides able to
    take: hand over one unit at a time, always to the lower side, and on equal sides to the
    preferred one (flag, else hash), until neither can take -- the three levels as equal as they
    can be.  Receivers get the flag of their side and become nocalc; the giver's flag becomes
    the side it gave to, or stays as it was when it gave to both, and is cleared if it emptied.
    Returns True when water moved.
    """
    v = g.water[y][x]
    left = side_level(g, x - 1, y)
    right = side_level(g, x + 1, y)
    can_left = left is not None and v - left >= gradient
    can_right = right is not None and v - right >= gradient
    if not can_left and not can_right:
        return False
    gave_left = gave_right = 0
    if can_left != can_right:
        diff = v - (left if can_left else right)
        units = (diff + 1) // 2 if gradient == 1 else diff // 2
        if can_left:
            gave_left = units
        else:
            gave_right = units
    else:
        right_first = g.prefers_right(x, y)
        while True:
            lv = left + gave_left
            rv = right + gave_right
            here = v - gave_left - gave_right
            take_left = here - lv >= gradient
            take_right = here - rv >= gradient
            if take_left and take_right:
                if lv == rv:
                    take_left = not right_first
                else:
                    take_left = lv < rv
            elif not take_left and not take_right:
                break
            if take_left:
                gave_left += 1
            else:
                gave_right += 1
    g.water[y][x] = v - gave_left - gave_right
    if gave_left:
        g.water[y][x - 1] = left + gave_left
        g.flags[y][x - 1] = FLOW_LEFT
        g.nocalc.add((x - 1, y))
    if gave_right:
        g.water[y][x + 1] = right + gave_right
        g.flags[y][x + 1] = FLOW_RIGHT
        g.nocalc.add((x + 1, y))
    if g.water[y][x] == 0:
        g.flags[y][x] = NO_FLAG
    elif gave_left and not gave_right:
        g.flags[y][x] = FLOW_LEFT
    elif gave_right and not gave_left:
        g.flags[y][x] = FLOW_RIGHT
    return True


def plateau_hole(g: Grid, x: int, y: int, step: int):
    """Where a unit from (x, y), level v, can go across a plateau in direction ``step``.

    The walk starts at the neighbour, which must be at v-1, and passes cells at v-1.  It finds a
    *hole*: a cell at v-2 or less, or a cell at v-1 that is not supported (its water drains).  It
    stops without a hole at rock or the border, at a cell higher than v-1, and at a cell at v-1
    that received water this tick (nothing is carried along the walk).
    """
    v = g.water[y][x]
    k = x + step
    if not g.is_open(k, y) or g.water[y][k] != v - 1:
        return None
    while g.is_open(k, y):
        level = g.water[y][k]
        if level <= v - 2:
            return k
        if level != v - 1 or (k, y) in g.nocalc:
            return None
        if not g.supported(k, y):
            return k
        k += step
    return None


def plateau_transfer(g: Grid, x: int, y: int) -> None:
    """Level ruleset only, when no side takes water: move ONE unit to a plateau hole.

    With holes on both sides the preferred side (flag, else hash) wins.  The hole gets the flag
    of that direction and becomes nocalc; so does the giver, unless it emptied (an empty cell
    carries no flags).
    """
    hole_left = plateau_hole(g, x, y, -1)
    hole_right = plateau_hole(g, x, y, +1)
    if hole_left is None and hole_right is None:
        return
    if hole_left is not None and hole_right is not None:
        go_right = g.prefers_right(x, y)
    else:
        go_right = hole_right is not None
    hole = hole_right if go_right else hole_left
    flag = FLOW_RIGHT if go_right else FLOW_LEFT
    g.water[y][x] -= 1
    g.flags[y][x] = flag if g.water[y][x] > 0 else NO_FLAG
    g.water[y][hole] += 1
    g.flags[y][hole] = flag
    g.nocalc.add((hole, y))


def water_cell_classic(g: Grid, x: int, y: int) -> None:
    """The article's rule for one water cell (SPEC section 5), flaws included."""
    if not fall(g, x, y):  # what is left sits on the floor, rock or a full cell
        spread_sideways(g, x, y, gradient=1)


def water_cell_level(g: Grid, x: int, y: int) -> None:
    """The default rule: classic's falling; sideways only down a 2-unit gradient; otherwise a
    plateau transfer levels 1-unit steps."""
    if fall(g, x, y):
        return
    if not spread_sideways(g, x, y, gradient=2):
        plateau_transfer(g, x, y)


def pressure_pass(g: Grid) -> None:
    """The pressure ruleset's pass, run before each tick's scan (simulation/pressure.py).

    A *body* is a 4-connected set of full cells.  Its *runs* are its maximal horizontal
    stretches of full cells, taken in order (row top-down, then x).  Height of a cell's floor:
    base = 8 * (H - 1 - y).  Looking at each run in order, cell by cell in x order:
    - the cell above each run cell (the border above row 0 counts as rock): if it holds 1..7
      units it is a *source* and a *target*, both with surface base(above) + level; if it holds
      nothing, the run cell is a source with surface base(run cell) + 8, and the empty cell
      above, if open, a target with that same surface (a full cell above is the body itself);
    - the open cells just left and right of the run are targets (surface base + level).
    The body's source is the first candidate of the highest surface S, its target the first of
    the lowest surface T, in that order -- except that for one surface value the side targets
    come before the above targets, the cells just left then right of each run, because the
    runs of a target's own row are looked at before the runs of the row below it.
    A body is *falling* if some run cell has an open cell below that is not full; it is skipped.
    Bodies are taken in the order of their first cell (row-major); for each, if S - T >= 2,
    m = min((S - T) // 2, source level, 8 - target level, 8) units move from source to
    target, all read again from the current levels (an earlier body's move may have changed
    them); a source left empty loses its flags.
    """
    h, w = g.height, g.width
    full = lambda x, y: g.inside(x, y) and g.water[y][x] == FULL  # noqa: E731
    base = lambda y: FULL * (h - 1 - y)  # noqa: E731
    seen = set()
    bodies = []
    for y0 in range(h):
        for x0 in range(w):
            if not full(x0, y0) or (x0, y0) in seen:
                continue
            seen.add((x0, y0))
            cells = []
            queue = deque([(x0, y0)])
            while queue:
                x, y = queue.popleft()
                cells.append((x, y))
                for nx, ny in ((x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)):
                    if full(nx, ny) and (nx, ny) not in seen:
                        seen.add((nx, ny))
                        queue.append((nx, ny))
            bodies.append(cells)
    plans = []
    for cells in bodies:
        cellset = set(cells)
        runs = []  # (y, x0, x1) in row-major order of their first cell
        for x, y in sorted(cellset, key=lambda c: (c[1], c[0])):
            if (x - 1, y) not in cellset:
                x1 = x
                while (x1 + 1, y) in cellset:
                    x1 += 1
                runs.append((y, x, x1))
        falling = any(
            y + 1 < h and g.is_open(x, y + 1) and g.water[y + 1][x] < FULL
            for (y, x0, x1) in runs for x in range(x0, x1 + 1)
        )
        if falling:
            continue
        src = None  # (S, x, y)
        sides = {}  # T -> first side target (x, y)
        aboves = {}  # T -> first above target (x, y)
        for y, x0, x1 in runs:
            for x in range(x0, x1 + 1):
                if y == 0 or g.solid[y - 1][x] or g.water[y - 1][x] == 0:
                    if src is None or base(y) + FULL > src[0]:
                        src = (base(y) + FULL, x, y)
                    if y > 0 and not g.solid[y - 1][x]:
                        aboves.setdefault(base(y - 1), (x, y - 1))
                elif g.water[y - 1][x] < FULL:
                    s = base(y - 1) + g.water[y - 1][x]
                    if src is None or s > src[0]:
                        src = (s, x, y - 1)
                    aboves.setdefault(s, (x, y - 1))
            for x in (x0 - 1, x1 + 1):
                if g.is_open(x, y):
                    sides.setdefault(base(y) + g.water[y][x], (x, y))
        targets = dict(aboves)
        targets.update(sides)  # sides first for one surface value
        if src is None or not targets:
            continue
        t = min(targets)
        if src[0] - t >= 2:
            plans.append(((src[1], src[2]), targets[t]))
    for (sx, sy), (tx, ty) in plans:
        ls, lt = g.water[sy][sx], g.water[ty][tx]
        m = min((base(sy) + ls - base(ty) - lt) // 2, ls, FULL - lt, FULL)
        if m <= 0:
            continue
        g.water[sy][sx] = ls - m
        if ls == m:
            g.flags[sy][sx] = NO_FLAG
        g.water[ty][tx] = lt + m


#: Ruleset name -> the rule applied to each water cell.  New rulesets add an entry here.
CELL_RULES = {"classic": water_cell_classic, "level": water_cell_level,
              "pressure": water_cell_level}
#: Rulesets with a pass over the whole world before each tick's scan.
PRE_PASSES = {"pressure": pressure_pass}


def tick(g: Grid, rules: str) -> int:
    """One tick in place: rows bottom-up, each row left-to-right when (row + tick) is even and
    right-to-left when odd; every water cell that is not nocalc gets its rule.  Returns the number
    of cells whose water or flags differ after the tick from before it."""
    rule = CELL_RULES[rules]
    before = ([row[:] for row in g.water], [row[:] for row in g.flags])  # only for the count
    if rules in PRE_PASSES:
        PRE_PASSES[rules](g)
    for y in range(g.height - 1, -1, -1):
        g.nocalc = set()  # only this row can hold cells still to visit that received water
        xs = range(g.width)
        if (y + g.tick) % 2 == 1:
            xs = reversed(xs)
        for x in xs:
            if g.water[y][x] > 0 and (x, y) not in g.nocalc:
                rule(g, x, y)
    g.nocalc = set()
    g.tick += 1
    return sum(
        1
        for y in range(g.height)
        for x in range(g.width)
        if g.water[y][x] != before[0][y][x] or g.flags[y][x] != before[1][y][x]
    )


# ---------------------------------------------------------------- generation: regions
def label_regions(open_: np.ndarray) -> tuple[np.ndarray, list[int]]:
    """Labels (-1 rock, else 0, 1, ... in order of each region's first cell in row-major order)
    of the 4-connected open regions, and their sizes -- a plain BFS per region."""
    h, w = open_.shape
    labels = np.full((h, w), -1, np.int32)
    sizes = []
    for y in range(h):
        for x in range(w):
            if not open_[y, x] or labels[y, x] >= 0:
                continue
            label = len(sizes)
            labels[y, x] = label
            queue = deque([(x, y)])
            size = 0
            while queue:
                cx, cy = queue.popleft()
                size += 1
                for nx, ny in ((cx - 1, cy), (cx + 1, cy), (cx, cy - 1), (cx, cy + 1)):
                    if 0 <= nx < w and 0 <= ny < h and open_[ny, nx] and labels[ny, nx] < 0:
                        labels[ny, nx] = label
                        queue.append((nx, ny))
            sizes.append(size)
    return labels, sizes


def bfs_distance(open_: np.ndarray, x0: int, y0: int) -> np.ndarray:
    """Steps from (x0, y0) through 4-connected open cells; -1 where unreachable."""
    h, w = open_.shape
    dist = np.full((h, w), -1, np.int32)
    if not open_[y0, x0]:
        return dist
    dist[y0, x0] = 0
    queue = deque([(x0, y0)])
    while queue:
        x, y = queue.popleft()
        for nx, ny in ((x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)):
            if 0 <= nx < w and 0 <= ny < h and open_[ny, nx] and dist[ny, nx] < 0:
                dist[ny, nx] = dist[y, x] + 1
                queue.append((nx, ny))
    return dist




# ------------------------------------------------------------ materials: plain layer lists
# The material passes act on every layer of a world; their naive twins work on ``Layers``:
# ``world.cells`` as nested Python lists, indexed [layer][y][x], with the material table's
# facts looked up by id.  Written from the rules in the module docstrings of
# simulation/granular.py and simulation/gases.py, one cell at a time, full scans.
from inprofundis_tui.core import materials as _M  # noqa: E402
from inprofundis_tui.core import world as _WL  # noqa: E402

L_MAT = _WL.LAYER_INDEX["mat"]
L_FLAGS = _WL.LAYER_INDEX["flags"]
L_TIMER = _WL.LAYER_INDEX["timer"]
L_FLUIDS = tuple(_WL.FLUID_LAYERS)
L_STEAM = _WL.FLUID_LAYERS[_M.STEAM]
L_GAS = _WL.FLUID_LAYERS[_M.GAS]
L_LIQUIDS = tuple(_WL.LIQUID_LAYERS)
L_WATER = _WL.FLUID_LAYERS[_M.WATER]


@dataclass
class Layers:
    cells: list  # [layer][y][x] ints
    seed: int  # folded to 32 bits
    tick: int

    @classmethod
    def from_world(cls, world) -> "Layers":
        return cls(world.cells.tolist(), seed32(world.seed), int(world.tick))

    def array(self) -> np.ndarray:
        return np.array(self.cells, np.uint8)

    @property
    def height(self) -> int:
        return len(self.cells[0])

    @property
    def width(self) -> int:
        return len(self.cells[0][0])

    def mat(self, x: int, y: int) -> int:
        return self.cells[L_MAT][y][x]

    def is_open(self, x: int, y: int) -> bool:
        """Inside the world and not a solid material (air, moss, fire)."""
        return (0 <= x < self.width and 0 <= y < self.height
                and not bool(_M.MATERIALS["solid"][self.mat(x, y)]))


FALLING = 4  # flags bit 2: a falling solid moved this tick
DIR_BITS = 3  # flags bits 0-1: the liquids' flow direction
PURPOSE_SIDE = 30  # granular: which way to slide or roll when both sides are free


def granular_cell(g: Layers, x: int, y: int, hits: list) -> None:
    """One sand or boulder cell (simulation/granular.py, rules 1-3).

    1. The cell below is open (air, moss, fire): fall into it.
    2. Else, unless this is the bottom row (the floor stops it, no report): if the solid was
       falling (flags bit 2) it has landed -- report (x, y+1, material below) -- and sand, or a
       boulder on a boulder, goes diagonally down to a side whose neighbour and the cell under
       that are both open; both sides free: hash5(..., 30) & 1 == 1 picks the right.
    3. Nothing to do: the falling bit clears.  A move is a swap: every fluid of the target moves
       up into the cell left behind (which becomes air, with the target's flow bits and timer
       0); the target gets the solid, its flags (flow bits cleared, falling bit set) and timer.
    """
    m = g.mat(x, y)
    f = g.cells[L_FLAGS][y][x]
    target = None
    if y + 1 < g.height:
        below = g.mat(x, y + 1)
        if g.is_open(x, y + 1):
            target = x
        else:
            if f & FALLING:
                hits.append((x, y + 1, below))
            if m == _M.SAND or below == _M.BOULDER:
                left = g.is_open(x - 1, y) and g.is_open(x - 1, y + 1)
                right = g.is_open(x + 1, y) and g.is_open(x + 1, y + 1)
                if left and right:
                    target = x + 1 if hash5(g.seed, g.tick, x, y, PURPOSE_SIDE) & 1 else x - 1
                elif left:
                    target = x - 1
                elif right:
                    target = x + 1
    c = g.cells
    if target is None:
        c[L_FLAGS][y][x] = f & ~FALLING
        return
    tx, ty = target, y + 1
    for k in L_FLUIDS:
        c[k][y][x] = c[k][ty][tx]
        c[k][ty][tx] = 0
    c[L_MAT][ty][tx] = m
    c[L_MAT][y][x] = _M.AIR
    c[L_FLAGS][y][x] = c[L_FLAGS][ty][tx] & DIR_BITS
    c[L_FLAGS][ty][tx] = (f & ~DIR_BITS) | FALLING
    c[L_TIMER][ty][tx] = c[L_TIMER][y][x]
    c[L_TIMER][y][x] = 0


def granular_tick(g: Layers) -> list:
    """One falling-solids tick in place: rows bottom-up, each row left-to-right when (row +
    tick) is even, right-to-left when odd; every sand and boulder cell gets its rule (solids
    only move down a row, so none is met twice).  Returns the impacts (x, y, material)."""
    hits: list = []
    for y in range(g.height - 1, -1, -1):
        xs = range(g.width)
        if (y + g.tick) % 2 == 1:
            xs = reversed(xs)
        for x in xs:
            if g.mat(x, y) in (_M.SAND, _M.BOULDER):
                granular_cell(g, x, y, hits)
    g.tick += 1
    return hits


GAS_PURPOSE_TIE = 20
GAS_PURPOSE_CONDENSE = 21  # steam units 0-3: hash bytes 0-3
GAS_PURPOSE_CONDENSE_MORE = 22  # steam units 4-7
CONDENSE_CHANCE = 2  # in 256, per unit and tick


def gas_total(g: Layers, x: int, y: int) -> int:
    return g.cells[L_STEAM][y][x] + g.cells[L_GAS][y][x]


def gas_capped(g: Layers, x: int, y: int) -> bool:
    """Gas here cannot rise: the cell above is solid, the top border, or full of gas."""
    return y == 0 or not g.is_open(x, y - 1) or gas_total(g, x, y - 1) >= FULL


def take_units(g: Layers, x: int, y: int, n: int) -> tuple[int, int]:
    """Remove n gas units from (x, y), steam first; returns (steam, gas) taken."""
    s = min(n, g.cells[L_STEAM][y][x])
    g.cells[L_STEAM][y][x] -= s
    g.cells[L_GAS][y][x] -= n - s
    return s, n - s


def gas_cell(g: Layers, x: int, y: int, nocalc: set, ledger) -> None:
    """One cell holding gas (simulation/gases.py, steps 1-3)."""
    c = g.cells
    # 1. condense: one hash byte per steam unit; as many as the liquid room allows
    s = c[L_STEAM][y][x]
    if s > 0:
        room = FULL - sum(c[k][y][x] for k in L_LIQUIDS)
        if room > 0:
            wins = 0
            for i in range(s):
                h = hash5(g.seed, g.tick, x, y,
                          GAS_PURPOSE_CONDENSE if i < 4 else GAS_PURPOSE_CONDENSE_MORE)
                if (h >> (8 * (i % 4))) & 255 < CONDENSE_CHANCE:
                    wins += 1
            n = min(wins, room)
            c[L_STEAM][y][x] -= n
            c[L_WATER][y][x] += n
            ledger[_M.STEAM][1] += n
            ledger[_M.WATER][0] += n
    # 2. rise as much as fits, steam first
    t = gas_total(g, x, y)
    if t == 0:
        return
    if y > 0 and g.is_open(x, y - 1):
        n = min(t, FULL - gas_total(g, x, y - 1))
        if n > 0:
            ms, mg = take_units(g, x, y, n)
            c[L_STEAM][y - 1][x] += ms
            c[L_GAS][y - 1][x] += mg
            t -= n
    if t == 0:
        return
    # 3. spread under the ceiling (the level rules' sideways step, height inverted)
    left = gas_total(g, x - 1, y) if g.is_open(x - 1, y) else None
    right = gas_total(g, x + 1, y) if g.is_open(x + 1, y) else None
    gl = gr = 0
    while True:
        here = t - gl - gr
        ok_l = left is not None and here - (left + gl) >= 2
        ok_r = right is not None and here - (right + gr) >= 2
        if ok_l and ok_r:
            lv, rv = left + gl, right + gr
            if lv != rv:
                ok_l = lv < rv
            else:
                ok_l = hash5(g.seed, g.tick, x, y, GAS_PURPOSE_TIE) & 1 == 0
            ok_r = not ok_l
        if ok_l:
            gl += 1
        elif ok_r:
            gr += 1
        else:
            break
    if gl or gr:
        for side, n in ((x - 1, gl), (x + 1, gr)):  # the left side is served first
            if n:
                ms, mg = take_units(g, x, y, n)
                c[L_STEAM][y][side] += ms
                c[L_GAS][y][side] += mg
                nocalc.add(side)
        return
    # plateau transfer: one unit across capped cells at t-1 to a hole
    holes = {}
    for step in (-1, 1):
        k = x + step
        if not g.is_open(k, y) or gas_total(g, k, y) != t - 1:
            continue
        while g.is_open(k, y):
            level = gas_total(g, k, y)
            if level <= t - 2:
                holes[step] = k
                break
            if level != t - 1 or k in nocalc:
                break
            if not gas_capped(g, k, y):
                holes[step] = k
                break
            k += step
    if not holes:
        return
    if len(holes) == 2:
        step = 1 if hash5(g.seed, g.tick, x, y, GAS_PURPOSE_TIE) & 1 else -1
    else:
        (step,) = holes
    hole = holes[step]
    ms, mg = take_units(g, x, y, 1)
    c[L_STEAM][y][hole] += ms
    c[L_GAS][y][hole] += mg
    nocalc.add(hole)


def gas_tick(g: Layers, ledger) -> None:
    """One gases tick in place: rows TOP-down, each row left-to-right when (row + tick) is
    even, right-to-left when odd; every open cell holding steam or gas that has not received
    gas sideways this tick gets ``gas_cell``.  ``ledger``: [[created, destroyed]] per fluid."""
    for y in range(g.height):
        nocalc: set = set()  # x of cells of this row that received gas sideways
        xs = range(g.width)
        if (y + g.tick) % 2 == 1:
            xs = reversed(xs)
        for x in xs:
            if x in nocalc or not g.is_open(x, y):
                continue
            if gas_total(g, x, y) > 0:
                gas_cell(g, x, y, nocalc, ledger)
    g.tick += 1
