"""Game benchmarks: a long recorded game (for the replay target) and a turn's cost.

``python -m inprofundis_tui.bench.game record FILE [--turns N] [--seed S]`` plays N turns of
a deterministic wandering player (moves and digs chosen by a seeded generator, waits in
between) on a generated 160x60 cave and writes the recording; ``inprofundis replay FILE``
then times the replay.
"""

from __future__ import annotations

import argparse
import random
import time

from inprofundis_tui.game.explorer import Game
from inprofundis_tui.game.record import Recorder

WANDER = ("left", "right", "left", "right", "down", "up", "dig_left", "dig_right", "dig_down",
          "wait", "wait")


def wander(seed: int = 1, turns: int = 1000, size=(160, 60)) -> Recorder:
    rng = random.Random(seed)
    rec = Recorder(Game(seed, size=size))
    g = rec.game
    while g.turn < turns and g.alive:
        a = rng.choice(WANDER)
        if g.submerged() or g.choking() or g.player.hp < 8:
            a = rng.choice(("up", "up", "left", "right", "rest"))  # get out of trouble
        if a in ("left", "right"):
            for _ in range(rng.randint(1, 6)):
                rec.act(a)
        else:
            rec.act(a)
    return rec


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m inprofundis_tui.bench.game")
    ap.add_argument("command", choices=["record"])
    ap.add_argument("file")
    ap.add_argument("--turns", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    t = time.perf_counter()
    rec = wander(a.seed, a.turns)
    rec.write(a.file)
    print(f"{rec.game.turn} turns, {len(rec.game.inputs)} inputs, {rec.game.outcome}, "
          f"{time.perf_counter() - t:.2f} s to play and record")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
