"""Hand-made levels for the game's rules (tests/game/data/)."""

from pathlib import Path

from inprofundis_tui.core.levelfile import read_level
from inprofundis_tui.game.explorer import Game

DATA = Path(__file__).resolve().parent / "data"


def level_game(name: str, seed: int = 1, **kw) -> Game:
    return Game(seed, world=read_level(DATA / f"{name}.txt"), size=(80, 24), name=name, **kw)


def play(game: Game, actions) -> Game:
    for a in actions:
        game.act(a)
    return game
