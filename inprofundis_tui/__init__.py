"""inprofundis-tui: a terminal cave explorer whose world is an in-place cellular automaton.

Layout (the folders are the architecture):
- core/        world arrays, the material table, level files, hashing  (no UI imports)
- simulation/  the automaton's kernels (numba + pure Python from one source) and the engine
- generation/  seeded cave generation and pre-settling warm-up
- game/        the explorer game (player, hazards, turns, recordings, saves), sandbox, clock
- tui/         the Textual application (the only package that imports textual)
- cli/         the `inprofundis` command
- bench/       `inprofundis bench` scenes and tables
"""

__version__ = "0.1.0"
