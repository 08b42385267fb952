"""Region mode in the app: the status bar says so and the runner follows the map's view."""

import numpy as np

from .helpers import ROOT, cave_app, screen_text, wait_cave

BIG = ROOT / "levels" / "big_cave.txt"


async def test_status_bar_shows_region_mode_and_the_runner_follows_the_view():
    app = cave_app(BIG)
    async with app.run_test(size=(80, 24)) as pilot:
        cave = await wait_cave(pilot)
        r = cave.runner
        assert "simulating view" not in screen_text(app)  # a small world runs whole
        r.region_mode = "on"  # what "auto" does when the world is too big for the rate
        r.region_active = True
        r.regional.mark_current()
        world = cave.world
        before = world.cells.copy()
        await pilot.press("full_stop")
        assert world.tick == 1
        assert r.view == cave.map.view_origin()
        assert f"simulating view \u00b1 {r.regional.margin}" in screen_text(app)
        reg = r.regional.region
        outside = np.ones(world.water.shape, bool)
        outside[reg.y0:reg.y1, reg.x0:reg.x1] = False
        assert outside.any()  # the view and its margin are smaller than the world
        assert np.array_equal(world.cells[:, outside], before[:, outside])
