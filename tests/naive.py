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

    def inside(self, x: int, y: int) -> bool:
        return 0 <= x < self.width and 0 <= y < self.height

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


# ------------------------------------------------ materials: water, oil and lava (liquids.py)
# Written from simulation/liquids.py's module docstring (and SPEC 5): a cell's liquids are a
# stack, lava at the bottom, then water, then oil; every cell is visited every tick, bottom row
# first; nocalc and "received this tick" are a set of (x, y).
L_OIL = _WL.FLUID_LAYERS[_M.OIL]
L_LAVA = _WL.FLUID_LAYERS[_M.LAVA]
LIQ_LAYER = {_M.WATER: L_WATER, _M.OIL: L_OIL, _M.LAVA: L_LAVA}
#: The stack from the bottom: heaviest first.
STACK = tuple(sorted((_M.WATER, _M.OIL, _M.LAVA), key=lambda f: -int(_M.DENSITY[f])))
AIR_LIQ = -1  # "no liquid": the air above a cell's liquids, as a swap partner
WAIT_SHIFT = 6  # flags bits 6-7: the viscosity wait counter
WAIT_BITS = 3 << WAIT_SHIFT
LIQ_PURPOSE_TIE = 1  # top surface ties: the water kernel's purpose
LIQ_PURPOSE_IFACE = 10  # + 0 (the lava surface) or + 1 (the water surface)


def dens(f: int) -> int:
    return int(_M.DENSITY[f])


def visc(f: int) -> int:
    return 1 if f == AIR_LIQ else int(_M.VISCOSITY[f])


def liq(g: Layers, f: int, x: int, y: int) -> int:
    return g.cells[LIQ_LAYER[f]][y][x]


def add_liq(g: Layers, f: int, x: int, y: int, n: int) -> None:
    g.cells[LIQ_LAYER[f]][y][x] += n
    assert 0 <= g.cells[LIQ_LAYER[f]][y][x] <= FULL


def liq_total(g: Layers, x: int, y: int) -> int:
    return sum(liq(g, f, x, y) for f in STACK)


def surface(g: Layers, f: int, x: int, y: int) -> int:
    """The height in its cell of the top of liquid f's layer: the units of f and of every
    heavier liquid (f = oil: the cell's total, the *top* surface)."""
    return sum(liq(g, e, x, y) for e in STACK if dens(e) >= dens(f))


def just_under(g: Layers, f: int, x: int, y: int) -> int:
    """The liquid of the unit just under surface f here: the lightest one present among f and
    the heavier ones."""
    present = [e for e in STACK if dens(e) >= dens(f) and liq(g, e, x, y) > 0]
    return present[-1]


def just_above(g: Layers, f: int, x: int, y: int) -> int:
    """The liquid of the unit just above surface f in a cell: the heaviest one present that is
    lighter than f, or the cell's air."""
    present = [e for e in STACK if dens(e) < dens(f) and liq(g, e, x, y) > 0]
    return present[0] if present else AIR_LIQ


def liquid_prefers_right(g: Layers, x: int, y: int, purpose: int) -> bool:
    f = g.cells[L_FLAGS][y][x]
    if f & 1:
        return bool(f & 2)
    return hash5(g.seed, g.tick, x, y, purpose) & 1 == 1


def viscous_wait(g: Layers, x: int, y: int, slowest: int) -> bool:
    """A move of viscosity n waits n-1 turns: True (and the counter counts) while waiting."""
    if slowest <= 1:
        return False
    f = g.cells[L_FLAGS][y][x]
    wait = (f >> WAIT_SHIFT) & 3
    if wait < slowest - 1:
        g.cells[L_FLAGS][y][x] = (f & ~WAIT_BITS) | ((wait + 1) << WAIT_SHIFT)
        return True
    return False


def liquid_plateau_hole(g: Layers, f: int, x: int, y: int, step: int, received: set):
    """The level rules' plateau walk for surface f (water's, generalised): from the neighbour,
    which must be at v-1, across cells at v-1 to a hole -- a cell at <= v-2, or one at v-1
    that *drains* (the cell below is open and its surface f is under 8: it has room or holds
    a lighter liquid).  Stops at rock or the border, a higher cell, a cell that received
    liquid this tick."""
    v = surface(g, f, x, y)
    k = x + step
    if not g.is_open(k, y) or surface(g, f, k, y) != v - 1:
        return None
    while g.is_open(k, y):
        here = surface(g, f, k, y)
        if here <= v - 2:
            return k
        if here != v - 1 or (k, y) in received:
            return None
        if g.is_open(k, y + 1) and surface(g, f, k, y + 1) < FULL:
            return k
        k += step
    return None


def swap_one(g: Layers, f: int, x: int, y: int, h: int, go_right: bool, received: set) -> None:
    """One unit of surface f goes from (x, y) to (h, y): the unit just under the surface here
    trades places with the unit just above it there (or its air), after the viscosity wait of
    the slower of the two."""
    cu = just_under(g, f, x, y)
    cp = just_above(g, f, h, y)
    if viscous_wait(g, x, y, max(visc(cu), visc(cp))):
        return
    t = liq_total(g, x, y)
    add_liq(g, cu, x, y, -1)
    add_liq(g, cu, h, y, 1)
    if cp != AIR_LIQ:
        add_liq(g, cp, h, y, -1)
        add_liq(g, cp, x, y, 1)
    flag = FLOW_RIGHT if go_right else FLOW_LEFT
    g.cells[L_FLAGS][y][x] = flag if (cp != AIR_LIQ or t > 1) else NO_FLAG
    g.cells[L_FLAGS][y][h] = flag
    received.add((h, y))


def spread_top(g: Layers, x: int, y: int, left, right, need: int, received: set) -> None:
    """The top surface's gradient move: water.py's step 3 with the cell's total as its level,
    moving only the top (lightest) liquid, at most all of it."""
    cu = just_under(g, _M.OIL, x, y)
    slow = visc(cu)
    if viscous_wait(g, x, y, slow):
        return
    f0 = g.cells[L_FLAGS][y][x]
    if slow > 1:
        f0 &= ~WAIT_BITS  # the wait is over
    amt = liq(g, cu, x, y)
    v = liq_total(g, x, y)
    can_l = left is not None and v - left >= need
    can_r = right is not None and v - right >= need
    gl = gr = 0
    if can_l != can_r:
        d = v - (left if can_l else right)
        n = min((d + 1) // 2 if need == 1 else d // 2, amt)
        if can_l:
            gl = n
        else:
            gr = n
    else:
        while gl + gr < amt:
            here, lv, rv = v - gl - gr, left + gl, right + gr
            ok_l, ok_r = here - lv >= need, here - rv >= need
            if ok_l and ok_r:
                if lv == rv:
                    ok_l = not liquid_prefers_right(g, x, y, LIQ_PURPOSE_TIE)
                else:
                    ok_l = lv < rv
                ok_r = not ok_l
            if ok_l:
                gl += 1
            elif ok_r:
                gr += 1
            else:
                break
    add_liq(g, cu, x, y, -(gl + gr))
    if gl:
        add_liq(g, cu, x - 1, y, gl)
        g.cells[L_FLAGS][y][x - 1] = FLOW_LEFT
        received.add((x - 1, y))
    if gr:
        add_liq(g, cu, x + 1, y, gr)
        g.cells[L_FLAGS][y][x + 1] = FLOW_RIGHT
        received.add((x + 1, y))
    if liq_total(g, x, y) == 0:
        g.cells[L_FLAGS][y][x] = NO_FLAG
    elif gl and not gr:
        g.cells[L_FLAGS][y][x] = FLOW_LEFT
    elif gr and not gl:
        g.cells[L_FLAGS][y][x] = FLOW_RIGHT
    elif slow > 1:
        g.cells[L_FLAGS][y][x] = f0


def liquid_cell(g: Layers, x: int, y: int, classic: bool, received: set) -> None:
    """One cell's turn (liquids.py's model, in its order): fall or pour heaviest first into
    room below; else (below full) the density exchange; else the surfaces sideways, the top
    first, then the water surface, then the lava surface -- the first that moves or waits ends
    the turn."""
    c = g.cells
    below_open = g.is_open(x, y + 1)
    if below_open and liq_total(g, x, y + 1) < FULL:
        room = FULL - liq_total(g, x, y + 1)
        if liq_total(g, x, y) <= room:
            if liq_total(g, x, y + 1) == 0:
                c[L_FLAGS][y + 1][x] = c[L_FLAGS][y][x]  # a falling body keeps its direction
            for f in STACK:
                n = liq(g, f, x, y)
                add_liq(g, f, x, y + 1, n)
                add_liq(g, f, x, y, -n)
            c[L_FLAGS][y][x] = NO_FLAG
            return
        for f in STACK:  # heaviest first, as much as fits
            n = min(liq(g, f, x, y), room)
            add_liq(g, f, x, y + 1, n)
            add_liq(g, f, x, y, -n)
            room -= n
    if below_open and liq_total(g, x, y + 1) == FULL and (x, y + 1) not in received:
        heavy = [f for f in STACK if liq(g, f, x, y) > 0][0]  # the bottom of this stack
        light = [f for f in STACK if liq(g, f, x, y + 1) > 0][-1]  # the top of the one below
        if dens(heavy) > dens(light):
            k = min(liq(g, heavy, x, y), liq(g, light, x, y + 1))
            add_liq(g, heavy, x, y, -k)
            add_liq(g, light, x, y, k)
            add_liq(g, light, x, y + 1, -k)
            add_liq(g, heavy, x, y + 1, k)
            received.add((x, y))  # risen units: the row above leaves them this tick
            return
    need = 1 if classic else 2
    for f, purpose in ((_M.OIL, LIQ_PURPOSE_TIE), (_M.WATER, LIQ_PURPOSE_IFACE + 1),
                       (_M.LAVA, LIQ_PURPOSE_IFACE)):
        v = surface(g, f, x, y)
        if v == 0:
            return
        left = surface(g, f, x - 1, y) if g.is_open(x - 1, y) else None
        right = surface(g, f, x + 1, y) if g.is_open(x + 1, y) else None
        can_l = left is not None and v - left >= need
        can_r = right is not None and v - right >= need
        if not can_l and not can_r:
            if classic:
                continue
            hole_l = liquid_plateau_hole(g, f, x, y, -1, received)
            hole_r = liquid_plateau_hole(g, f, x, y, 1, received)
            if hole_l is None and hole_r is None:
                continue
            if hole_l is not None and hole_r is not None:
                go_right = liquid_prefers_right(g, x, y, purpose)
            else:
                go_right = hole_r is not None
            swap_one(g, f, x, y, hole_r if go_right else hole_l, go_right, received)
            return
        if f == _M.OIL:
            spread_top(g, x, y, left, right, need, received)
            return
        if can_l and can_r:  # an interface: one unit pair to the lower side
            go_right = right < left if left != right else liquid_prefers_right(g, x, y, purpose)
        else:
            go_right = can_r
        swap_one(g, f, x, y, x + 1 if go_right else x - 1, go_right, received)
        return


# ------------------------------------- pressure for every liquid (pressure_liquids.py)
def heavier_units(g: Layers, f: int, x: int, y: int) -> int:
    return sum(liq(g, e, x, y) for e in STACK if dens(e) > dens(f))


def lighter_only(g: Layers, f: int, x: int, y: int) -> bool:
    return all(liq(g, e, x, y) == 0 for e in STACK if dens(e) >= dens(f))


def head(g: Layers, f: int, x: int, y: int):
    """(P, column cells top row, room at the column's top) of liquid f's surface in (x, y):
    P = d_f * S + W (pressure_liquids.py): S the surface's height in units above the floor,
    W the density-weighted units lighter than f stacked above it in its column."""
    S = FULL * (g.height - 1 - y) + heavier_units(g, f, x, y) + liq(g, f, x, y)
    W = 0
    yy = y
    while True:
        W += sum(dens(e) * liq(g, e, x, yy) for e in STACK if dens(e) < dens(f))
        if liq_total(g, x, yy) < FULL:
            return dens(f) * S + W, yy, FULL - liq_total(g, x, yy)
        if not g.is_open(x, yy - 1) or not lighter_only(g, f, x, yy - 1):
            return dens(f) * S + W, yy, 0
        yy -= 1


def resettle(g: Layers, f: int, x: int, y0: int, ytop: int, new_amount: int) -> None:
    """Cell (x, y0) gets ``new_amount`` of f; the units lighter than f in cells y0..ytop keep
    their order and are packed back from the new surface up (8 a cell).  A cell that held
    liquid and has none left loses its flags."""
    had = {yy: liq_total(g, x, yy) for yy in range(ytop, y0 + 1)}
    seq = []
    for yy in range(y0, ytop - 1, -1):
        for e in STACK:
            if dens(e) < dens(f):
                seq.extend([e] * liq(g, e, x, yy))
                g.cells[LIQ_LAYER[e]][yy][x] = 0
    g.cells[LIQ_LAYER[f]][y0][x] = new_amount
    yy = y0
    room = FULL - liq_total(g, x, y0)
    for e in seq:
        if room == 0:
            yy -= 1
            room = FULL
        add_liq(g, e, x, yy, 1)
        room -= 1
    for yy, before in had.items():
        if before > 0 and liq_total(g, x, yy) == 0:
            g.cells[L_FLAGS][yy][x] = NO_FLAG


def pressure_candidates(g: Layers, f: int) -> list:
    """For each body of liquid f that is not falling, in order of its first cell: (best
    source, best target), each (P, (x, y)) or None -- see ``pressure_liquids_pass``."""
    h, w = g.height, g.width
    d = dens(f)
    full = lambda x, y: g.inside(x, y) and liq(g, f, x, y) == FULL  # noqa: E731
    seen = set()
    bodies = []
    for y0 in range(h):
        for x0 in range(w):
            if not full(x0, y0) or (x0, y0) in seen:
                continue
            seen.add((x0, y0))
            cells, queue = [], deque([(x0, y0)])
            while queue:
                x, y = queue.popleft()
                cells.append((x, y))
                for nx, ny in ((x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)):
                    if full(nx, ny) and (nx, ny) not in seen:
                        seen.add((nx, ny))
                        queue.append((nx, ny))
            bodies.append(set(cells))
    out = []
    for cellset in bodies:
        runs = []
        for x, y in sorted(cellset, key=lambda c: (c[1], c[0])):
            if (x - 1, y) not in cellset:
                x1 = x
                while (x1 + 1, y) in cellset:
                    x1 += 1
                runs.append((y, x, x1))
        if any(g.is_open(x, y + 1) and (liq_total(g, x, y + 1) < FULL or any(
                liq(g, e, x, y + 1) > 0 for e in STACK if dens(e) < d))
               for (y, x0, x1) in runs for x in range(x0, x1 + 1)):
            continue  # falling, or about to exchange with a lighter liquid below
        src = tgt = None  # (P, (x, y))
        for y, x0, x1 in runs:
            for x in range(x0, x1 + 1):
                if not g.is_open(x, y - 1):
                    cand = (d * (FULL * (h - 1 - y) + FULL), (x, y))
                    if src is None or cand[0] > src[0]:
                        src = cand
                    continue
                if liq(g, f, x, y - 1) == FULL:
                    continue
                p_above, _, room = head(g, f, x, y - 1)
                if liq(g, f, x, y - 1) > 0:
                    cand = (p_above, (x, y - 1))
                elif heavier_units(g, f, x, y - 1) == 0:
                    cand = (p_above, (x, y))  # this cell's top, under the column above
                else:
                    cand = (d * (FULL * (h - 1 - y) + FULL), (x, y))
                if src is None or cand[0] > src[0]:
                    src = cand
                fits = heavier_units(g, f, x, y - 1) + liq(g, f, x, y - 1) < FULL
                if fits and room > 0 and (tgt is None or p_above < tgt[0]):
                    tgt = (p_above, (x, y - 1))
            for xs in (x0 - 1, x1 + 1):
                if not g.is_open(xs, y):
                    continue
                if heavier_units(g, f, xs, y) + liq(g, f, xs, y) >= FULL:
                    continue
                p_side, _, room = head(g, f, xs, y)
                if room > 0 and (tgt is None or p_side < tgt[0]):
                    tgt = (p_side, (xs, y))
        out.append((src, tgt))
    return out


def pressure_liquids_pass(g: Layers) -> None:
    """The pressure ruleset's pass for every liquid (simulation/pressure_liquids.py), lava
    first, then water, then oil.  For liquid f: bodies are 4-connected cells full of f, in
    order of their first cell (row-major); a body with an open cell under it that has room or
    holds a lighter liquid is skipped.  Runs in row-major order; for each run, the cells above
    it in x order (above a body cell: the cell over it if it holds 1..7 of f -- source and
    target -- else the body cell is the source, with the column of the cell above unless that
    holds a heavier liquid, and the cell above, if open, a target), then the cells left and
    right of the run (targets).  A target needs room for f under its lighter liquids and room
    at its column's top.  Source: first highest P; target: first lowest P.  Then, body by body,
    re-read: D = P_s - P_t > d_f moves m = max(1, D // (2 d_f v_f)) units (at most the source's
    f, the target's room, 8), the columns settling and rising with them, unless they share a
    cell."""
    for f in STACK:
        d = dens(f)
        plans = [(src[1], tgt[1]) for src, tgt in pressure_candidates(g, f)
                 if src is not None and tgt is not None and src[0] - tgt[0] > d]
        for (sx, sy), (tx, ty) in plans:
            ls, lt = liq(g, f, sx, sy), liq(g, f, tx, ty)
            ht = heavier_units(g, f, tx, ty)
            if ls == 0 or ht + lt >= FULL:
                continue
            ps, stop, _ = head(g, f, sx, sy)
            pt, ttop, troom = head(g, f, tx, ty)
            if troom == 0 or (sx == tx and stop <= ty and ttop <= sy):
                continue
            D = ps - pt
            if D <= d:
                continue
            m = min(max(1, D // (2 * d * visc(f))), ls, FULL - ht - lt, troom, FULL)
            resettle(g, f, sx, sy, stop, ls - m)
            resettle(g, f, tx, ty, ttop, lt + m)


def liquids_tick(g: Layers, rules: str) -> None:
    """One liquids tick in place (the pressure pass first under ``pressure``): rows bottom-up,
    each left-to-right when (row + tick) is even, else right-to-left; every cell holding liquid
    that has not received any this tick in its own row gets its turn."""
    if rules == "pressure":
        pressure_liquids_pass(g)
    received: set = set()
    for y in range(g.height - 1, -1, -1):
        xs = range(g.width)
        if (y + g.tick) % 2 == 1:
            xs = reversed(xs)
        for x in xs:
            if liq_total(g, x, y) > 0 and (x, y) not in received:
                liquid_cell(g, x, y, rules == "classic", received)
    g.tick += 1


# ------------------------------------------------------- fire and lava (simulation/fire.py)
# Buffered: every decision reads the world as it was at the start of the pass (a deep copy
# here), then each cell is rewritten from its own start values and those decisions.
FIRE_PURPOSE_IGNITE = 40  # + direction: 0 the cell itself, 1 up, 2 right, 3 down, 4 left
FLUID_BURN = 1  # timer of a fire lit on oil or gas alone
DRY_KEEP = 0xFF & ~(3 | WAIT_BITS)  # flags a cell keeps when its last liquid is gone


def fire_tick(g: Layers, ledger) -> None:
    """One tick of fire and lava in place (rules in simulation/fire.py's docstring):

    "touches X" = X in the cell itself or in an open 4-neighbour.  For each cell C (start state):
    - lava + water: C holds lava and touches water: C holds only lava (no water, oil, steam,
      gas) -> ROCK, its lava destroyed, timer and flags 0; else one lava unit is destroyed;
    - boiling: C holds water, touches lava or a fire water puts out (C burning, or a 4-neighbour
      fire holding no oil and no gas), and its gases total < 8: one water unit -> one steam;
    - fire: C is FIRE: out (air, timer 0) if it holds water, or holds no oil and no gas and
      touches water; else it eats a unit of gas (first) or oil, its timer counts down (held at 1
      on a tick it ate), out at 0; a timer of 0 (a torch) never counts down;
    - ignition: C (not FIRE, no water) is wood or moss or holds oil or gas: chance = the largest
      of FUEL[mat], FLAMMABLE[oil] (if oil), FLAMMABLE[gas] (if gas); one roll per source
      touching it (lava in C: k = 0; an open 4-neighbour in direction k holding lava or burning);
      any roll < chance -> FIRE, timer BURN[mat] or FLUID_BURN;
    - gas chain: open cells holding gas and no water, connected through such cells to one
      burning gas this tick (a fire holding gas, or an ignited cell holding gas) ignite too.
    Priority: rock, else boiling and then fire or ignition.
    """
    start = [[row[:] for row in layer] for layer in g.cells]
    h, w = g.height, g.width
    S = lambda k, x, y: start[k][y][x]  # noqa: E731
    solid = lambda x, y: bool(_M.MATERIALS["solid"][start[L_MAT][y][x]])  # noqa: E731
    dirs = [(0, 0), (0, -1), (1, 0), (0, 1), (-1, 0)]  # k = 0 self, 1 up, 2 right, 3 down, 4 left

    def touching(x, y):
        """(k, nx, ny): the cell itself and its open 4-neighbours."""
        out = []
        for k, (dx, dy) in enumerate(dirs):
            nx, ny = x + dx, y + dy
            if 0 <= nx < w and 0 <= ny < h and (k == 0 or not solid(nx, ny)):
                out.append((k, nx, ny))
        return out

    def touches(x, y, layer):
        return any(S(layer, nx, ny) > 0 for _, nx, ny in touching(x, y))

    ignite = [[False] * w for _ in range(h)]
    for y in range(h):
        for x in range(w):
            m = S(L_MAT, x, y)
            if m == _M.FIRE or S(L_WATER, x, y) > 0:
                continue
            chance = int(_M.FUEL[m])
            if S(L_OIL, x, y) > 0:
                chance = max(chance, int(_M.FLAMMABLE[_M.OIL]))
            if S(L_GAS, x, y) > 0:
                chance = max(chance, int(_M.FLAMMABLE[_M.GAS]))
            if chance == 0:
                continue
            for k, nx, ny in touching(x, y):
                source = S(L_LAVA, nx, ny) > 0 or (k > 0 and S(L_MAT, nx, ny) == _M.FIRE)
                roll = hash5(g.seed, g.tick, x, y, FIRE_PURPOSE_IGNITE + k) & 255
                if source and roll < chance:
                    ignite[y][x] = True
    # the gas chain: a flood over the start state
    chain = lambda x, y: (not solid(x, y) and S(L_GAS, x, y) > 0  # noqa: E731
                          and S(L_WATER, x, y) == 0)
    queue = deque((x, y) for y in range(h) for x in range(w)
                  if chain(x, y) and (S(L_MAT, x, y) == _M.FIRE or ignite[y][x]))
    reached = set(queue)
    while queue:
        x, y = queue.popleft()
        for k, nx, ny in touching(x, y):
            if k > 0 and chain(nx, ny) and (nx, ny) not in reached:
                reached.add((nx, ny))
                queue.append((nx, ny))
    for x, y in reached:
        if S(L_MAT, x, y) != _M.FIRE:
            ignite[y][x] = True
    c = g.cells
    for y in range(h):
        for x in range(w):
            m = S(L_MAT, x, y)
            wat, oil, lav = S(L_WATER, x, y), S(L_OIL, x, y), S(L_LAVA, x, y)
            stm, gas, tmr = S(L_STEAM, x, y), S(L_GAS, x, y), S(L_TIMER, x, y)
            t_water = touches(x, y, L_WATER)
            t_lava = touches(x, y, L_LAVA)
            douse = m == _M.FIRE or any(
                S(L_MAT, nx, ny) == _M.FIRE and S(L_OIL, nx, ny) == 0 and S(L_GAS, nx, ny) == 0
                for k, nx, ny in touching(x, y) if k > 0)
            wat0, oil0, lav0 = wat, oil, lav
            if lav > 0 and t_water:
                if wat == 0 and oil == 0 and stm == 0 and gas == 0:
                    ledger[_M.LAVA][1] += lav
                    c[L_LAVA][y][x] = 0
                    c[L_MAT][y][x] = _M.ROCK
                    c[L_TIMER][y][x] = 0
                    c[L_FLAGS][y][x] = 0
                    continue
                lav -= 1
                ledger[_M.LAVA][1] += 1
            if wat > 0 and (t_lava or douse) and stm + gas < FULL:
                wat -= 1
                stm += 1
                ledger[_M.WATER][1] += 1
                ledger[_M.STEAM][0] += 1
            if m == _M.FIRE:
                if wat0 > 0 or (oil == 0 and gas == 0 and t_water):
                    m, tmr = _M.AIR, 0
                else:
                    ate = False
                    if gas > 0:
                        gas -= 1
                        ledger[_M.GAS][1] += 1
                        ate = True
                    elif oil > 0:
                        oil -= 1
                        ledger[_M.OIL][1] += 1
                        ate = True
                    if tmr > 0:
                        tmr -= 1
                        if ate and tmr == 0:
                            tmr = 1
                        if tmr == 0:
                            m = _M.AIR
            elif ignite[y][x]:
                tmr = int(_M.BURN[m]) or FLUID_BURN
                m = _M.FIRE
            c[L_MAT][y][x] = m
            c[L_WATER][y][x], c[L_OIL][y][x], c[L_LAVA][y][x] = wat, oil, lav
            c[L_STEAM][y][x], c[L_GAS][y][x], c[L_TIMER][y][x] = stm, gas, tmr
            if wat + oil + lav == 0 and wat0 + oil0 + lav0 > 0:
                c[L_FLAGS][y][x] &= DRY_KEEP


# ------------------------------------------------------------- growth (simulation/growth.py)
GROW_PURPOSE = 50
GROW_CHANCE = 8  # in 1024


def growth_tick(g: Layers) -> None:
    """One tick of moss in place: a cell T becomes moss when, at the start of the tick, it is
    air holding no liquid, a 4-neighbour is rock or dirt, a cell of the 3x3 block around it
    holds water, one of its 8 neighbours is moss, and hash5(seed, tick, x, y, 50) & 1023 < 8."""
    h, w = g.height, g.width
    m0 = [row[:] for row in g.cells[L_MAT]]
    wet = [row[:] for row in g.cells[L_WATER]]
    inside = lambda x, y: 0 <= x < w and 0 <= y < h  # noqa: E731
    grow = []
    for y in range(h):
        for x in range(w):
            if m0[y][x] != _M.AIR or liq_total(g, x, y) > 0:
                continue
            four = [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)]
            eight = [(x + dx, y + dy) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dx or dy]
            if not any(inside(a, b) and m0[b][a] in (_M.ROCK, _M.DIRT) for a, b in four):
                continue
            if not any(inside(a, b) and wet[b][a] > 0 for a, b in eight):
                continue
            if not any(inside(a, b) and m0[b][a] == _M.MOSS for a, b in eight):
                continue
            if hash5(g.seed, g.tick, x, y, GROW_PURPOSE) & 1023 < GROW_CHANCE:
                grow.append((x, y))
    for x, y in grow:
        g.cells[L_MAT][y][x] = _M.MOSS


# --------------------------------------------------------------- the whole tick (passes.py)
def pipeline_tick(g: Layers, rules: str, ledger) -> None:
    """Every phenomenon in the pipeline's order, all at the world's tick: liquids (water, oil
    and lava: on a world of water alone these are the water rules), gases, falling solids, fire
    and lava, growth.  Every pass runs every tick -- a pass with nothing to act on changes
    nothing, which is what lets the engine switch passes off."""
    t = g.tick
    liquids_tick(g, rules)
    g.tick = t
    gas_tick(g, ledger)
    g.tick = t
    granular_tick(g)
    g.tick = t
    fire_tick(g, ledger)
    growth_tick(g)
    g.tick = t + 1
