"""High scores: SQLite ``scores.sqlite3``, one row per finished game (SPEC 9)."""

from __future__ import annotations

import sqlite3
import time
from dataclasses import dataclass
from pathlib import Path

from inprofundis_tui import __version__

SCHEMA = """
CREATE TABLE IF NOT EXISTS games (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    seed INTEGER NOT NULL,
    depth INTEGER NOT NULL,
    score INTEGER NOT NULL,
    turns INTEGER NOT NULL,
    cause TEXT NOT NULL,
    date TEXT NOT NULL,
    version TEXT NOT NULL,
    name TEXT NOT NULL DEFAULT ''
)
"""


@dataclass
class ScoreRow:
    seed: int
    depth: int
    score: int
    turns: int
    cause: str
    date: str
    version: str
    name: str = ""


def _connect(path: Path) -> sqlite3.Connection:
    path.parent.mkdir(parents=True, exist_ok=True)
    con = sqlite3.connect(str(path), timeout=5)
    con.execute(SCHEMA)
    return con


def cause_of(outcome: str) -> str:
    """'dead: drowned' -> 'drowned'; 'won', 'quit' as they are."""
    return outcome.split(": ", 1)[1] if outcome.startswith("dead: ") else outcome


def add_score(path: Path, game, date: str | None = None) -> ScoreRow:
    row = ScoreRow(game.seed, game.depth, game.score, game.turn, cause_of(game.outcome),
                   date or time.strftime("%Y-%m-%d %H:%M:%S"), __version__, game.name)
    con = _connect(Path(path))
    try:
        with con:
            con.execute("INSERT INTO games (seed, depth, score, turns, cause, date, version, name)"
                        " VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                        (row.seed, row.depth, row.score, row.turns, row.cause, row.date,
                         row.version, row.name))
    finally:
        con.close()
    return row


def top_scores(path: Path, n: int = 20) -> list[ScoreRow]:
    path = Path(path)
    if not path.exists():
        return []
    con = _connect(path)
    try:
        rows = con.execute("SELECT seed, depth, score, turns, cause, date, version, name FROM games"
                           " ORDER BY score DESC, depth DESC, turns ASC, id ASC LIMIT ?",
                           (n,)).fetchall()
    finally:
        con.close()
    return [ScoreRow(*r) for r in rows]
