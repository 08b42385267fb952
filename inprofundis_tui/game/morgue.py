"""The morgue file (DCSS / NetHack style): a text account of how a game ended."""

from __future__ import annotations

import time
from pathlib import Path

from inprofundis_tui import __version__
from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import atomic_write_text
from inprofundis_tui.game.scores import cause_of

PICTURE = (41, 15)  # width, height of the map picture around the player
WATER_CHARS = "1234567~"


def map_picture(game, width: int = PICTURE[0], height: int = PICTURE[1]) -> list[str]:
    """The cells around the player in ascii (level-file style: # rock, ~ water, @, >, $)."""
    w = game.world
    px, py = game.player.pos
    x0, y0 = px - width // 2, py - height // 2
    rows = []
    for y in range(y0, y0 + height):
        line = []
        for x in range(x0, x0 + width):
            if not (0 <= x < w.width and 0 <= y < w.height):
                line.append(" ")
                continue
            m = int(w.mat[y, x])
            v = int(w.water[y, x])
            if (x, y) == (px, py):
                ch = "@"
            elif (x, y) in game.treasure and not M.SOLID[m]:
                ch = "$"
            elif (x, y) == game.exit:
                ch = ">"
            elif v:
                ch = WATER_CHARS[v - 1]
            else:
                ch = str(M.MATERIALS["ascii"][m]) or " "
                for f in range(1, M.NFLUID):  # other fluids by their ascii glyph
                    if int(w.fluid(f)[y, x]):
                        ch = str(M.FLUIDS["ascii"][f])
            line.append(ch)
        rows.append("".join(line).rstrip())
    return rows


def morgue_text(game, date: str | None = None) -> str:
    date = time.strftime("%Y-%m-%d %H:%M:%S") if date is None else date
    p = game.player
    cause = cause_of(game.outcome)
    verdict = {"won": "Won the game", "quit": "Quit"}.get(cause, f"Died: {cause}")
    lines = [
        f"In Profundis {__version__} -- morgue file",
        "",
        f"{verdict} at depth {game.depth} on turn {game.turn}.",
        f"Cause:    {cause}",
        f"Score:    {game.score}",
        f"Depth:    {game.depth} (of {game.win_depth})",
        f"Seed:     {game.seed}   ({game.name})",
        f"Turns:    {game.turn}",
        f"Health:   {p.hp}   breath {p.breath}",
        f"Carried:  {p.carried()}",
        f"Date:     {date}",
        "",
        "Last messages:",
        *[f"  {m}" for m in game.log.last(15)],
        "",
        "Around the player:",
        *[f"  {r}" for r in map_picture(game)],
        "",
    ]
    return "\n".join(lines)


def write_morgue(folder: Path, game, date: str | None = None) -> Path:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    path = folder / f"morgue-{stamp}-seed{game.seed}-t{game.turn}.txt"
    n = 1
    while path.exists():
        n += 1
        path = folder / f"morgue-{stamp}-seed{game.seed}-t{game.turn}-{n}.txt"
    atomic_write_text(path, morgue_text(game, date))
    return path


def finish(game, environ=None) -> tuple[Path, object]:
    """A game ended: its score row and its morgue file (paths under the data directory)."""
    from inprofundis_tui.game import userdata
    from inprofundis_tui.game.scores import add_score

    path = write_morgue(userdata.morgue_dir(environ), game)  # first: a damaged database
    row = add_score(userdata.scores_path(environ), game)  # must not cost the morgue file
    return path, row
