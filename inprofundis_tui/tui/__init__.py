"""The terminal app (Textual): title, loading, cave (map + panel + status), help, save.

Helpers tests can drive directly: ``palette`` (glyphs, styles, cell codes), ``keymap`` (every
key as data), ``options``; the Textual-free ``game.sandbox`` (edits, undo, fluid ledger),
``game.clock`` (fixed-rate clock thread) and ``game.worldsource``.
"""
