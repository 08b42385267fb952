"""Held keys never queue up (tui/keyrepeat.py): the coalescing logic, not its timing.

A discrete simulation of a held key (repeats every R seconds) against turns taking D seconds,
the keys handled one after another as the app's queue does: with the filter at most one key
waits at a time, a key never waits much more than a turn, and at most one turn runs after the
key is let go; without it every queued repeat is a turn.  Then the game screen itself.
"""

from __future__ import annotations

import asyncio

from textual import events

from inprofundis_tui.tui.keyrepeat import RepeatFilter

from .gamehelpers import game_app, wait_game


def test_one_repeat_per_turn_is_kept_and_stale_ones_are_dropped():
    f = RepeatFilter()
    assert f.admit("right", 0.000)
    f.done("right", 0.000, 0.050)
    assert f.admit("right", 0.020)  # pressed during that turn: the one kept (runs next)
    assert not f.admit("right", 0.030)  # a second one during the same turn: dropped
    f.done("right", 0.050, 0.100)
    assert not f.admit("right", 0.040)  # pressed before this turn began: stale, dropped
    assert f.admit("right", 0.060)  # pressed during it: kept
    f.done("right", 0.100, 0.150)
    assert f.admit("left", 0.110)  # another action is never dropped
    f.done("left", 0.150, 0.200)
    assert f.admit("right", 0.160)  # not the last turn's action
    assert f.admit("right", None)  # not from a key (the real-time clock): always runs
    assert f.admit("right", 0.500)  # long after: a new press
    assert (f.admitted, f.dropped) == (7, 2)


def test_a_quick_double_press_during_a_slow_turn_is_two_steps():
    f = RepeatFilter()
    assert f.admit("right", 0.0)
    f.done("right", 0.0, 0.400)  # a slow turn (kernels still loading, a loaded machine)
    assert f.admit("right", 0.080)  # the second press, typed ahead: kept


def simulate(repeat: float, turn: float, held: float, use_filter: bool):
    """Handle a held key's repeats FIFO; returns (turns, turns started after the release,
    worst queue wait, longest backlog) -- a turn takes ``turn`` s, a dropped key no time."""
    presses = [i * repeat for i in range(int(held / repeat) + 1)]
    f = RepeatFilter()
    clock = 0.0
    turns = after = 0
    worst = backlog = 0.0
    waiting_kept = 0
    for i, p in enumerate(presses):
        clock = max(clock, p)  # the app takes the next key when it is free
        backlog = max(backlog, sum(1 for q in presses[i + 1:] if q <= clock))
        if use_filter and not f.admit("right", p):
            continue
        worst = max(worst, clock - p)
        start = clock
        clock += turn
        f.done("right", start, clock)
        turns += 1
        if start >= presses[-1]:
            after += 1
    return turns, after, worst, backlog


def test_held_keys_never_pile_up_with_the_filter():
    for repeat, turn in ((0.033, 0.050), (0.033, 0.120), (0.004, 0.009), (0.033, 0.009)):
        turns, after, worst, _ = simulate(repeat, turn, 2.0, True)
        assert after <= 1, (repeat, turn, after)
        assert worst <= turn + repeat + 1e-9  # a key that runs waited about a turn at most
        # as fast as turns complete (or as the repeats come, if turns are quicker)
        assert turns >= int(2.0 / max(turn, repeat)) - 2, (repeat, turn, turns)
    # turns quicker than the repeats: every repeat is a turn, nothing dropped
    assert simulate(0.033, 0.009, 1.0, True)[0] == simulate(0.033, 0.009, 1.0, False)[0]


def test_without_the_filter_they_would():
    turns, after, worst, backlog = simulate(0.033, 0.120, 2.0, False)
    assert after > 10 and worst > 1.0 and backlog > 10  # walks on long after the key is let go


def test_the_game_screen_drops_stale_repeats(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))

    async def run():
        app = game_app("walk")
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await wait_game(pilot)
            g = screen.game
            f = screen.repeats

            async def send(key: str, at: float) -> None:
                ev = events.Key(key, key)
                ev.time = at  # when the terminal driver read it
                app._driver.send_message(ev)
                for _ in range(3):
                    await pilot.pause()

            await pilot.press("l")
            t = g.turn
            assert t == 1
            start, end = f.start, f.end
            await send("l", start - 0.001)  # already waiting when that turn began: stale
            assert g.turn == t and f.dropped == 1
            start, end = f.start, f.end
            await send("l", (start + end) / 2)  # arrived during the turn: kept
            assert g.turn == t + 1
            await send("l", f.start - 0.001)  # stale again
            assert g.turn == t + 1 and f.dropped == 2
            await send("h", f.start - 0.001)  # another action, however old: runs
            assert g.turn == t + 2
            return f.admitted, f.dropped

    assert asyncio.run(run()) == (3, 2)
