"""The explorer's movement constants, shared by the game (``game/explorer.py``), the walker
that generation guarantees caves for and travel plans with (``generation.walkable``).

A plain module with no imports: the game reads these without loading numba, and there is one
place to change them (generation may not import the game, so they cannot live there).
"""

#: World ticks a game turn runs; before each tick gravity pulls an unsupported player down one
#: cell, so a player falls TICKS_PER_TURN cells a turn.
TICKS_PER_TURN = 4
#: Cells a fall may last without harm (a longer fall hurts on landing).
SAFE_FALL = 4
#: Liquid units in a neighbouring cell (beside, above or below) that hold the player up.
SWIM_LEVEL = 4
#: Liquid units in the cell over the head that stop breathing.
HEAD_WET = 5
#: Gas units over or beside the head that stop breathing.
GAS_CHOKE = 3
