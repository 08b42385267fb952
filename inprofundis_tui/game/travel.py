"""Travel to the exit and auto-explore: paths over what the player knows, avoiding hazards.

A plan is a breadth-first search over *standing positions* on a snapshot of the world, with
the walker of ``generation.walkable``: the game's own moves on foot (walking, short falls that
do no harm, one-cell steps, climbing up and down walls, hanging on to deep edges), a subset of
``Game._move`` that the generator also uses to guarantee every cave's exit can be reached
this way -- one model, so what generation promises travel finds.  Only known cells are
used (the screen's memory of what was seen), and a position is refused when it is dangerous as
far as the player can tell: lava or fire in or beside it, liquid deep enough to swim in it or
beside it (over the head included), gas that chokes.  No digging and no swimming: travel keeps
to dry ground.

Plans are advice: the executor (the UI) takes one action at a time through ``Game.act`` --
so a recording holds the plain actions and replays without this module -- and stops at once
when something new and dangerous is in sight, the player is hurt, or the world moved and the
next step is no longer where the plan expected it.
"""

from __future__ import annotations

import numpy as np

from inprofundis_tui.game.sight import light_radius, visible_cells
from inprofundis_tui.generation import walkable

#: Positions a plan's search may reach (the searches are compiled: this only bounds a huge map).
MAX_NODES = 1 << 22
#: Frontier positions a plan checks with the game's sight at most, nearest first (each costs
#: about a millisecond; one that shows nothing is not checked again within an ``explore``).
EXPLORE_TRIES = 400


class Planner:
    """The walker's view of the game's world: open cells (the player's own cell counts as the
    open cell it is), and where it may safely be (known and hazard-free)."""

    def __init__(self, game, known: np.ndarray | None = None):
        self.game = game
        w = game.world
        self.H, self.W = w.height, w.width
        self.known = np.ones((self.H, self.W), bool) if known is None else known
        self.open = walkable.open_mask(w)
        px, py = game.player.pos
        if 0 <= px < self.W and 0 <= py < self.H:
            self.open[py, px] = 1
        self.safe = (walkable.hazard_free(w, self.open) & self.known).astype(np.uint8)

    def search(self, goal: np.ndarray) -> list[tuple[str, tuple[int, int]]] | None:
        """Shortest plan [(action, position after it), ...] to a position where ``goal`` (bool
        (H, W)) is set, other than where the player stands."""
        sx, sy = self.game.player.pos
        _dist, parent, action, found = walkable.walk_search(self.open, self.safe, sx, sy, goal,
                                                           MAX_NODES)
        return walkable.unwind(parent, action, found, self.W)


def plan_to(game, target: tuple[int, int], known=None):
    """A plan to stand on ``target`` (None if no safe known way)."""
    p = Planner(game, known)
    goal = np.zeros((p.H, p.W), bool)
    tx, ty = target
    if not (0 <= tx < p.W and 0 <= ty < p.H):
        return None
    goal[ty, tx] = True
    return p.search(goal)


def plan_explore(game, known: np.ndarray, duds: set | None = None):
    """A plan to the nearest known treasure, else to the nearest spot that shows something
    unknown.  ``duds``: positions already found to show nothing (known only grows, so they
    stay so; ``explore`` keeps them over its plans), added to here."""
    p = Planner(game, known)
    H, W = known.shape
    treasure = np.zeros((H, W), bool)
    for tx, ty in game.treasure:
        treasure[ty, tx] = known[ty, tx]
    if treasure.any():
        plan = p.search(treasure)
        if plan:
            return plan, "treasure"
    # The frontier: the nearest position from which an unknown cell would come into sight,
    # checked with the game's own sight (``visible_cells``) on the positions within two cells
    # of an unknown one, nearest first.  Any spot near an unknown cell is not enough: rays
    # miss some cells (a corner in the way), and exploring went back and forth for ever
    # between two spots that never showed them.
    return _plan_sight(game, p, known, set() if duds is None else duds)


def _plan_sight(game, p: Planner, known: np.ndarray, duds: set, tries: int = EXPLORE_TRIES):
    sx, sy = game.player.pos
    none = np.zeros((p.H, p.W), np.uint8)
    dist, parent, action, _found = walkable.walk_search(p.open, p.safe, sx, sy, none, MAX_NODES)
    near = _grow8(_grow8(~known))
    near[sy, sx] = False
    ys, xs = np.nonzero((dist > 0) & near)
    if len(xs) == 0:
        return None, ""
    r = light_radius(game.depth)
    for i in np.argsort(dist[ys, xs], kind="stable"):
        x, y = int(xs[i]), int(ys[i])
        if (x, y) in duds:
            continue
        if (visible_cells(game.world, x, y, r) & ~known).any():
            return walkable.unwind(parent, action, y * p.W + x, p.W), "unexplored"
        duds.add((x, y))
        tries -= 1
        if tries <= 0:
            break
    return None, ""


def _grow8(mask: np.ndarray) -> np.ndarray:
    out = walkable.grow4(mask)
    out[1:, 1:] |= mask[:-1, :-1]
    out[1:, :-1] |= mask[:-1, 1:]
    out[:-1, 1:] |= mask[1:, :-1]
    out[:-1, :-1] |= mask[1:, 1:]
    return out


def _dangers(game) -> set[str]:
    """``game.dangers()``, where hanging on to a wall is not falling (the walker clings on its
    way up and down walls; the game counts any player without floor as falling)."""
    out = game.dangers()
    p = game.player
    if "falling" in out and p.clinging and game.can_hold(p.x, p.y):
        out.discard("falling")
    return out


#: Dangers seen (kinds of hazard in sight), as opposed to the player's own state.
SIGHT_DANGERS = frozenset(("lava", "fire", "gas", "boulder"))


def follow(game, plan, known: np.ndarray, act=None, seen=None,
           noticed: set | None = None) -> tuple[int, str]:
    """Take the plan's actions one by one; returns (steps taken, why it stopped or '').

    ``known`` is updated with what comes into sight, and ``seen(visible)`` (if given: the
    screen's memory) is called with it after every step.  Stops on: a new danger in sight, harm,
    a question (a deadly step), or the world having moved the way.  ``noticed``: the kinds of
    hazard already in sight during this command (grown here; explore and travel keep one per
    key press), which do not stop it again when they come back into sight -- a resting boulder
    flickers in and out of sight as rays pass it at shallow angles."""
    act = act or game.act
    steps = 0
    if noticed is None:
        noticed = set()
    for action, expected in plan:
        before = _dangers(game)
        noticed |= before & SIGHT_DANGERS
        hp = game.player.hp
        depth = game.depth
        if act(action):
            return steps, "the way is deadly"
        steps += 1
        vis = game.visible()
        known |= vis
        if seen is not None:
            seen(vis)
        if game.over or game.depth != depth:
            return steps, ""
        new = _dangers(game) - before - noticed
        if new:
            return steps, f"{', '.join(sorted(new))}"
        if game.player.hp < hp:
            return steps, "you are hurt"
        if game.player.pos != expected:
            return steps, "the way has changed"
    return steps, ""


def travel_to(game, target, known: np.ndarray, act=None, max_replans: int = 3,
              seen=None) -> str:
    """Go to ``target`` (the exit); a message saying how it went."""
    noticed: set = set()
    for _ in range(max_replans):
        if game.player.pos == target:
            return "You are at the exit."
        plan = plan_to(game, target, known)
        if not plan:
            return "No safe way there that you know of."
        _steps, why = follow(game, plan, known, act, seen, noticed)
        if why and why != "the way has changed":
            return f"You stop: {why}."
        if game.over:
            return ""
    return "You are at the exit." if game.player.pos == target else "The way keeps changing."


def explore(game, known: np.ndarray, act=None, max_steps: int = 300, seen=None) -> str:
    """Auto-explore: collect known treasure, then walk to the edge of what is known."""
    taken = 0
    duds: set = set()
    noticed: set = set()
    while taken < max_steps and game.alive:
        plan, what = plan_explore(game, known, duds)
        if not plan:
            return "Nothing left to explore that you can safely reach."
        steps, why = follow(game, plan[: max(1, min(len(plan), 12))], known, act, seen,
                            noticed)
        taken += steps
        if why and why != "the way has changed":
            return f"You stop exploring: {why}."
        if steps == 0:
            return "You stop exploring."
    return "" if not game.alive else "You stop exploring for a moment."
