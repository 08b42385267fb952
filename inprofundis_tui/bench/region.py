"""Region mode: run time against error (``inprofundis bench --only region``).

``simulation.region.RegionSimulator`` simulates only a 200x60 view plus a margin and freezes
the rest of the world.  For each scene, margin (0, 8, 16, 32, 64 cells) and tick count N, the
same world runs N ticks twice -- the full simulation and the region mode -- and the table gives:

- ms/tick of each (median of ``REPEATS`` runs, one with ``--quick``; the region's time
  includes its copies and catch-ups) and the speed-up of the region mode over the full
  simulation, run two ways: one ``step(N)`` call (its best case: sleeping lasts the whole
  call) and the same calls as the region run (one ``step(2)`` per view position on the moving
  path, as an app stepping a few ticks per batch);
- misplaced units (``bench.warmup.misplaced_units``, the warm-up table's definition: water
  units not where the full simulation has them, each counted once) inside the view and in the
  whole world, and the view's share;
- a "frozen" row per case: nothing simulated at all, the error that region mode starts from.

Scenes (1024x512, seed 1): ``flowing`` -- ``generate_cave`` with its water released (it flows
everywhere, so the frozen part is wrong everywhere: the whole-world error is mostly the frozen
part's); ``settled`` -- ``make_cave`` (pre-settled) with 16x8 cells of water poured at the top of
the view at tick 0 (the game's case: a world at rest, the player disturbs the view).  The full
run adds the flowing 4096x2048 cave (static view), where the full simulation is too slow for 30
ticks a second.

Paths: ``static`` (the view at the world's centre) and ``moving`` (the view pans right one cell
every 2 ticks, as a player walking), with each catch-up strategy for what comes into view:
``ticks`` (the skipped ticks, at most 200), ``settle`` (quick settle + up to 200 ticks),
``auto`` as the app runs it (the skipped ticks when at most 32, else a quick settle + up to 32
ticks) and ``none``; each catch-up box is the stale strip grown by 32 cells into stale tiles.
Mass is checked after every run (the bench stops if the total water changed).

``region_table(quick)`` returns the records, ``format_table`` prints them with a text plot,
``write_svg(path)`` draws error in the view against ms/tick.  ``python -m
inprofundis_tui.bench.region [--full] [--svg FILE]``.
"""

from __future__ import annotations

import statistics
import time
from html import escape

import numpy as np

from inprofundis_tui.bench.warmup import misplaced_units
from inprofundis_tui.core import materials as M
from inprofundis_tui.generation.caves import generate_cave
from inprofundis_tui.generation.settle import make_cave, settle_fast
from inprofundis_tui.simulation.engine import Simulator, compile_kernels
from inprofundis_tui.simulation.region import RegionSimulator

SEED = 1
VIEW = (200, 60)
MARGINS = (0, 8, 16, 32, 64)
REPEATS = 3  # timed runs per case (1 with --quick: the results are deterministic, only the
#              timing has noise)
STEP_EVERY = 2  # the moving view pans one cell every STEP_EVERY ticks
CATCH_TICKS = 200
APP_CATCH_TICKS = 32  # what game/clock.py uses (catch-ups run under the UI's lock)
#: (label, strategy, catch_ticks) per path.
STATIC = (("ticks", "ticks", CATCH_TICKS),)
MOVING = (("ticks <= 200", "ticks", CATCH_TICKS), ("settle", "settle", CATCH_TICKS),
          ("auto <= 32 (app)", "auto", APP_CATCH_TICKS), ("none", "none", 0))


class MassError(AssertionError):
    pass


def _scene(name: str, width: int, height: int):
    if name == "flowing":
        return generate_cave(SEED, width, height)
    w = make_cave(SEED, width, height)
    vx, vy = _static_view(width, height)
    patch = w.mat[vy:vy + 8, vx + 92:vx + 108]
    open_ = ~M.MATERIALS["solid"][patch]
    liquid = w.liquid_total()[vy:vy + 8, vx + 92:vx + 108]
    w.water[vy:vy + 8, vx + 92:vx + 108][open_] += (M.CAPACITY - liquid[open_]).astype(np.uint8)
    return w


def _static_view(width: int, height: int) -> tuple[int, int]:
    return (width - VIEW[0]) // 2, (height - VIEW[1]) // 2


def _views(path: str, width: int, height: int, ticks: int) -> list[tuple[tuple[int, int], int]]:
    """[(view origin, ticks to run there)] for ``ticks`` ticks along the path."""
    x, y = _static_view(width, height)
    if path == "static":
        return [((x, y), ticks)]
    x = max(0, x - ticks // (2 * STEP_EVERY))  # centred on the static view over the run
    out = []
    done = 0
    while done < ticks:
        n = min(STEP_EVERY, ticks - done)
        out.append(((min(x, width - VIEW[0]), y), n))
        x += 1
        done += n
    return out


def _time(fn, repeats: int = REPEATS) -> tuple[float, object]:
    samples = []
    result = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples), result


def _full(start, calls, repeats):
    """The full simulation over the same ticks, one ``step`` call per entry of ``calls``."""
    def run():
        w = start.copy()
        sim = Simulator(w)
        for n in calls:
            sim.step(n)
        return w
    return _time(run, repeats)


def _region(start, views, margin, strategy, catch_ticks, repeats):
    def run():
        w = start.copy()
        rs = RegionSimulator(w, margin=margin, catch_up=strategy, catch_ticks=catch_ticks,
                             settle=settle_fast)
        for (x, y), n in views:
            rs.set_view(x, y, *VIEW)
            rs.step(n)
        return w, rs
    return _time(run, repeats)


def _errors(world, full, view) -> dict:
    x, y = view
    sl = np.s_[y:y + VIEW[1], x:x + VIEW[0]]
    return dict(
        misplaced_view=misplaced_units(world.water[sl], full.water[sl]),
        view_water=int(full.water[sl].sum(dtype=np.int64)),
        misplaced_world=misplaced_units(world.water, full.water),
        world_water=full.total_water(),
    )


def _cases(quick: bool):
    ticks = (200,) if quick else (200, 1000)
    for n in ticks:
        for scene in ("flowing", "settled"):
            for path, strategies in (("static", STATIC), ("moving", MOVING)):
                yield (scene, 1024, 512, n, path, strategies)
    if not quick:
        yield ("flowing", 4096, 2048, 200, "static", STATIC)


def region_table(quick: bool = True, cases=None) -> list[dict]:
    """The records; ``cases``: (scene, width, height, ticks, path, strategies) tuples instead
    of the standard ones (tests run a small one)."""
    compile_kernels()
    settle_fast(generate_cave(0, 80, 24))  # the placement's kernels
    records: list[dict] = []
    starts: dict = {}
    repeats = 1 if quick else REPEATS
    for scene, width, height, n, path, strategies in (cases or _cases(quick)):
        key = (scene, width, height)
        if key not in starts:
            starts[key] = _scene(scene, width, height)
        start = starts[key]
        total = start.total_water()
        full_s, full = _full(start, [n], repeats)
        views = _views(path, width, height, n)
        if len(views) > 1:
            same_s, same = _full(start, [k for _, k in views], repeats)
            if not same.same_cells(full):  # step(n) == n x step(1): exact sleeping
                raise AssertionError("the full simulation differs between call patterns")
        else:
            same_s = full_s
        final_view = views[-1][0]
        base = dict(scene=scene, width=width, height=height, ticks=n, path=path,
                    full_ms_tick=1000 * full_s / n, full_same_ms_tick=1000 * same_s / n)
        records.append(dict(base, strategy="-", margin=None, region="none", region_share=0.0,
                            ms_tick=0.0, speedup=None, speedup_same=None, catchups=0,
                            catchup_ms=0.0,
                            **_errors(start, full, final_view)))
        for label, strategy, catch_ticks in strategies:
            for margin in MARGINS:
                sec, (w, rs) = _region(start, views, margin, strategy, catch_ticks, repeats)
                if w.total_water() != total:
                    raise MassError(f"region mode changed the water: {total} -> {w.total_water()}")
                r = rs.region
                records.append(dict(
                    base, strategy=label, margin=margin, region=f"{r.width}x{r.height}",
                    region_share=r.cells / (width * height), ms_tick=1000 * sec / n,
                    speedup=full_s / sec if sec > 0 else None,
                    speedup_same=same_s / sec if sec > 0 else None, catchups=rs.catchup_count,
                    catchup_ms=1000 * rs.catchup_seconds,
                    **_errors(w, full, final_view),
                ))
    return records


def _x(v) -> str:
    return "-" if v is None else f"{v:.1f}x"


def _pct(a: int, b: int) -> str:
    return f"{100 * a / b:.2f}%" if b else "-"


def format_table(records: list[dict]) -> str:
    head = ("| scene | size | ticks | view path | catch-up | margin | region | ms/tick |"
            " full ms/tick: 1 call, same calls | speed-up: 1 call, same calls |"
            " misplaced in view | view share | misplaced in world | world share |"
            " catch-ups (ms) |")
    rule = "|---|---|---:|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|"
    rows = [head, rule]
    for r in records:
        frozen = r["margin"] is None
        rows.append(
            f"| {r['scene']} | {r['width']}x{r['height']} | {r['ticks']} | {r['path']} |"
            f" {'frozen (nothing simulated)' if frozen else r['strategy']} |"
            f" {'-' if frozen else r['margin']} | {r['region']} |"
            f" {'-' if frozen else format(r['ms_tick'], '.3f')} |"
            f" {r['full_ms_tick']:.3f}, {r['full_same_ms_tick']:.3f} |"
            f" {'-' if frozen else _x(r['speedup']) + ', ' + _x(r['speedup_same'])} |"
            f" {r['misplaced_view']} | {_pct(r['misplaced_view'], r['view_water'])} |"
            f" {r['misplaced_world']} | {_pct(r['misplaced_world'], r['world_water'])} |"
            f" {'-' if frozen else str(r['catchups']) + ' (' + format(r['catchup_ms'], '.1f') + ')'} |"
        )
    return "\n".join(rows) + "\n\n" + text_plot(records)


def _series(records):
    """Group the non-frozen records into series: (scene, size, ticks, path, strategy)."""
    out: dict = {}
    for r in records:
        if r["margin"] is None:
            continue
        key = (r["scene"], f"{r['width']}x{r['height']}", r["ticks"], r["path"], r["strategy"])
        out.setdefault(key, []).append(r)
    return out


def text_plot(records: list[dict], width: int = 40) -> str:
    """Bars of the view's misplaced share per margin, with ms/tick beside each."""
    lines = ["Misplaced units in the view (share of the view's water) by margin; ms/tick at the right"]
    for key, recs in _series(records).items():
        lines.append(f"{' '.join(str(k) for k in key)}:")
        top = max(max(r["misplaced_view"] / max(r["view_water"], 1) for r in recs), 1e-9)
        for r in recs:
            share = r["misplaced_view"] / max(r["view_water"], 1)
            bar = "#" * int(round(width * share / top))
            lines.append(f"  m={r['margin']:>3} {bar:<{width}} {100 * share:6.2f}%"
                         f"  {r['ms_tick']:.3f} ms")
    return "\n".join(lines)


def write_svg(path, records: list[dict] | None = None) -> str:
    """An SVG plot of the view's misplaced share (y, log) against ms/tick (x, log): one panel
    per scene, size and tick count, one line per view path and catch-up, points labelled by
    margin, the full simulation's ms/tick as a dashed line.  ``records`` default: a fresh
    ``region_table(quick=True)``.  Returns the path written."""
    from pathlib import Path

    records = region_table(True) if records is None else records
    series = _series(records)
    panels: dict = {}
    for key, recs in series.items():
        panels.setdefault(key[:3], []).append((key, recs))
    W_, PH, L, R, T, B = 900, 260, 80, 250, 46, 40
    H_ = 30 + PH * len(panels)
    xs = [r["ms_tick"] for recs in series.values() for r in recs if r["ms_tick"] > 0]
    xs += [r["full_ms_tick"] for r in records]
    lo, hi = np.log10(min(xs) / 1.5), np.log10(max(xs) * 1.5)
    floor = 1e-4  # shares below 0.01% (0 included) are drawn on the axis: log scale
    colours = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e")

    def px(v):
        return L + (np.log10(max(v, 1e-9)) - lo) / (hi - lo) * (W_ - L - R)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W_}" height="{H_}" '
           f'font-family="sans-serif" font-size="11">',
           f'<rect width="{W_}" height="{H_}" fill="white"/>',
           '<text x="10" y="20" font-size="14">Region mode: misplaced water in the 200x60 view'
           ' (share of its water, log) against ms per tick (log); labels: margin</text>']
    for pi, (pkey, items) in enumerate(panels.items()):
        top = 30 + pi * PH
        y_lo, y_hi = top + PH - B, top + T

        def py(v, y_lo=y_lo, y_hi=y_hi):
            f = (np.log10(max(v, floor)) - np.log10(floor)) / -np.log10(floor)
            return y_lo - f * (y_lo - y_hi)

        title = escape(f"{pkey[0]} cave {pkey[1]}, {pkey[2]} ticks")
        out += [f'<text x="{L}" y="{top + 30}" font-size="13">{title}</text>',
                f'<line x1="{L}" y1="{y_lo}" x2="{W_ - R}" y2="{y_lo}" stroke="black"/>',
                f'<line x1="{L}" y1="{y_hi}" x2="{L}" y2="{y_lo}" stroke="black"/>',
                f'<text x="{(L + W_ - R) / 2 - 40}" y="{y_lo + 30}">ms per tick</text>']
        for e in range(int(np.floor(lo)), int(np.ceil(hi)) + 1):
            for m in (1, 2, 5):
                v = m * 10.0 ** e
                if lo <= np.log10(v) <= hi:
                    x = px(v)
                    out.append(f'<line x1="{x:.1f}" y1="{y_lo}" x2="{x:.1f}" y2="{y_lo + 4}" '
                               f'stroke="black"/><text x="{x - 10:.1f}" y="{y_lo + 16}">{v:g}</text>')
        for v in (floor, 1e-3, 1e-2, 1e-1, 1.0):
            y = py(v)
            label = "&lt;=0.01%" if v == floor else f"{100 * v:g}%"
            out.append(f'<line x1="{L - 4}" y1="{y:.1f}" x2="{L}" y2="{y:.1f}" stroke="black"/>'
                       f'<text x="{L - 62}" y="{y + 4:.1f}">{label}</text>')
        fx = px(items[0][1][0]["full_ms_tick"])
        out.append(f'<line x1="{fx:.1f}" y1="{y_hi}" x2="{fx:.1f}" y2="{y_lo}" stroke="black" '
                   f'stroke-dasharray="4 3" stroke-width="0.8"/>'
                   f'<text x="{fx + 3:.1f}" y="{y_hi + 10}">full</text>')
        for i, (key, recs) in enumerate(items):
            c = colours[i % len(colours)]
            pts = [(px(r["ms_tick"]), py(r["misplaced_view"] / max(r["view_water"], 1)),
                    r["margin"]) for r in recs if r["ms_tick"] > 0]
            out.append(f'<polyline fill="none" stroke="{c}" stroke-width="1.5" points="'
                       + " ".join(f"{x:.1f},{y:.1f}" for x, y, _ in pts) + '"/>')
            for x, y, m in pts:
                out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="3" fill="{c}"/>'
                           f'<text x="{x + 4:.1f}" y="{y - 4:.1f}" fill="{c}">{m}</text>')
            ly = y_hi + 16 * i
            out.append(f'<rect x="{W_ - R + 10}" y="{ly - 8}" width="10" height="10" fill="{c}"/>'
                       f'<text x="{W_ - R + 24}" y="{ly + 1}">{escape(key[3] + ", " + key[4])}</text>')
    out.append("</svg>")
    p = Path(path)
    p.write_text("\n".join(out) + "\n", encoding="utf-8")
    return str(p)


def main(argv: list[str] | None = None) -> int:
    import sys

    args = sys.argv[1:] if argv is None else argv
    t = time.perf_counter()
    records = region_table(quick="--full" not in args)
    print(format_table(records))
    if "--svg" in args:
        print(f"\nplot: {write_svg(args[args.index('--svg') + 1], records)}")
    print(f"\n({time.perf_counter() - t:.1f} s, seed {SEED})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
