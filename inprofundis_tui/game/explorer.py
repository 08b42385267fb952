"""The explorer game's rules: actions, turns, gravity, hazards, treasure, depths.

Textual-free and deterministic: a game is a pure function of (its first world, seed, the list
of actions).  Cosmetic randomness never lives here.

The player is a cell of the world (material PLAYER): fluids flow around it, falling sand and
boulders stop on it (``Simulator.hits``).  Moving the player *swaps* its cell with the target:
the target's fluids, flags and timer go into the cell it leaves, so every unit of fluid is kept.

A turn: each action (moving, digging, waiting) takes one or more turns; each turn runs
``TICKS_PER_TURN`` world ticks, and before every tick gravity pulls an unsupported player down
one cell (the player falls as fast as water does).  After the ticks, the hazards of the
player's surroundings act: water or gas over the head uses breath, fire and lava burn, a
long fall hurts on landing, falling solids crush.

Choices (written here, kept stable):
- Rock is never dug (SPEC 3: rock is never destroyed); dirt, sand, moss and wood are, and what
  is dug is carried.  Dirt and sand take one turn, wood two.  Moss is open: walking into it
  takes it.
- Walking into a solid cell climbs it when it is a one-cell step (the cells above the player
  and above the step are open), else digs it if it is diggable, else pushes a boulder into an
  empty cell beyond it (Boulder Dash), else is refused and takes no turn.
- Climbing walls: up into an open cell beside a solid cell (left or right of the player or of
  the cell above) climbs; down into an open cell with a wall beside it climbs down.  The player
  then clings (no gravity) while a wall is beside it, until it steps sideways or down where
  there is nothing to hold (letting go).  Stepping sideways off a ledge higher than a safe
  fall, the player holds on to its edge instead of falling.  Caves have shafts and drops,
  and a game needs a way up and down them.
- Swimming: next to or under deep liquid (>= SWIM_LEVEL units in a cell beside, above or
  below the player) the player floats (no gravity) and moves up, down and sideways.
- Stepping into lava or fire needs a confirmation (the action with a trailing ``!``).
- The game is won by taking the exit of depth ``win_depth``.
"""

from __future__ import annotations

import hashlib
import json

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.world import LIQUID_LAYERS, GAS_LAYERS, World
from inprofundis_tui.game import depths
from inprofundis_tui.game.messages import MessageLog
from inprofundis_tui.game.player import MAX_BREATH, MAX_HP, Player
from inprofundis_tui.game.sight import light_radius, visible_cells
from inprofundis_tui.generation.movement import (  # noqa: F401 (re-exported)
    GAS_CHOKE, HEAD_WET, SAFE_FALL, SWIM_LEVEL, TICKS_PER_TURN)

#: Version of the rules: a recording or save made by other rules is refused.
RULES_VERSION = 4  # 2: climbing walls (up beside a solid cell, clinging until let go);
#: 3: a fall that ends on a turn's last pull lands that turn (its count no longer carries over);
#: 4: resting does not wait for "wet" to wear off (beside deep water it never does)
# TICKS_PER_TURN, SWIM_LEVEL, HEAD_WET, GAS_CHOKE, SAFE_FALL: generation.movement (imported
# above), shared with the walker that generation guarantees every cave's exit for and travel
# plans with.
REST_MAX = 50  # turns "rest" runs when nothing needs recovering
WIN_DEPTH = 5
DEFAULT_SIZE = (160, 60)
DIG_TURNS = {M.DIRT: 1, M.SAND: 1, M.MOSS: 1, M.WOOD: 2}
CRUSH_DAMAGE = {M.BOULDER: 8, M.SAND: 2}

DIRS = {"left": (-1, 0), "right": (1, 0), "up": (0, -1), "down": (0, 1)}
ACTIONS = (
    tuple(DIRS) + tuple(d + "!" for d in DIRS) + tuple("dig_" + d for d in DIRS)
    + ("wait", "rest", "descend", "quit")
)

MAT_NAMES = [str(n) for n in M.MATERIALS["name"]]
_LIQ = list(LIQUID_LAYERS)
_GAS = list(GAS_LAYERS)
_LAVA = M.FLUID_NAMES.index("lava")


class GameError(ValueError):
    """An action the game does not know, or a state that cannot be built."""


class Game:
    """One game: the world of the current depth, its simulator, the player and the score."""

    def __init__(self, seed: int, world: World | None = None, size=DEFAULT_SIZE, depth: int = 1,
                 rules: str | None = None, engine: str = "numba", win_depth: int = WIN_DEPTH,
                 name: str = "", generated: bool = False):
        self.seed = int(seed)
        self.size = (int(size[0]), int(size[1]))
        self.rules = rules
        self.engine = engine
        self.win_depth = int(win_depth)
        self.name = name or f"cave {seed}"
        self.depth = int(depth)
        self.turn = 0
        self.score = 0
        self.outcome = "alive"
        self.log = MessageLog()
        self.inputs: list[str] = []
        self.treasure: dict[tuple[int, int], int] = {}
        self.player = Player(0, 0)
        self.sim = None
        self.world: World = None  # type: ignore[assignment]
        self.start = self.exit = None
        #: The first depth's level text when the game was started on a given world (a
        #: recording or save carries it; generated depths are rebuilt from the seed).
        self.level_text = None
        if world is not None and not generated:  # generated: rebuilt from the seed
            from inprofundis_tui.core.levelfile import format_level

            self.level_text = format_level(world)
        self._enter(world if world is not None else depths.cave_for_depth(seed, depth, self.size))
        self.say("Welcome to the cave. Press ? for help; > on the exit goes deeper.")

    # ------------------------------------------------------------------ building
    def _enter(self, world: World) -> None:
        """Make ``world`` the current depth: place the player at its start, lay treasure."""
        from inprofundis_tui.simulation.engine import DEFAULT_RULES, Simulator

        self.world = world
        self.sim = Simulator(world, rules=self.rules or DEFAULT_RULES, engine=self.engine)
        start = world.start or _first_open(world)
        if start is None:
            raise GameError("the level has no open cell to start in")
        self.start, self.exit = start, world.exit
        x, y = start
        _displace_fluids(world, x, y)
        world.mat[y, x] = M.PLAYER
        world.start = None  # the player is drawn from its cell; no start marker any more
        keep = self.player
        self.player = Player(x, y, keep.hp, keep.breath, 0, keep.inventory, {}, keep.cause)
        avoid = [start] + ([world.exit] if world.exit else [])
        self.treasure = depths.place_treasure(world, self.seed, self.depth, avoid)
        self._invalidate()

    def _invalidate(self, x0: int = 0, y0: int = 0, x1: int | None = None,
                    y1: int | None = None) -> None:
        """Tell the simulator which cells the game wrote outside its kernels, [x0, x1) x
        [y0, y1) (no arguments: the whole world), so sleeping water near them wakes and the
        rest keeps sleeping (``Simulator.invalidate``; tests compare with its always-awake
        oracle)."""
        inv = getattr(self.sim, "invalidate", None)
        if inv is not None:
            inv(x0, y0, x1, y1)

    def _invalidate_cells(self, *cells: tuple[int, int]) -> None:
        xs = [c[0] for c in cells]
        ys = [c[1] for c in cells]
        self._invalidate(min(xs), min(ys), max(xs) + 1, max(ys) + 1)

    # ------------------------------------------------------------------ facts
    @property
    def alive(self) -> bool:
        return self.outcome == "alive"

    @property
    def over(self) -> bool:
        return self.outcome != "alive"

    def cell(self, x: int, y: int) -> int:
        """Material at (x, y); ROCK outside the world (its implicit solid border)."""
        w = self.world
        if 0 <= x < w.width and 0 <= y < w.height:
            return int(w.mat[y, x])
        return M.ROCK

    def is_open(self, x: int, y: int) -> bool:
        return not bool(M.SOLID[self.cell(x, y)])

    def liquid(self, x: int, y: int) -> int:
        c = self.world.cells
        if 0 <= x < c.shape[2] and 0 <= y < c.shape[1]:
            return sum(int(c[i, y, x]) for i in _LIQ)  # plain reads: many calls per turn
        return 0

    def gas(self, x: int, y: int) -> int:
        c = self.world.cells
        if 0 <= x < c.shape[2] and 0 <= y < c.shape[1]:
            return sum(int(c[i, y, x]) for i in _GAS)
        return 0

    def lava(self, x: int, y: int) -> int:
        w = self.world
        if 0 <= x < w.width and 0 <= y < w.height:
            return int(w.fluid(_LAVA)[y, x])
        return 0

    def swimming(self) -> bool:
        x, y = self.player.pos
        return max(self.liquid(x - 1, y), self.liquid(x + 1, y), self.liquid(x, y - 1),
                   self.liquid(x, y + 1)) >= SWIM_LEVEL

    def wall_beside(self, x: int, y: int) -> bool:
        """A wall to climb: a solid cell beside (x, y)."""
        return not self.is_open(x - 1, y) or not self.is_open(x + 1, y)

    def can_hold(self, x: int, y: int) -> bool:
        """Something to hang on to: a wall beside (x, y), or a ledge's corner just below it."""
        return (self.wall_beside(x, y) or not self.is_open(x - 1, y + 1)
                or not self.is_open(x + 1, y + 1))

    def drop(self, x: int, y: int) -> int:
        """Open cells straight below (x, y): how far a fall from there would go."""
        n = 0
        while self.is_open(x, y + n + 1) and n <= self.world.height:
            n += 1
        return n

    def supported(self) -> bool:
        x, y = self.player.pos
        return not self.is_open(x, y + 1)

    def submerged(self) -> bool:
        x, y = self.player.pos
        if self.is_open(x, y - 1):
            return self.liquid(x, y - 1) >= HEAD_WET
        return min(self.liquid(x - 1, y), self.liquid(x + 1, y)) >= M.CAPACITY

    def choking(self) -> bool:
        x, y = self.player.pos
        return max(self.gas(x, y - 1), self.gas(x - 1, y), self.gas(x + 1, y)) >= GAS_CHOKE

    def deadly(self, x: int, y: int) -> str:
        """Why stepping into (x, y) would be deadly ('' if it would not)."""
        if self.lava(x, y):
            return "lava"
        if self.cell(x, y) == M.FIRE:
            return "fire"
        return ""

    def underfoot(self) -> str:
        """One line about the player's cell and what is under it."""
        x, y = self.player.pos
        if self.is_open(x, y + 1):
            below = "nothing (swimming)" if self.swimming() else "nothing (falling)"
        else:
            below = MAT_NAMES[self.cell(x, y + 1)]
        bits = [f"on {below}"]
        wet = max(self.liquid(x - 1, y), self.liquid(x + 1, y), self.liquid(x, y - 1))
        if wet:
            bits.append(f"liquid {wet}/8 around")
        g = max(self.gas(x, y - 1), self.gas(x - 1, y), self.gas(x + 1, y))
        if g:
            bits.append(f"gas {g}/8")
        heat = self._heat()
        if heat:
            bits.append(f"heat: {heat}")
        if (x, y) == self.exit:
            bits.append("the exit is here (>)")
        return ", ".join(bits)

    def _water_near(self) -> int:
        x, y = self.player.pos
        w = self.world
        best = 0
        for dx, dy in ((0, -1), (-1, 0), (1, 0), (0, 1)):
            cx, cy = x + dx, y + dy
            if 0 <= cx < w.width and 0 <= cy < w.height:
                best = max(best, int(w.water[cy, cx]))
        return best

    def _heat(self) -> str:
        x, y = self.player.pos
        for dx, dy in ((0, -1), (-1, 0), (1, 0), (0, 1)):
            if self.lava(x + dx, y + dy):
                return "lava"
        for dx, dy in ((0, -1), (-1, 0), (1, 0), (0, 1)):
            if self.cell(x + dx, y + dy) == M.FIRE:
                return "fire"
        return ""

    def visible(self) -> np.ndarray:
        return visible_cells(self.world, self.player.x, self.player.y, light_radius(self.depth))

    def sights(self, seen: np.ndarray | None = None, limit: int = 8) -> list[tuple[int, str, int, int]]:
        """What is visible, nearest first: (distance, what, dx, dy) -- hazards, treasure, exit."""
        if seen is None:
            seen = self.visible()
        px, py = self.player.pos
        w = self.world
        found: list[tuple[int, str, int, int]] = []
        kinds = {
            "lava": w.fluid(_LAVA) > 0,
            "fire": w.mat == M.FIRE,
            "gas": w.cells[_GAS].sum(axis=0) >= GAS_CHOKE,
            "boulder": w.mat == M.BOULDER,
            "deep water": w.water >= HEAD_WET,
        }
        for what, mask in kinds.items():
            ys, xs = np.nonzero(mask & seen)
            if len(xs):
                d = np.abs(xs - px) + np.abs(ys - py)
                i = int(np.argmin(d))
                found.append((int(d[i]), what, int(xs[i]) - px, int(ys[i]) - py))
        for (tx, ty), _v in self.treasure.items():
            if seen[ty, tx]:
                found.append((abs(tx - px) + abs(ty - py), "treasure", tx - px, ty - py))
        if self.exit is not None and seen[self.exit[1], self.exit[0]]:
            ex, ey = self.exit
            found.append((abs(ex - px) + abs(ey - py), "exit", ex - px, ey - py))
        found.sort()
        return found[:limit]

    def dangers(self) -> set[str]:
        """Hazard kinds in sight plus threats to the player itself (resting stops on a new one)."""
        seen = self.visible()
        out = {what for _d, what, _x, _y in self.sights(seen, limit=99)
               if what in ("lava", "fire", "gas", "boulder")}
        if self.submerged():
            out.add("under water")
        if self.choking():
            out.add("in gas")
        if self._heat():
            out.add("heat")
        if not self.supported() and not self.swimming():
            out.add("falling")
        return out

    # ------------------------------------------------------------------ messages
    def say(self, text: str, danger: bool = False) -> None:
        self.log.add(text, self.turn, danger)

    # ------------------------------------------------------------------ actions
    def act(self, action: str) -> str:
        """Do one action; returns '' or, for a deadly step not confirmed, the question to ask.

        Every action is appended to ``inputs`` (a refused one changes nothing, so replays of the
        same inputs give the same game)."""
        if action not in ACTIONS:
            raise GameError(f"unknown action {action!r}")
        if self.over:
            return ""
        self.inputs.append(action)
        if action == "quit":
            self.outcome = "quit"
            return ""
        if action == "wait":
            self._turns(1)
            return ""
        if action == "rest":
            self._rest()
            return ""
        if action == "descend":
            self._descend()
            return ""
        confirmed = action.endswith("!")
        name = action.rstrip("!")
        if name.startswith("dig_"):
            self._dig(*DIRS[name[4:]])
            return ""
        return self._move(*DIRS[name], confirmed)

    def _move(self, dx: int, dy: int, confirmed: bool) -> str:
        p = self.player
        tx, ty = p.x + dx, p.y + dy
        if self.is_open(tx, ty):
            why = self.deadly(tx, ty)
            if why and not confirmed:
                self.inputs.pop()  # asking is not an action: the confirmed one is recorded
                return f"Really step into the {why}? (same key again, or ! to confirm)"
            if dy < 0 and not self.swimming():
                if not (self.wall_beside(p.x, p.y) or self.wall_beside(tx, ty)):
                    self.inputs.pop()  # refused: no turn, not an action
                    self.say("There is nothing to hold on to up there.")
                    return ""
                p.clinging = True
            elif dy > 0 and not self.swimming() and (self.wall_beside(tx, ty)):
                p.clinging = True  # climbing down the wall
            else:
                p.clinging = False  # sideways, or down with nothing to hold: letting go
            m = self.cell(tx, ty)
            if why == "lava":
                p.hurt(2 * MAX_HP, "burned")
                self.say("You step into the lava.", danger=True)
            if m == M.MOSS:
                p.take("moss")
                self.world.mat[ty, tx] = M.AIR
                self._invalidate_cells((tx, ty))
            elif m == M.FIRE:
                self.world.mat[ty, tx] = M.AIR
                self.world.timer[ty, tx] = 0
                self._invalidate_cells((tx, ty))
                self._ignite()
            self._swap_to(tx, ty)
            if dx and not self.swimming() and self.drop(tx, ty) > SAFE_FALL \
                    and self.can_hold(tx, ty):
                p.clinging = True  # over a deep edge, holding on (down climbs, sideways drops)
            self._turns(1)
            return ""
        m = self.cell(tx, ty)
        if dy == 0 and self.is_open(p.x, p.y - 1) and self.is_open(tx, ty - 1) \
                and 0 <= ty - 1 and (self.supported() or self.swimming() or p.clinging):
            p.clinging = False
            self._swap_to(p.x, p.y - 1)
            self._swap_to(tx, ty - 1)
            self.say(f"You climb onto the {MAT_NAMES[m]}.")
            self._turns(1)
            return ""
        if M.DIGGABLE[m]:
            self._dig(dx, dy)
            return ""
        if m == M.BOULDER and dy == 0 and self.cell(tx + dx, ty) == M.AIR \
                and self.liquid(tx + dx, ty) == 0:
            _swap_cells(self.world, (tx, ty), (tx + dx, ty))
            self._invalidate_cells((tx, ty), (tx + dx, ty))
            self._swap_to(tx, ty)
            self.say("You push the boulder.")
            self._turns(1)
            return ""
        self.inputs.pop()  # a bump into rock takes no turn and is not an action
        self.say(f"The {MAT_NAMES[m] if m != M.PLAYER else 'wall'} does not move.")
        return ""

    def _dig(self, dx: int, dy: int) -> None:
        p = self.player
        tx, ty = p.x + dx, p.y + dy
        m = self.cell(tx, ty)
        if not M.DIGGABLE[m] or not (0 <= tx < self.world.width and 0 <= ty < self.world.height):
            self.inputs.pop()  # refused: no turn, not an action
            self.say(f"You cannot dig the {MAT_NAMES[m]}.")
            return
        turns = DIG_TURNS.get(m, 1)
        self._turns(turns - 1)  # the cell gives way at the end of the last turn
        if self.over or self.cell(tx, ty) != m:
            return
        self.world.mat[ty, tx] = M.AIR
        self.world.timer[ty, tx] = 0
        self._invalidate_cells((tx, ty))
        p.take(MAT_NAMES[m])
        self.say(f"You dig the {MAT_NAMES[m]}.")
        self._turns(1)

    def _rest(self) -> None:
        p = self.player

        def harmful() -> bool:  # effects to wait out ("wet" is renewed beside deep water)
            return any(k != "wet" for k in p.effects)

        needs = p.hp < MAX_HP or p.breath < MAX_BREATH or harmful()
        before = self.dangers()
        self.say("You rest.")
        for _ in range(REST_MAX if not needs else 10 * REST_MAX):
            hp, breath, depth = p.hp, p.breath, self.depth
            self._turns(1)
            if self.over or self.depth != depth:
                return
            now = self.dangers()
            new = now - before
            if new:
                self.say(f"You stop resting: {', '.join(sorted(new))}.", danger=True)
                return
            if p.hp < hp or p.breath < breath:
                self.say("You stop resting: something is wrong.", danger=True)
                return
            if needs and p.hp >= MAX_HP and p.breath >= MAX_BREATH and not harmful():
                self.say("You feel rested.")
                return
            before = now

    def _descend(self) -> None:
        if self.player.pos != self.exit:
            self.inputs.pop()
            self.say("This cave has no exit." if self.exit is None
                     else "There is no way down here: find the exit (>).")
            return
        if self.depth >= self.win_depth:
            self.outcome = "won"
            self.score += 100 * self.depth
            self.say(f"You climb out of the deepest cave, depth {self.depth}. You win!")
            return
        self.depth += 1
        self.score += 50 * self.depth
        self._enter(depths.cave_for_depth(self.seed, self.depth, self.size))
        self.say(f"You descend to depth {self.depth}.")

    # ------------------------------------------------------------------ moving the body
    def _swap_to(self, tx: int, ty: int) -> None:
        p = self.player
        _swap_cells(self.world, (p.x, p.y), (tx, ty))
        self._invalidate_cells((p.x, p.y), (tx, ty))
        p.x, p.y = tx, ty
        self._pick_up()

    def _pick_up(self) -> None:
        p = self.player
        v = self.treasure.pop(p.pos, None)
        if v is not None:
            self.score += v
            p.take("treasure")
            self.say(f"You pick up treasure worth {v}.")

    # ------------------------------------------------------------------ time
    def _turns(self, n: int) -> None:
        for _ in range(n):
            if self.over:
                return
            self.turn += 1
            for _t in range(TICKS_PER_TURN):
                self._gravity()
                self.sim.step(1)
                self._crush(self.sim.hits)
                if self.player.hp <= 0:
                    break
            if self.player.hp > 0:
                self._landed_at_turn_end()
            self._hazards()
            if self.player.hp <= 0:
                self._die()
                return

    def _gravity(self) -> None:
        p = self.player
        if self.swimming():
            p.fall = 0
            return
        if p.clinging and self.can_hold(p.x, p.y):
            p.fall = 0
            return
        p.clinging = False
        if self.is_open(p.x, p.y + 1):
            self._swap_to(p.x, p.y + 1)
            p.fall += 1
            if self.swimming():  # landed in deep water: it breaks the fall
                p.fall = 0
            return
        self._land()

    def _land(self) -> None:
        """Feet on something: a fall ends here (and hurts past SAFE_FALL)."""
        p = self.player
        if p.fall > SAFE_FALL:
            dmg = 2 * (p.fall - SAFE_FALL)
            p.hurt(dmg, "fell")
            self.say(f"You land hard after falling {p.fall} cells (-{dmg}).", danger=True)
        p.fall = 0

    def _landed_at_turn_end(self) -> None:
        """A fall that ended on the turn's last pull lands now, so its count never carries into
        the next action (stepping off a one-cell ledge after a 4-cell fall is no 5-cell fall)."""
        p = self.player
        if p.fall and not self.swimming() and not self.is_open(p.x, p.y + 1):
            self._land()

    def _crush(self, hits) -> None:
        """Falling solids that struck the player.

        ``Simulator.hits`` holds (x, y, material) of the cell a falling solid landed on
        (``simulation/granular.py``): a hit on the player's cell is the player struck by what
        now lies just above it."""
        p = self.player
        for hx, hy, hm in hits or ():
            if (hx, hy) == p.pos:
                what = self.cell(hx, hy - 1)
                if not M.FALLS[what]:
                    what = int(hm) if M.FALLS[int(hm)] else M.BOULDER
            elif (hx, hy + 1) == p.pos and M.FALLS[int(hm)]:
                what = int(hm)  # a report naming the falling solid itself, one cell above
            else:
                continue
            dmg = CRUSH_DAMAGE.get(what, 2)
            p.hurt(dmg, "crushed")
            self.say(f"A falling {MAT_NAMES[what]} strikes you (-{dmg}).", danger=True)

    def _ignite(self) -> None:
        p = self.player
        if "wet" in p.effects:
            self.say("The flames hiss on your wet clothes.")
            return
        if "burning" not in p.effects:
            self.say("You catch fire!", danger=True)
        p.effects["burning"] = 3

    def _hazards(self) -> None:
        """What the surroundings do to the player at the end of a turn."""
        p = self.player
        # Liquids: wet puts out burning; water over the head uses breath.
        under = self.submerged()
        gas = self.choking()
        if self._water_near() >= SWIM_LEVEL:
            p.effects["wet"] = 5
            if p.effects.pop("burning", None):
                self.say("The water puts out the flames.")
        if under or gas:
            cause = "drowned" if under else "choked"
            if p.breath > 0:
                p.breath -= 1
                if p.breath == 3:
                    self.say("You are running out of breath!", danger=True)
            else:
                p.hurt(3, cause)
                self.say("You are drowning!" if under else "You are choking on the gas!",
                         danger=True)
        else:
            p.breath = min(MAX_BREATH, p.breath + 3)
        # Heat.
        heat = self._heat()
        if heat == "lava":
            p.hurt(5, "burned")
            self.say("The lava sears you!", danger=True)
            self._ignite()
        elif heat == "fire":
            p.hurt(2, "burned")
            self.say("The fire burns you!", danger=True)
            self._ignite()
        if p.effects.get("burning") and heat == "":
            p.hurt(1, "burned")
            self.say("You are burning!", danger=True)
        # Effects tick down.
        for k in list(p.effects):
            p.effects[k] -= 1
            if p.effects[k] <= 0:
                del p.effects[k]
        # Slow healing when nothing is wrong.
        if not (under or gas or heat or p.effects.get("burning")) and p.hp < MAX_HP \
                and self.turn % 5 == 0:
            p.hp += 1

    def _die(self) -> None:
        cause = self.player.cause or "unknown"
        self.outcome = f"dead: {cause}"
        self.say(f"You die: {cause}, at depth {self.depth}, turn {self.turn}.", danger=True)

    # ------------------------------------------------------------------ identity
    def state_hash(self) -> str:
        """Digest of everything the rules depend on (world cells, player, treasure, turn)."""
        h = hashlib.sha256()
        h.update(self.world.state_hash().encode())
        h.update(np.int64([self.world.tick]).tobytes())
        rest = {"p": self.player.to_json(), "turn": self.turn, "depth": self.depth,
                "score": self.score, "outcome": self.outcome,
                "treasure": sorted([x, y, v] for (x, y), v in self.treasure.items())}
        h.update(json.dumps(rest, sort_keys=True).encode())
        return h.hexdigest()[:16]

    def summary(self) -> dict:
        return {"turns": self.turn, "outcome": self.outcome, "depth": self.depth,
                "score": self.score, "hash": self.state_hash()}


# ---------------------------------------------------------------------- cell helpers
def _swap_cells(world: World, a: tuple[int, int], b: tuple[int, int]) -> None:
    """Swap the solid in cell ``a`` with open cell ``b``: b's fluids, flags and timer move to a.

    ``a`` holds no fluid (it is solid), so every unit of b's fluids fits in a: mass is exact.
    """
    c = world.cells
    ax, ay = a
    bx, by = b
    solid = int(c[0, ay, ax])
    moved = c[:, by, bx].copy()
    c[:, ay, ax] = moved
    c[0, ay, ax] = M.AIR
    c[:, by, bx] = 0
    c[0, by, bx] = solid


def _first_open(world: World):
    ys, xs = np.nonzero((M.SOLID[world.mat] == 0) & (world.liquid_total() == 0))
    if len(xs) == 0:
        return None
    return int(xs[0]), int(ys[0])


def _displace_fluids(world: World, x: int, y: int) -> None:
    """Move every fluid unit out of (x, y) into open cells with room, nearest first, so the
    player can stand there without losing any (SPEC: never destroy fluid)."""
    c = world.cells
    layers = [i for i in range(1, c.shape[0]) if i in LIQUID_LAYERS or i in GAS_LAYERS]
    if not any(int(c[i, y, x]) for i in layers):
        return
    from collections import deque

    H, W = world.height, world.width
    seen = {(x, y)}
    queue = deque([(x, y)])
    order = []
    while queue and len(order) < H * W:
        cx, cy = queue.popleft()
        for nx, ny in ((cx, cy - 1), (cx - 1, cy), (cx + 1, cy), (cx, cy + 1)):
            if 0 <= nx < W and 0 <= ny < H and (nx, ny) not in seen and not M.SOLID[world.mat[ny, nx]]:
                seen.add((nx, ny))
                queue.append((nx, ny))
                order.append((nx, ny))
    for i in layers:
        group = LIQUID_LAYERS if i in LIQUID_LAYERS else GAS_LAYERS
        for nx, ny in order:
            left = int(c[i, y, x])
            if not left:
                break
            room = M.CAPACITY - int(sum(int(c[g, ny, nx]) for g in group))
            give = min(room, left)
            if give > 0:
                c[i, ny, nx] += give
                c[i, y, x] -= give
        if int(c[i, y, x]):
            raise GameError("no room for the fluid where the player starts")
    c[list(layers), y, x] = 0
    world.flags[y, x] = 0
