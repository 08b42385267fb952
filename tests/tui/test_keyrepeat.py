"""Held keys never queue up (tui/keyrepeat.py): the coalescing logic, not its timing.

A discrete simulation of a held key (repeats every R seconds) against turns taking D seconds,
the keys handled one after another as the app's queue does: with the filter, a turn runs for
a repeat only when it was pressed after the last turn ended, so nothing piles up and at most
one turn runs after the key is let go; without it, every queued repeat is a turn.  Then the
game screen itself: a key stamped before the last turn ended is dropped, a fresh one is not.
"""

from __future__ import annotations

import asyncio

from textual import events

from inprofundis_tui.tui.keyrepeat import RepeatFilter

from .gamehelpers import game_app, wait_game


def test_a_repeat_pressed_during_the_turn_is_dropped():
    f = RepeatFilter()
    assert f.admit("right", 0.0)
    f.done("right", 0.050)
    assert not f.admit("right", 0.030)  # pressed while that turn ran: a queued repeat
    assert f.admit("right", 0.060)  # pressed after it: a turn
    f.done("right", 0.100)
    assert f.admit("left", 0.070)  # another action is never dropped
    f.done("left", 0.120)
    assert f.admit("right", 0.110)  # not the last turn's action
    assert f.admit("right", None)  # not from a key (the real-time clock): always runs
    assert (f.admitted, f.dropped) == (5, 1)


def simulate(repeat: float, turn: float, held: float, use_filter: bool):
    """Handle a held key's repeats FIFO; returns (turns, turns after release, worst queue
    wait, longest backlog) -- a turn takes ``turn`` seconds, a drop takes no time."""
    presses = [i * repeat for i in range(int(held / repeat) + 1)]
    f = RepeatFilter()
    clock = 0.0
    turns = after = 0
    worst = backlog = 0.0
    for i, p in enumerate(presses):
        clock = max(clock, p)  # the app handles the key when it is free
        worst = max(worst, clock - p)
        backlog = max(backlog, sum(1 for q in presses[i + 1:] if q <= clock))
        if use_filter and not f.admit("right", p):
            continue
        clock += turn
        f.done("right", clock)
        turns += 1
        if clock - turn >= held:  # started after the key was let go
            after += 1
    return turns, after, worst, backlog


def test_held_keys_never_pile_up_with_the_filter():
    for repeat, turn in ((0.033, 0.050), (0.033, 0.120), (0.010, 0.009), (0.033, 0.009)):
        turns, after, worst, backlog = simulate(repeat, turn, 2.0, True)
        assert after <= 1, (repeat, turn, after)
        assert worst <= turn + 1e-9  # a key never waits more than one turn
        assert backlog <= turn / repeat + 1
        # as fast as turns complete (or as the repeats come, if turns are quicker)
        assert turns >= int(2.0 / max(turn + repeat, repeat)) - 1
    # turns quicker than the repeats: every repeat is a turn, nothing dropped
    assert simulate(0.033, 0.009, 1.0, True)[0] == simulate(0.033, 0.009, 1.0, False)[0]


def test_without_the_filter_they_would():
    turns, after, worst, _ = simulate(0.033, 0.120, 2.0, False)
    assert after > 10 and worst > 1.0  # the explorer walks on long after the key is let go


def test_the_game_screen_drops_a_repeat_that_queued_during_a_turn(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))

    async def run():
        app = game_app("walk")
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await wait_game(pilot)
            g = screen.game

            async def send(key: str, age: float) -> None:
                ev = events.Key(key, key)
                ev.time = screen.repeats.busy_until - age  # pressed before/after the turn ended
                app._driver.send_message(ev)
                for _ in range(3):
                    await pilot.pause()

            await pilot.press("l")
            t = g.turn
            assert t >= 1
            await send("l", 0.001)  # pressed while that turn ran
            assert g.turn == t and screen.repeats.dropped == 1
            await send("l", -0.001)  # pressed after it ended
            assert g.turn > t
            t = g.turn
            await send("h", 0.001)  # another action, even if pressed during the turn
            assert g.turn > t
            return screen.repeats.admitted, screen.repeats.dropped

    assert asyncio.run(run()) == (3, 1)
