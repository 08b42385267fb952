"""Pressure: run time against error, for each method and parameter.

For every pressure scene of ``levels/`` (U-tube, vessels, tall U-tube, pipes, reservoir drain,
waterfall into a pool) and for the generated cave of seed 1 with its water just released, each
*method* runs from the same start:

- ``level``: today's rules without pressure (the baseline: the legs never level);
- ``pressure u=U e=E``: the pressure ruleset with at most U units per move and a pass on every
  E-th tick (``simulation/pressure.py``; the default ruleset is u=8 e=1).

Recorded: ticks and seconds (simulation only) until the legs are level (difference <= 1 unit)
and until at rest, and the final difference in units.  For a level the *difference* is max - min
of the SPEC surface heights of the columns that form one body at rest (``LEGS``); for the cave,
the largest spread of the surfaces resting on any one body of full cells (``max_body_spread``).
A *rest* tick is one that changed nothing on which the pass ran (with E > 1 a tick between
passes proves nothing).  ``curves`` keep (ticks, seconds, difference) checkpoints for the plot.

``pressure_table(quick)`` returns the records, ``format_table`` prints them, ``text_plot`` and
``write_svg`` draw the curves (``inprofundis bench --plot DIR``).  Run
``python -m inprofundis_tui.bench.pressure [--full] [--plot DIR]`` to see it alone.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.jitconfig import kernel
from inprofundis_tui.core.levelfile import read_level
from inprofundis_tui.simulation import water as W
from inprofundis_tui.simulation.engine import compile_kernels, seed32

LEVELS_DIR = Path(__file__).resolve().parents[2] / "levels"
CAP = M.CAPACITY
#: level -> groups of columns that are one connected body at rest (legs, vessels, shafts).
LEGS = {
    "u_tube.txt": [[4, 5, 14, 15]],
    "vessels.txt": [list(range(3, 11)) + [14, 15, 16, 21]],
    "tall_u_tube.txt": [[4, 5, 7, 8]],
    "pipes.txt": [[2, 3, 4, 5, 16, 17], [22, 23, 24, 25, 26, 29]],
    "reservoir_drain.txt": [list(range(3, 13)) + [20, 21, 22]],
    "waterfall_pool.txt": [list(range(1, 39))],
}
#: (rules, units per move, every E-th tick); None for the level baseline.
METHODS = (
    ("level", None, None),
    ("pressure", 1, 1),
    ("pressure", 2, 1),
    ("pressure", 4, 1),
    ("pressure", 8, 1),
    ("pressure", 8, 2),
    ("pressure", 8, 4),
    ("pressure", 8, 16),
)
LEVEL_BUDGET = 3000
LEVEL_CHUNK = 5
CAVE_SEED = 1
QUICK_CAVES = ((256, 128),)
FULL_CAVES = ((256, 128), (1024, 512))
CAVE_BUDGET = 60000
CAVE_SECONDS = 30.0


def method_name(rules, units, every) -> str:
    return rules if units is None else f"{rules} u={units} e={every}"


class ParamSim:
    """Like ``engine.Simulator`` (numba), but with explicit pressure parameters."""

    def __init__(self, world, rules: str, units: int | None, every: int | None):
        self.world = world
        self.rules_id = W.RULESET_NAMES[rules]
        self.units = units if units is not None else W.P_UNITS
        self.every = every if every is not None else 1
        h, w = world.height, world.width
        self.solid = M.SOLID.copy()
        self.mark = np.zeros(w, np.int64)
        self.touch = np.zeros((8, w), np.int64)
        self.tcnt = np.zeros(2, np.int64)
        self.segstate = np.zeros((7, h + 1, (w + W.SEG - 1) // W.SEG), np.int64)
        self.psave = np.zeros((4, h, w), np.uint8)
        self.pvalid = np.zeros(2, np.int64)

    def step(self, n: int) -> np.ndarray:
        wd = self.world
        out = np.zeros(n, np.int64)
        W.water_ticks_with_jit(wd.mat, wd.water, wd.flags, self.solid, seed32(wd.seed), wd.tick,
                               self.rules_id, self.mark, self.touch, self.tcnt, self.segstate,
                               out, self.units, self.every, self.psave, self.pvalid, 1)
        wd.tick += n
        return out

    def rest_index(self, tick0: int, changed: np.ndarray) -> int | None:
        """Index of the first tick of ``changed`` (ticks from tick0) that proves rest."""
        for i in np.nonzero(changed == 0)[0]:
            if self.rules_id != W.RULES_PRESSURE or (tick0 + int(i)) % self.every == 0:
                return int(i)
        return None


def leg_difference(world, groups) -> int:
    """Max over groups of (max - min) column surface heights (top water cell; dry: 0)."""
    h = world.height
    worst = 0
    for cols in groups:
        s = []
        for x in cols:
            wet = np.nonzero(world.water[:, x])[0]
            s.append(CAP * (h - 1 - int(wet[0])) + int(world.water[wet[0], x]) if len(wet) else 0)
        worst = max(worst, max(s) - min(s))
    return worst


@kernel
def max_body_spread(water, mat, solid):
    """Largest (max - min) surface height over the open, not-full cells resting on one body
    (a 4-connected component of full cells); 0 when every body is perfectly level."""
    H, Wd = water.shape
    label = np.full((H, Wd), -1, np.int64)
    stack = np.empty(H * Wd, np.int64)
    worst = 0
    n = 0
    for y0 in range(H):
        for x0 in range(Wd):
            if water[y0, x0] != 8 or label[y0, x0] >= 0:
                continue
            label[y0, x0] = n
            sp = 0
            stack[sp] = y0 * Wd + x0
            sp += 1
            lo = 1 << 40
            hi = -1
            while sp > 0:
                sp -= 1
                y = stack[sp] // Wd
                x = stack[sp] - y * Wd
                if y > 0 and solid[mat[y - 1, x]] == 0 and water[y - 1, x] < 8:
                    s = 8 * (H - y) + int(water[y - 1, x])
                    lo = min(lo, s)
                    hi = max(hi, s)
                for d in range(4):
                    yy = y + (1 if d == 0 else (-1 if d == 1 else 0))
                    xx = x + (1 if d == 2 else (-1 if d == 3 else 0))
                    if 0 <= yy < H and 0 <= xx < Wd and label[yy, xx] < 0 and water[yy, xx] == 8:
                        label[yy, xx] = n
                        stack[sp] = yy * Wd + xx
                        sp += 1
            if hi >= 0 and hi - lo > worst:
                worst = hi - lo
            n += 1
    return worst


def _run(scene, size, start, method, error, budget, chunk, max_seconds):
    rules, units, every = method
    world = start.copy()
    total = world.total_water()
    sim = ParamSim(world, rules, units, every)
    seconds = 0.0
    ticks = 0
    level_at = None
    level_s = None
    rest_at = None
    rest_s = None
    err = error(world)
    curve = [(0, 0.0, err)]
    while ticks < budget and seconds < max_seconds:
        n = min(chunk, budget - ticks)
        t0 = time.perf_counter()
        changed = sim.step(n)
        seconds += time.perf_counter() - t0
        if world.total_water() != total:
            raise AssertionError(f"{scene}: mass changed under {method_name(*method)}")
        ri = sim.rest_index(world.tick - n, changed)
        ticks += n
        err = error(world)
        curve.append((ticks, seconds, err))
        if level_at is None and err <= 1:
            level_at, level_s = ticks, seconds
        if ri is not None:
            rest_at = ticks - n + ri + 1
            rest_s = seconds
            break
    return dict(
        table="pressure",
        scene=scene,
        size=size,
        method=method_name(*method),
        rules=rules,
        units=units,
        every=every,
        ticks_to_level=level_at,
        seconds_to_level=level_s,
        ticks_to_rest=rest_at,
        seconds_to_rest=rest_s,
        ticks=ticks,
        seconds=seconds,
        difference=err,
        at_rest=rest_at is not None,
        water=world.total_water(),
        curve=curve,
    )


def pressure_table(quick: bool = True) -> list[dict]:
    compile_kernels()
    tiny = read_level(LEVELS_DIR / "u_tube.txt")
    for m in METHODS:
        ParamSim(tiny.copy(), *m).step(2)  # compile outside the timings
    max_body_spread(tiny.water, tiny.mat, M.SOLID)
    records = []
    for name, groups in LEGS.items():
        start = read_level(LEVELS_DIR / name)
        size = f"{start.width}x{start.height}"
        for m in METHODS:
            records.append(_run(name.removesuffix(".txt"), size, start, m,
                                lambda w, g=groups: leg_difference(w, g), LEVEL_BUDGET,
                                LEVEL_CHUNK, 60.0))
    from inprofundis_tui.generation.caves import generate_cave

    for width, height in QUICK_CAVES if quick else FULL_CAVES:
        start = generate_cave(CAVE_SEED, width, height)
        chunk = 25 if width * height <= 256 * 128 else 100
        for m in METHODS:
            records.append(_run(f"cave seed {CAVE_SEED}", f"{width}x{height}", start, m,
                                lambda w: int(max_body_spread(w.water, w.mat, M.SOLID)),
                                CAVE_BUDGET, chunk, CAVE_SECONDS))
    return records


def _fmt(v, spec):
    return "-" if v is None else format(v, spec)


def format_table(records: list[dict]) -> str:
    lines = [
        "| scene | size | method | ticks to level | s to level | ticks to rest | s to rest |"
        " difference (units) | at rest |",
        "|---|---|---|---:|---:|---:|---:|---:|---|",
    ]
    for r in records:
        if r.get("table") != "pressure":
            continue
        lines.append(
            f"| {r['scene']} | {r['size']} | {r['method']} | {_fmt(r['ticks_to_level'], 'd')} |"
            f" {_fmt(r['seconds_to_level'], '.4f')} | {_fmt(r['ticks_to_rest'], 'd')} |"
            f" {_fmt(r['seconds_to_rest'], '.4f')} | {r['difference']} |"
            f" {'yes' if r['at_rest'] else 'no'} |"
        )
    return "\n".join(lines)


# ---------------------------------------------------------------- plots
#: The two panels: (title, scene, x key of the curve: 0 ticks / 1 seconds).
PANELS = (("tall U-tube: leg difference (units) against ticks", "tall_u_tube", 0),
          ("cave seed 1, 256x128: largest body spread (units) against seconds",
           f"cave seed {CAVE_SEED}", 1))
MARKS = "LabcdEFG"  # one letter per method, in METHODS order
COLOURS = ("#888888", "#1f77b4", "#2ca02c", "#17becf", "#d62728", "#9467bd", "#ff7f0e", "#8c564b")


def _panel_series(records, scene, xi):
    out = []
    for r in records:
        if r.get("table") == "pressure" and r["scene"] == scene and r["size"] in (
                "14x30", "256x128"):
            pts = [(p[xi], p[2]) for p in r["curve"]]
            out.append((r["method"], pts))
    return out


def _ylog(v):
    return float(np.log10(1 + v))


def text_plot(records: list[dict], width: int = 64, height: int = 14) -> str:
    """Both panels as character plots (y: log scale of 1 + difference)."""
    blocks = []
    for title, scene, xi in PANELS:
        series = _panel_series(records, scene, xi)
        if not series:
            continue
        xmax = max(max(p[0] for p in pts) for _m, pts in series) or 1
        ymax = max(max(_ylog(p[1]) for p in pts) for _m, pts in series) or 1
        grid = [[" "] * width for _ in range(height)]
        for k, (_m, pts) in enumerate(series):
            for x, y in pts:
                cx = min(width - 1, int(x / xmax * (width - 1)))
                cy = height - 1 - min(height - 1, int(_ylog(y) / ymax * (height - 1)))
                grid[cy][cx] = MARKS[k % len(MARKS)]
        unit = "ticks" if xi == 0 else "s"
        top = f"{10 ** ymax - 1:.0f}"
        lines = [title]
        for i, row in enumerate(grid):
            label = top if i == 0 else ("0" if i == height - 1 else "")
            lines.append(f"{label:>6} |" + "".join(row))
        lines.append(" " * 7 + "+" + "-" * width)
        lines.append(" " * 8 + f"0{'':>{width - len(f'{xmax:g} {unit}') - 1}}{xmax:g} {unit}")
        lines.append("        " + "  ".join(f"{MARKS[k % len(MARKS)]}={m}"
                                             for k, (m, _p) in enumerate(series)))
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


def write_svg(records: list[dict], path: Path) -> Path:
    """The two panels as one SVG file (hand-written: no plotting dependency)."""
    pw, ph, ml, mt, mb = 560, 300, 60, 40, 50
    panels = [p for p in PANELS if _panel_series(records, p[1], p[2])]
    total_h = (ph + mt + mb) * len(panels) + 20
    total_w = pw + ml + 230
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{total_w}" height="{total_h}" '
           f'font-family="sans-serif" font-size="12">',
           f'<rect width="{total_w}" height="{total_h}" fill="white"/>']
    for i, (title, scene, xi) in enumerate(panels):
        series = _panel_series(records, scene, xi)
        oy = i * (ph + mt + mb) + mt
        xmax = max(max(p[0] for p in pts) for _m, pts in series) or 1
        ymax = max(max(_ylog(p[1]) for p in pts) for _m, pts in series) or 1
        out.append(f'<text x="{ml}" y="{oy - 14}" font-size="14">{title}</text>')
        out.append(f'<rect x="{ml}" y="{oy}" width="{pw}" height="{ph}" fill="none" '
                   f'stroke="black"/>')
        for v in (0, 1, 3, 10, 30, 100, 300, 1000):
            if _ylog(v) <= ymax:
                yy = oy + ph - _ylog(v) / ymax * ph
                out.append(f'<line x1="{ml}" x2="{ml + pw}" y1="{yy:.1f}" y2="{yy:.1f}" '
                           f'stroke="#eeeeee"/><text x="{ml - 6}" y="{yy + 4:.1f}" '
                           f'text-anchor="end">{v}</text>')
        unit = "ticks" if xi == 0 else "seconds"
        for f in (0, 0.25, 0.5, 0.75, 1):
            xx = ml + f * pw
            out.append(f'<text x="{xx:.1f}" y="{oy + ph + 16}" text-anchor="middle">'
                       f'{f * xmax:.4g}</text>')
        out.append(f'<text x="{ml + pw / 2}" y="{oy + ph + 34}" text-anchor="middle">{unit}'
                   f'</text>')
        for k, (m, pts) in enumerate(series):
            c = COLOURS[k % len(COLOURS)]
            xy = " ".join(f"{ml + x / xmax * pw:.1f},{oy + ph - _ylog(y) / ymax * ph:.1f}"
                          for x, y in pts)
            out.append(f'<polyline points="{xy}" fill="none" stroke="{c}" stroke-width="1.5"/>')
            out.append(f'<text x="{ml + pw + 12}" y="{oy + 14 + 16 * k}" fill="{c}">{m}</text>')
    out.append("</svg>")
    path.write_text("\n".join(out) + "\n", encoding="utf-8")
    return path


def main(argv: list[str] | None = None) -> int:
    import sys

    args = sys.argv[1:] if argv is None else argv
    t = time.perf_counter()
    records = pressure_table(quick="--full" not in args)
    print(format_table(records))
    print()
    print(text_plot(records))
    if "--plot" in args:
        d = Path(args[args.index("--plot") + 1])
        d.mkdir(parents=True, exist_ok=True)
        print(f"\nwrote {write_svg(records, d / 'pressure.svg')}")
    print(f"\n({time.perf_counter() - t:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
