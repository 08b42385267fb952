"""The explorer's own state: where, how healthy, how much breath, what is carried, effects.

The player's body is also a cell of the world (material PLAYER at ``(x, y)``), so fluids flow
around it and falling things land on it; this object holds everything else.
"""

from __future__ import annotations

from dataclasses import dataclass, field

MAX_HP = 20
MAX_BREATH = 12  # turns of breath held under water or in gas


@dataclass
class Player:
    x: int
    y: int
    hp: int = MAX_HP
    breath: int = MAX_BREATH
    fall: int = 0  # cells fallen since last standing (a long fall hurts on landing)
    inventory: dict[str, int] = field(default_factory=dict)  # dug material / treasure -> count
    effects: dict[str, int] = field(default_factory=dict)  # status -> turns left
    cause: str = ""  # what last hurt the player (the cause of death when hp reaches 0)
    clinging: bool = False  # holding on to a wall after climbing up it (no gravity)

    @property
    def pos(self) -> tuple[int, int]:
        return (self.x, self.y)

    def take(self, what: str, n: int = 1) -> None:
        self.inventory[what] = self.inventory.get(what, 0) + n

    def hurt(self, amount: int, cause: str) -> None:
        if amount > 0:
            self.hp -= amount
            self.cause = cause

    def carried(self) -> str:
        if not self.inventory:
            return "nothing"
        return ", ".join(f"{n} {k}" for k, n in sorted(self.inventory.items()))

    def to_json(self) -> dict:
        return {"x": self.x, "y": self.y, "hp": self.hp, "breath": self.breath, "fall": self.fall,
                "inventory": dict(sorted(self.inventory.items())),
                "effects": dict(sorted(self.effects.items())), "cause": self.cause,
                "clinging": self.clinging}

    @classmethod
    def from_json(cls, d: dict) -> "Player":
        return cls(int(d["x"]), int(d["y"]), int(d["hp"]), int(d["breath"]), int(d["fall"]),
                   {str(k): int(v) for k, v in d["inventory"].items()},
                   {str(k): int(v) for k, v in d["effects"].items()}, str(d["cause"]),
                   bool(d.get("clinging", False)))
