"""Game benchmarks: a turn's cost, held keys, the warm start of a game, a 1000-turn replay.

``game_table(quick)`` returns records for ``inprofundis bench`` (table "game"):

- ``game.turn_ms``: one turn on the generated 160x60 cave of seed 1 at 120x40, headless: the
  action with its world ticks (``Game.act``), the screen's redraw (``GameScreen.redraw``: sight,
  map strips, panel) and the compositor's update rendered to terminal bytes in 256 colours.
  Cosmetics on (the player's default).
- ``game.key_flood_ms``: ``.`` (a wait turn) "held" and repeating every 4 ms -- faster than
  turns complete -- from a thread posting Key events as the terminal driver's input thread
  does, on the same cave and screen (headless): key-to-screen latency (pressed -> the first
  update after its turn), the queue wait of every key, the turns dropped as repeats
  (``tui/keyrepeat.py``) and the turns still running after the key is let go.
  ``game.key_flood_unfiltered_ms``: the same without the repeat filter (every key a turn), to
  show the pile-up it prevents.
- ``game.warm_start_s``: from spawning ``inprofundis play --seed 1`` (JIT cache warm) on a pty
  at 120x40 to the game's status bar on screen (generation of the cave included).
- ``game.replay_s``: ``inprofundis replay`` of a 1000-turn recording as a whole process, and
  the replay's own time (``seconds`` in its JSON line).

``python -m inprofundis_tui.bench.game record FILE [--turns N] [--seed S]`` writes a recording
of a deterministic wandering player (moves and digs from a seeded generator, climbing out of
water when it is under); ``python -m inprofundis_tui.bench.game [--quick]`` prints the table.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time

from inprofundis_tui.game.explorer import Game
from inprofundis_tui.game.record import Recorder

WANDER = ("left", "right", "left", "right", "down", "up", "dig_left", "dig_right", "dig_down",
          "wait", "wait")
CAVE = (160, 60)
SCREEN = (120, 40)
#: A seed whose wandering player lives 1000 turns (seed 1 drowns at turn 775 since the living
#: cave and climbing): the replay target is about a 1000-turn game.
REPLAY_SEED = 7


def wander_actions(game: Game, rng: random.Random):
    """The next actions of the wandering player (a short run, or one action)."""
    a = rng.choice(WANDER)
    if game.submerged() or game.choking() or game.player.hp < 8:
        a = rng.choice(("up", "up", "left", "right", "rest"))  # get out of trouble
    if a in ("left", "right"):
        return [a] * rng.randint(1, 6)
    return [a]


def wander(seed: int = 1, turns: int = 1000, size=CAVE) -> Recorder:
    rng = random.Random(seed)
    rec = Recorder(Game(seed, size=size))
    g = rec.game
    while g.turn < turns and g.alive:
        for a in wander_actions(g, rng):
            rec.act(a)
    return rec


def _summary(name, unit, values, target, ok, **extra) -> dict:
    vals = sorted(values)
    return {"scene": "game", "name": f"game.{name}", "unit": unit, "n": len(vals),
            "median": round(statistics.median(vals), 4),
            "p99": round(vals[min(len(vals) - 1, int(0.99 * len(vals)))], 4),
            "min": round(vals[0], 4), "max": round(vals[-1], 4), "target": target, "ok": ok,
            **extra}


async def _turn_cost(turns: int) -> dict:
    from rich.console import Console

    from inprofundis_tui.bench.app import compose_now
    from inprofundis_tui.tui.app import InProfundisApp
    from inprofundis_tui.tui.options import Options

    app = InProfundisApp(Options(start="play", mode="game", seed=1, cave_size=CAVE,
                                 deterministic=True, cosmetics=True))
    console = Console(color_system="256", force_terminal=True, file=open(os.devnull, "w"),
                      width=SCREEN[0], height=SCREEN[1])
    written = []

    def display(screen, renderable) -> None:
        if renderable is not None:
            written.append(len(renderable.render_segments(console).encode("utf-8")))

    async with app.run_test(size=SCREEN) as pilot:
        for _ in range(600):
            await pilot.pause()
            s = app.screen
            if type(s).__name__ == "GameScreen" and s.query("#map") and s.map.frames:
                break
            await asyncio.sleep(0.02)
        screen = app.screen
        view = tuple(screen.map.size)
        app._display = display
        screen._update_timer.pause()
        rng = random.Random(1)
        act_ms, draw_ms, compose_ms, total = [], [], [], []
        queue: list[str] = []
        while len(total) < turns and screen.game.alive:
            if not queue:
                queue = wander_actions(screen.game, rng)
            a = queue.pop(0)
            t0 = time.perf_counter()
            screen.recorder.act(a)
            t1 = time.perf_counter()
            screen.redraw()
            t2 = time.perf_counter()
            compose_now(screen)
            t3 = time.perf_counter()
            act_ms.append((t1 - t0) * 1000)
            draw_ms.append((t2 - t1) * 1000)
            compose_ms.append((t3 - t2) * 1000)
            total.append((t3 - t0) * 1000)
            if len(total) % 20 == 0:
                await asyncio.sleep(0)
        game = screen.game
    med = statistics.median(total)
    return _summary("turn_ms", "ms", total, "median <= 16", med <= 16, cave=f"{CAVE[0]}x{CAVE[1]}",
                    screen=f"{SCREEN[0]}x{SCREEN[1]}", map_view=f"{view[0]}x{view[1]}",
                    act_median=round(statistics.median(act_ms), 3),
                    redraw_median=round(statistics.median(draw_ms), 3),
                    compose_median=round(statistics.median(compose_ms), 3),
                    bytes_per_turn_median=int(statistics.median(written)) if written else 0,
                    turns_played=game.turn, outcome=game.outcome)


async def _key_flood(seconds: float, interval: float, use_filter: bool) -> dict:
    """A held key pressed faster than turns complete: ``.`` (wait, a full turn) every
    ``interval`` s for ``seconds`` from a thread posting Key events to the app the way the
    terminal driver's input thread does (each stamped when "read").  Per key: the time it
    waited in the queue (pressed -> handled), and for keys that ran a turn the key-to-screen
    latency (pressed -> the next update written after the turn).  ``use_filter=False`` runs
    every key as a turn, to show what the filter prevents."""
    import threading

    from textual import events

    from inprofundis_tui.tui.app import InProfundisApp
    from inprofundis_tui.tui.options import Options

    app = InProfundisApp(Options(start="play", mode="game", seed=1, cave_size=CAVE,
                                 deterministic=True, cosmetics=True))
    shown: list[float] = []

    def display(screen, renderable) -> None:  # headless: nothing is written; note the time
        if renderable is not None:
            shown.append(app.now())

    async with app.run_test(size=SCREEN) as pilot:
        for _ in range(600):
            await pilot.pause()
            s = app.screen
            if type(s).__name__ == "GameScreen" and s.query("#map") and s.map.frames:
                break
            await asyncio.sleep(0.02)
        screen = app.screen
        screen.key_trace = trace = []
        if not use_filter:
            screen.repeats.admit = lambda action, pressed: True
        app._display = display
        n = int(seconds / interval)
        sent: list[float] = []

        def press() -> None:
            # The keys due by now, at once: a terminal buffers the repeats while the app's
            # input thread waits for the interpreter, then the thread reads them together,
            # each stamped when read (as Textual's driver does).
            t0 = time.monotonic()
            while len(sent) < n:
                due = min(n, int((time.monotonic() - t0) / interval) + 1)
                while len(sent) < due:
                    ev = events.Key("full_stop", ".")
                    ev.set_sender(app)
                    sent.append(ev.time)
                    app._driver.send_message(ev)
                time.sleep(interval / 2)

        th = threading.Thread(target=press, name="key-flood")
        th.start()
        while th.is_alive():
            await asyncio.sleep(0.01)
        released = app.now()
        end = released + 120
        while len(trace) < n and app.now() < end and screen.game.alive:
            await asyncio.sleep(0.01)
        await asyncio.sleep(0.1)
        turns = [(p, h) for p, h, ran in trace if ran]
    waits = [(h - p) * 1000 for p, h, _ in trace]
    import bisect

    latency = []
    for p, h in turns:
        i = bisect.bisect_left(shown, h)
        if i < len(shown):
            latency.append((shown[i] - p) * 1000)
    after = sum(1 for _, h in turns if h > released)  # turns still running after the last key
    last_turn = max((h for _, h in turns), default=released)
    return _summary("key_flood_ms" if use_filter else "key_flood_unfiltered_ms", "ms",
                    latency or [float("inf")],
                    "key-to-screen bounded (~1 turn), no pile-up" if use_filter else
                    "informative: without the repeat filter", None if not use_filter else
                    bool(latency) and max(latency) < 100 and max(waits) < 100,
                    keys_sent=n, key_interval_ms=interval * 1000, keys_handled=len(trace),
                    turns_run=len(turns), dropped=len(trace) - len(turns),
                    queue_wait_median=round(statistics.median(waits), 2) if waits else None,
                    queue_wait_max=round(max(waits), 2) if waits else None,
                    turns_after_release=after,
                    drain_after_release_ms=round(max(0.0, last_turn - released) * 1000, 1))


def _warm_start(runs: int) -> dict:
    from inprofundis_tui.bench.app import pty_run
    from inprofundis_tui.simulation.engine import compile_kernels

    compile_kernels()
    starts = []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(runs):
            s, _, _, _rc = pty_run(None, 0.2, cols=SCREEN[0], rows=SCREEN[1],
                                   extra=("--seed", "1"), command="play",
                                   marker=(b"turn", b"breath"), quit_keys=b"\x03",
                                   env_extra={"XDG_DATA_HOME": tmp})
            if s is not None:
                starts.append(s)
    return _summary("warm_start_s", "s", starts or [float("inf")], "median <= 1",
                    bool(starts) and statistics.median(starts) <= 1.0,
                    command="inprofundis play --seed 1 (160x60 cave generated)")


def _replay(runs: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "g.json")
        rec = wander(REPLAY_SEED, 1000)
        rec.write(path)
        walls, own = [], []
        for _ in range(runs):
            t = time.perf_counter()
            r = subprocess.run([sys.executable, "-m", "inprofundis_tui", "replay", path],
                               capture_output=True, text=True, timeout=120)
            walls.append(time.perf_counter() - t)
            if r.returncode == 0:
                own.append(json.loads(r.stdout)["seconds"])
    return _summary("replay_s", "s", walls, "whole process <= 5", statistics.median(walls) <= 5
                    and len(own) == runs, turns=rec.game.turn, inputs=len(rec.game.inputs),
                    replay_seconds_median=round(statistics.median(own), 3) if own else None)


def game_table(quick: bool = False) -> list[dict]:
    flood = 1.0 if quick else 3.0
    return [asyncio.run(_turn_cost(200 if quick else 1000)),
            asyncio.run(_key_flood(flood, 0.004, True)),
            asyncio.run(_key_flood(min(flood, 1.0), 0.004, False)),
            _warm_start(3 if quick else 6), _replay(2 if quick else 4)]


def format_game(records: list[dict]) -> str:
    from inprofundis_tui.bench.app import format_app

    return format_app(records)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m inprofundis_tui.bench.game")
    ap.add_argument("command", nargs="?", choices=["table", "record"], default="table")
    ap.add_argument("file", nargs="?")
    ap.add_argument("--turns", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args(argv)
    if a.command == "record":
        t = time.perf_counter()
        rec = wander(a.seed, a.turns)
        rec.write(a.file)
        print(f"{rec.game.turn} turns, {len(rec.game.inputs)} inputs, {rec.game.outcome}, "
              f"{time.perf_counter() - t:.2f} s to play and record")
        return 0
    print(format_game(game_table(a.quick)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
