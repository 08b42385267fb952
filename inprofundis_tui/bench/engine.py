"""Engine benchmark: ms per tick and cell-updates per second, numba and pure Python.

Scenes (``bench.scenes``): a flowing cave (water just released over the upper part of a
seeded cave) and the same cave at rest.  "Cell-updates per second" counts every cell of the
grid once per tick (W x H x ticks / seconds), whether the kernel visited it or proved it
asleep -- the figure a player feels.  Each row also gives the ratio to a memory-scan floor
measured in the same run: numpy ``count_nonzero`` over the same number of cells.
Every timed call also checks mass: the total water is the same after every tick.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from inprofundis_tui.bench.scenes import flowing_cave
from inprofundis_tui.bench.timing import Timing, memory_floor
from inprofundis_tui.simulation.engine import Simulator, compile_kernels

QUICK_SIZES = [(256, 128), (1024, 512)]
FULL_SIZES = [(256, 128), (512, 256), (1024, 512), (2048, 1024), (4096, 2048)]


class MassError(AssertionError):
    pass


def _timed_ticks(world, rules, engine, ticks, repeats, warm=0):
    """Median seconds per tick over ``repeats`` runs of ``ticks`` ticks from a copy of world."""
    samples = []
    mass = world.total_water()
    for _ in range(repeats):
        w = world.copy()
        sim = Simulator(w, rules=rules, engine=engine)
        if warm:
            sim.step(warm)
        t0 = time.perf_counter()
        changed = sim.step(ticks)
        samples.append((time.perf_counter() - t0) / ticks)
        if w.total_water() != mass:
            raise MassError(f"mass changed: {mass} -> {w.total_water()}")
    return Timing.of(samples), int(changed[-1])


def rest_world(world, rules="level", max_ticks=200_000):
    """The scene stepped to rest (fast settle first when the generator provides one)."""
    w = world.copy()
    try:
        from inprofundis_tui.generation.settle import settle_fast

        settle_fast(w, rules=rules)
    except ImportError:
        pass
    sim = Simulator(w, rules=rules)
    done = 0
    while done < max_ticks:
        ch = sim.step(500)
        done += 500
        if ch[-1] == 0:
            break
    w.tick = 0
    return w, int(ch[-1])


def engine_table(quick: bool) -> list[dict]:
    compile_kernels()
    sizes = QUICK_SIZES if quick else FULL_SIZES
    repeats = 5 if quick else 7
    records = []
    for width, height in sizes:
        cells = width * height
        ticks = max(4, min(40, 20_000_000 // cells))
        floor = memory_floor(cells)
        scene = flowing_cave(width, height, seed=1)
        for scene_name in ("flowing", "at rest"):
            if scene_name == "at rest":
                if quick and cells > 300_000:
                    continue  # reaching rest takes too long for --quick at this size
                scene, left = rest_world(scene)
            timing, changed = _timed_ticks(scene, "level", "numba", ticks, repeats, warm=0)
            records.append(
                dict(
                    table="engine",
                    scene=scene_name,
                    width=width,
                    height=height,
                    engine="numba",
                    rules="level",
                    ticks=ticks,
                    ms_per_tick=timing.median * 1e3,
                    ms_min=timing.lo * 1e3,
                    ms_max=timing.hi * 1e3,
                    cells_per_s=cells / timing.median,
                    floor_ms=floor.median * 1e3,
                    x_floor=timing.median / floor.median,
                    changed_last_tick=changed,
                    water=scene.total_water(),
                    mass_exact=True,
                    repeats=timing.n,
                )
            )
        if cells <= 256 * 128:
            # The pure-Python engine on the small scene, both rulesets, against numba on the
            # very same ticks (same run, same machine state).
            scene_flow = flowing_cave(width, height, seed=1)
            for rules in ("level", "classic"):
                py, changed = _timed_ticks(scene_flow, rules, "python", 2, 3 if quick else 5)
                nb, _ = _timed_ticks(scene_flow, rules, "numba", 2, 3 if quick else 5)
                records.append(
                    dict(
                        table="engine",
                        scene="flowing",
                        width=width,
                        height=height,
                        engine="python",
                        rules=rules,
                        ticks=2,
                        ms_per_tick=py.median * 1e3,
                        ms_min=py.lo * 1e3,
                        ms_max=py.hi * 1e3,
                        cells_per_s=cells / py.median,
                        floor_ms=floor.median * 1e3,
                        x_floor=py.median / floor.median,
                        numba_ms_same_ticks=nb.median * 1e3,
                        numba_speedup=py.median / nb.median,
                        changed_last_tick=changed,
                        water=scene_flow.total_water(),
                        mass_exact=True,
                        repeats=py.n,
                    )
                )
    return records


def warm_start_table(repeats: int = 5) -> list[dict]:
    """Whole-process time of ``inprofundis sim`` on a small level with the JIT cache warm."""
    level = Path(__file__).resolve().parents[2] / "levels" / "u_tube.txt"
    if not level.exists():
        candidates = sorted((Path(__file__).resolve().parents[2] / "levels").glob("*.txt"))
        if not candidates:
            return []
        level = min(candidates, key=lambda p: p.stat().st_size)
    cmd = [sys.executable, "-m", "inprofundis_tui", "sim", str(level), "--ticks", "100"]
    subprocess.run(cmd, capture_output=True, check=True)  # fill the cache
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True)
        samples.append(time.perf_counter() - t0)
    t = Timing.of(samples)
    return [
        dict(
            table="warm start",
            command=" ".join(["inprofundis", "sim", f"levels/{level.name}", "--ticks", "100"]),
            seconds=t.median,
            s_min=t.lo,
            s_max=t.hi,
            repeats=t.n,
        )
    ]


def format_engine(records: list[dict]) -> str:
    lines = [
        "| scene | size | engine | rules | ms/tick median (min-max) | cell-updates/s | x floor | changed |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in records:
        if r["table"] != "engine":
            continue
        extra = ""
        if "numba_speedup" in r:
            extra = f" (numba {r['numba_speedup']:.0f}x faster)"
        lines.append(
            f"| {r['scene']} | {r['width']}x{r['height']} | {r['engine']}{extra} | {r['rules']} | "
            f"{r['ms_per_tick']:.3f} ({r['ms_min']:.3f}-{r['ms_max']:.3f}) | "
            f"{r['cells_per_s']:.3g} | {r['x_floor']:.1f} | {r['changed_last_tick']} |"
        )
    return "\n".join(lines)


def format_warm(records: list[dict]) -> str:
    lines = ["| command | seconds median (min-max) |", "|---|---|"]
    for r in records:
        lines.append(f"| `{r['command']}` | {r['seconds']:.3f} ({r['s_min']:.3f}-{r['s_max']:.3f}) |")
    return "\n".join(lines)


def mass_ok(records) -> bool:
    return all(r.get("mass_exact", True) for r in records)

