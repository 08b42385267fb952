"""The terminal app (Textual): title, loading, cave (map + panel + status), help, save.

Textual-free helpers live beside it so tests can drive them directly: ``palette`` (glyphs,
styles, cell codes), ``sandbox`` (edits, undo, water ledger), ``runner`` (fixed-rate clock
thread), ``keymap`` (every key as data), ``options``, ``worldsource``.
"""
