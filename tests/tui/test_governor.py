"""Over SSH the frame rate follows the link: halved while writes queue up, raised when calm."""

import asyncio

from inprofundis_tui.tui.governor import FrameGovernor


def test_halves_on_backlog_and_recovers_after_calm():
    g = FrameGovernor(20, floor=5, calm_s=2.0)
    assert g.observe(0, 0.0) is None and g.fps == 20  # fast link: nothing changes
    assert g.observe(3, 0.25) == 10
    assert g.observe(2, 0.5) == 5
    assert g.observe(9, 0.75) is None and g.fps == 5  # never below the floor
    assert g.observe(0, 1.0) is None  # calm, but not for long yet
    assert g.observe(1, 2.0) is None  # one write waiting: not calm, not congested
    assert g.observe(0, 3.9) is None
    assert g.observe(0, 4.1) == 7  # 2 s calm: up by half
    assert g.observe(0, 6.2) == 10
    for t in range(7, 30, 2):
        g.observe(0, float(t))
    assert g.fps == 20  # back at the cap, never above


def test_the_cave_screen_slows_its_frame_timer_when_writes_queue(monkeypatch):
    from inprofundis_tui.tui.screens import cave
    from inprofundis_tui.tui.app import InProfundisApp
    from inprofundis_tui.tui.options import Options
    from inprofundis_tui.core.levelfile import read_level

    from .helpers import DATA_LEVELS, wait_cave

    monkeypatch.setenv("SSH_CONNECTION", "10.0.0.1 5000 10.0.0.2 22")
    monkeypatch.setattr(cave, "writer_backlog", lambda app: 4)

    async def run():
        world = read_level(DATA_LEVELS / "pond.txt")
        app = InProfundisApp(Options(world=world, start="play", title="t", paused=True, fps=20))
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await wait_cave(pilot)
            assert screen._governor is not None
            screen._last_panel = 0.0
            screen.frame()
            interval, fps = screen._timer._interval, screen._governor.fps
            await pilot.press("q")
        return interval, fps

    interval, fps = asyncio.run(run())
    assert fps <= 10  # halved at least once (the first frame observes too)
    assert abs(interval - 1 / fps) < 1e-9  # the frame timer runs at the governor's rate


def test_the_cave_screen_slows_its_frames_at_rest_and_recovers_on_an_action():
    """Idle CPU (issue 9): with nothing drawn and nothing moving for IDLE_AFTER s the frame
    timer runs at IDLE_FPS; the next action (or a drawn row) brings the full rate back."""
    import time

    from inprofundis_tui.tui.screens import cave
    from inprofundis_tui.tui.app import InProfundisApp
    from inprofundis_tui.tui.options import Options
    from inprofundis_tui.core.levelfile import read_level

    from .helpers import DATA_LEVELS, wait_cave

    async def run():
        world = read_level(DATA_LEVELS / "pond.txt")
        app = InProfundisApp(Options(world=world, start="play", title="t", paused=True, fps=30))
        seen = []
        async with app.run_test(size=(80, 24)) as pilot:
            screen = await wait_cave(pilot)
            seen.append(screen._timer._interval)
            screen.frame()  # just drawn: still busy
            seen.append(screen._timer._interval)
            screen._busy_at = time.monotonic() - cave.IDLE_AFTER - 0.1
            screen.frame()  # nothing drawn, paused world: idle
            seen.append(screen._timer._interval)
            await pilot.press("right")  # an action redraws: full rate again
            seen.append(screen._timer._interval)
            await pilot.press("q")
        return seen

    full, busy, idle, again = asyncio.run(run())
    assert abs(full - 1 / 30) < 1e-9 and abs(busy - 1 / 30) < 1e-9
    assert abs(idle - 1 / cave.IDLE_FPS) < 1e-9
    assert abs(again - 1 / 30) < 1e-9
