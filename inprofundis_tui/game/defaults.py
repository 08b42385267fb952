"""Defaults shared by the game clock and the UI options (no heavy imports: the UI reads these
before numba is loaded)."""

DEFAULT_RATE = 30  # ticks per second at start
