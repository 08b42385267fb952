"""Travel to the exit and auto-explore: paths over what the player knows, avoiding hazards.

A plan is a breadth-first search over *standing positions* on a snapshot of the world, using
the game's own movement model: a step sideways into an open cell (then falling until the
feet are on something), or climbing a one-cell step.  Only known cells are used (the screen's
memory of what was seen), and a position is refused when it is dangerous as far as the player
can tell: lava or fire in or beside it, water over the head or deep enough to swim in, gas
that chokes, or a fall longer than is safe.  No digging and no swimming: travel keeps to dry
ground.

Plans are advice: the executor (the UI) takes one action at a time through ``Game.act`` --
so a recording holds the plain actions and replays without this module -- and stops at once
when something new and dangerous is in sight, the player is hurt, or the world moved and the
next step is no longer where the plan expected it.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.game.explorer import GAS_CHOKE, HEAD_WET, SAFE_FALL, SWIM_LEVEL

MAX_NODES = 20000


class Planner:
    def __init__(self, game, known: np.ndarray | None = None):
        self.game = game
        w = game.world
        self.H, self.W = w.height, w.width
        self.known = np.ones((self.H, self.W), bool) if known is None else known
        mat = w.mat
        self.open = M.SOLID[mat] == 0
        liquid = w.liquid_total()
        gas = w.gas_total()
        lava = w.fluid(M.LAVA) > 0
        hot = lava | (mat == M.FIRE)
        hot_near = hot.copy()
        hot_near[1:] |= hot[:-1]
        hot_near[:-1] |= hot[1:]
        hot_near[:, 1:] |= hot[:, :-1]
        hot_near[:, :-1] |= hot[:, 1:]
        self.bad = hot_near | (gas >= GAS_CHOKE) | (liquid >= SWIM_LEVEL) | ~self.known
        self.head_wet = liquid >= HEAD_WET
        self.liquid = liquid

    def inside(self, x: int, y: int) -> bool:
        return 0 <= x < self.W and 0 <= y < self.H

    def is_open(self, x: int, y: int) -> bool:
        if not self.inside(x, y):
            return False
        return bool(self.open[y, x]) or (x, y) == self.game.player.pos

    def safe(self, x: int, y: int) -> bool:
        if not self.inside(x, y) or self.bad[y, x]:
            return False
        if y > 0 and self.head_wet[y - 1, x]:
            return False
        for nx, ny in ((x - 1, y), (x + 1, y), (x, y + 1)):
            if self.inside(nx, ny) and self.liquid[ny, nx] >= SWIM_LEVEL:
                return False  # would float off: travel keeps to dry ground
        return True

    def land(self, x: int, y: int):
        """Where a player stepping into (x, y) comes to stand (None: unsafe on the way)."""
        fall = 0
        while self.is_open(x, y + 1):
            if not self.safe(x, y):
                return None
            y += 1
            fall += 1
            if fall > SAFE_FALL:
                return None
        return (x, y) if self.safe(x, y) else None

    def drop(self, x: int, y: int) -> int:
        n = 0
        while self.is_open(x, y + n + 1) and n <= self.H:
            n += 1
        return n

    def wall_beside(self, x: int, y: int) -> bool:
        """A wall to climb: a solid cell beside (x, y)."""
        return not self.is_open(x - 1, y) or not self.is_open(x + 1, y)

    def can_hold(self, x: int, y: int) -> bool:
        """Something to hang on to: a wall beside (x, y), or a ledge's corner just below it."""
        return (self.wall_beside(x, y) or not self.is_open(x - 1, y + 1)
                or not self.is_open(x + 1, y + 1))

    def moves(self, x: int, y: int):
        # Up a wall: the cell above open and safe, a wall beside this cell or that one; the
        # player then clings there (a position of its own, where 'down' lets go).
        if self.is_open(x, y - 1) and self.safe(x, y - 1) \
                and (self.wall_beside(x, y) or self.wall_beside(x, y - 1)):
            yield "up", (x, y - 1)
        if self.is_open(x, y + 1):
            if self.wall_beside(x, y + 1):
                if self.safe(x, y + 1):
                    yield "down", (x, y + 1)  # climbing down the wall
            else:
                to = self.land(x, y + 1)
                if to is not None:
                    yield "down", to
        for name, dx in (("left", -1), ("right", 1)):
            tx = x + dx
            if self.is_open(tx, y):
                if self.drop(tx, y) > SAFE_FALL and self.can_hold(tx, y) and self.safe(tx, y):
                    to = (tx, y)  # over the edge, holding on
                else:
                    to = self.land(tx, y)
            elif self.inside(tx, y) and self.is_open(x, y - 1) and self.is_open(tx, y - 1) \
                    and self.safe(x, y - 1):
                to = self.land(tx, y - 1)  # a one-cell step, climbed
            else:
                to = None
            if to is not None:
                yield name, to

    def search(self, goal) -> list[tuple[str, tuple[int, int]]] | None:
        """Shortest plan [(action, position after it), ...] to a position ``goal(x, y)`` accepts."""
        start = self.game.player.pos
        prev = {start: None}
        queue = deque([start])
        while queue and len(prev) < MAX_NODES:
            pos = queue.popleft()
            if pos != start and goal(*pos):
                plan = []
                while prev[pos] is not None:
                    before, action = prev[pos]
                    plan.append((action, pos))
                    pos = before
                return plan[::-1]
            for action, to in self.moves(*pos):
                if to not in prev:
                    prev[to] = (pos, action)
                    queue.append(to)
        return None


def plan_to(game, target: tuple[int, int], known=None):
    """A plan to stand on ``target`` (None if no safe known way)."""
    return Planner(game, known).search(lambda x, y: (x, y) == target)


def plan_explore(game, known: np.ndarray):
    """A plan to the nearest known treasure, else to the nearest spot next to the unknown."""
    p = Planner(game, known)
    treasure = {pos for pos in game.treasure if known[pos[1], pos[0]]}
    if treasure:
        plan = p.search(lambda x, y: (x, y) in treasure)
        if plan:
            return plan, "treasure"
    # Frontier: known open cells beside an unknown one (wall interiors are never seen, but
    # they only touch known *solid* cells, so they are no frontier).
    unknown = ~known
    touch = np.zeros_like(unknown)
    touch[1:] |= unknown[:-1]
    touch[:-1] |= unknown[1:]
    touch[:, 1:] |= unknown[:, :-1]
    touch[:, :-1] |= unknown[:, 1:]
    front = known & p.open & touch
    H, W = known.shape

    def frontier(x: int, y: int) -> bool:
        return bool(front[max(0, y - 2):min(H, y + 3), max(0, x - 2):min(W, x + 3)].any())

    plan = p.search(frontier)
    return (plan, "unexplored") if plan else (None, "")


def follow(game, plan, known: np.ndarray, act=None) -> tuple[int, str]:
    """Take the plan's actions one by one; returns (steps taken, why it stopped or '').

    ``known`` is updated with what comes into sight.  Stops on: a new danger in sight, harm,
    a question (a deadly step), or the world having moved the way."""
    act = act or game.act
    steps = 0
    for action, expected in plan:
        before = game.dangers()
        hp = game.player.hp
        depth = game.depth
        if act(action):
            return steps, "the way is deadly"
        steps += 1
        known |= game.visible()
        if game.over or game.depth != depth:
            return steps, ""
        new = game.dangers() - before
        if new:
            return steps, f"{', '.join(sorted(new))}"
        if game.player.hp < hp:
            return steps, "you are hurt"
        if game.player.pos != expected:
            return steps, "the way has changed"
    return steps, ""


def travel_to(game, target, known: np.ndarray, act=None, max_replans: int = 3) -> str:
    """Go to ``target`` (the exit); a message saying how it went."""
    for _ in range(max_replans):
        if game.player.pos == target:
            return "You are at the exit."
        plan = plan_to(game, target, known)
        if not plan:
            return "No safe way there that you know of."
        _steps, why = follow(game, plan, known, act)
        if why and why != "the way has changed":
            return f"You stop: {why}."
        if game.over:
            return ""
    return "You are at the exit." if game.player.pos == target else "The way keeps changing."


def explore(game, known: np.ndarray, act=None, max_steps: int = 300) -> str:
    """Auto-explore: collect known treasure, then walk to the edge of what is known."""
    taken = 0
    while taken < max_steps and game.alive:
        plan, what = plan_explore(game, known)
        if not plan:
            return "Nothing left to explore that you can safely reach."
        steps, why = follow(game, plan[: max(1, min(len(plan), 12))], known, act)
        taken += steps
        if why and why != "the way has changed":
            return f"You stop exploring: {why}."
        if steps == 0:
            return "You stop exploring."
    return "" if not game.alive else "You stop exploring for a moment."
