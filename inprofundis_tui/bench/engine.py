"""Engine benchmark: ms per tick and cell-updates per second, numba and pure Python.

Each numba scene runs under ``level`` and under ``pressure`` (the default: level + the pressure
pass), interleaved run by run; the pressure row gives its time as a multiple of level's.

Scenes: the generated cave of seed 1 (``generation.caves.generate_cave``) with its water just
released -- the cave a player meets, unsettled -- and the same cave settled to rest; plus the
"flood" stress scene (``bench.scenes.flowing_cave``: water over the upper half of a cave, far
wetter than any generated cave), the "wet 4-5 cave" (``bench.scenes.wet_cave``: a fifth of a
4-5 cave's open cells holding 1..8 units, issues 8 and 9's speed target), and the generated cave with oil and lava
(``bench.scenes.with_oil_and_lava``: the liquids pass's scene), and the same cave holding
every material (``bench.scenes.with_every_material``: every pass on every tick); last, issue
9's pre-settled generated 4096x2048 cave at rest (``make_cave``: the tick pipeline), stepped
one tick per call as the app steps it, and inside one call.  "Cell-updates per second"
counts every cell of the grid once per tick (W x H x ticks / seconds), whether the kernel
visited it or proved it asleep -- the figure a player feels.  Each row also gives the ratio to
a memory-scan floor measured in the same run: numpy ``count_nonzero`` over the same number of
cells.
Every timed call also checks mass: each fluid's total after its ticks equals the total before
plus what reactions created minus what they used up (the ledger; the property tests check it
after every single tick).
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from inprofundis_tui.bench.scenes import (
    flowing_cave,
    water_only,
    wet_cave,
    with_every_material,
    with_oil_and_lava,
)
from inprofundis_tui.bench.timing import Timing, memory_floor
from inprofundis_tui.core.materials import FLUID_NAMES
from inprofundis_tui.simulation.engine import Simulator, compile_kernels

QUICK_SIZES = [(256, 128), (1024, 512)]
FULL_SIZES = [(256, 128), (512, 256), (1024, 512), (2048, 1024), (4096, 2048)]


class MassError(AssertionError):
    pass


def _timed_ticks(world, rules, engine, ticks, repeats):
    """Median seconds per tick over ``repeats`` runs of ``ticks`` ticks from a copy of world."""
    samples = []
    before = world.units()
    for _ in range(repeats):
        w = world.copy()
        sim = Simulator(w, rules=rules, engine=engine)
        t0 = time.perf_counter()
        changed = sim.step(ticks, count="last")
        samples.append((time.perf_counter() - t0) / ticks)
        _check_ledger(before, w, sim)
    return Timing.of(samples), int(changed[-1])


def _check_ledger(before: dict, w, sim) -> None:
    """Every fluid's units, net of what reactions made and used, must be what they were."""
    after = w.units()
    for f, name in enumerate(FLUID_NAMES):
        expect = before[name] + int(sim.ledger[f, 0]) - int(sim.ledger[f, 1])
        if after[name] != expect:
            raise MassError(f"{name} changed: {before[name]} -> {after[name]} "
                            f"(ledger says {expect})")


def _timed_pair(world, rules_pair, ticks, repeats):
    """``_timed_ticks`` for two rulesets, alternating run by run (numba)."""
    samples = ([], [])
    last = [0, 0]
    before = world.units()
    for _ in range(repeats):
        for j, rules in enumerate(rules_pair):
            w = world.copy()
            sim = Simulator(w, rules=rules, engine="numba")
            t0 = time.perf_counter()
            changed = sim.step(ticks, count="last")
            samples[j].append((time.perf_counter() - t0) / ticks)
            last[j] = int(changed[-1])
            _check_ledger(before, w, sim)
    return (Timing.of(samples[0]), last[0]), (Timing.of(samples[1]), last[1])


def _scenes(width, height):
    """(name, world) pairs: the generated cave with its water just released, the same cave
    settled to rest, and the "flood" stress scene (water over the upper half of a cave)."""
    from inprofundis_tui.generation.caves import generate_cave
    from inprofundis_tui.generation.settle import settle_fast

    cave = generate_cave(1, width, height)
    # Generated caves hold sand, boulders, wood and moss since generator 2 (the tick pipeline
    # runs); the water-only copies keep the water kernel's own path measured on the same cave.
    dry = water_only(cave)
    yield "water-only cave, flowing", dry
    rest = dry.copy()
    settle_fast(rest)
    rest.tick = 0
    yield "water-only cave, at rest", rest
    yield "cave, flowing", cave
    rest = cave.copy()
    settle_fast(rest)
    rest.tick = 0
    yield "cave, at rest", rest
    yield "flood, flowing", flowing_cave(width, height, seed=1)
    # Issues 8/9's wet scene: a 4-5 cave, a fifth of its open cells holding 1..8 units.
    yield "wet 4-5 cave, flowing", wet_cave(width, height, seed=1)
    # The same generated cave with a third of its water cells turned into oil and a twentieth
    # into lava (the liquids pass instead of the water kernel; they sort themselves by density).
    yield "cave with oil and lava, flowing", with_oil_and_lava(cave, seed=1)
    # "The living cave": every material and fluid at once, so every pass runs every tick
    # (target: >= 2.5e8 cell-updates/s at 1024x512, numba >= 50x python).
    yield "cave with every material, flowing", with_every_material(cave, seed=1)


def _record(scene, width, height, engine, rules, ticks, timing, changed, floor, world, **extra):
    cells = width * height
    return dict(
        table="engine",
        scene=scene,
        width=width,
        height=height,
        engine=engine,
        rules=rules,
        ticks=ticks,
        ms_per_tick=timing.median * 1e3,
        ms_min=timing.lo * 1e3,
        ms_max=timing.hi * 1e3,
        cells_per_s=cells / timing.median,
        floor_ms=floor.median * 1e3,
        x_floor=timing.median / floor.median,
        changed_last_tick=changed,
        water=world.total_water(),
        mass_exact=True,  # _timed_ticks raises MassError otherwise
        units=world.units(),
        repeats=timing.n,
        **extra,
    )


def engine_table(quick: bool) -> list[dict]:
    compile_kernels()
    sizes = QUICK_SIZES if quick else FULL_SIZES
    repeats = 5 if quick else 7
    records = []
    for width, height in sizes:
        cells = width * height
        ticks = max(4, min(50, 25_000_000 // cells))
        floor = memory_floor(cells)
        for scene_name, world in _scenes(width, height):
            # level and pressure (the default) interleaved, so both see the same machine state.
            (timing, changed), (pt, pchanged) = _timed_pair(world, ("level", "pressure"),
                                                            ticks, repeats)
            records.append(
                _record(scene_name, width, height, "numba", "level", ticks, timing, changed,
                        floor, world)
            )
            records.append(
                _record(scene_name, width, height, "numba", "pressure", ticks, pt, pchanged,
                        floor, world, x_level=pt.median / timing.median)
            )
            if cells <= 256 * 128 and scene_name.endswith("flowing"):
                # The pure-Python engine on the small scenes, both rulesets, against numba on
                # the very same ticks (same run, same machine state).
                for rules in ("level", "classic"):
                    n = 3 if quick else 5
                    py, changed = _timed_ticks(world, rules, "python", 2, n)
                    nb, _ = _timed_ticks(world, rules, "numba", 2, n)
                    records.append(
                        _record(scene_name, width, height, "python", rules, 2, py, changed,
                                floor, world, numba_ms_same_ticks=nb.median * 1e3,
                                numba_speedup=py.median / nb.median)
                    )
    records.extend(rest_per_call_records(100 if quick else 300))
    return records


#: Issue 9's scene: the cave ``generate`` writes (make_cave, pre-settled: sand, boulders, wood,
#: moss -- the tick pipeline), stepped as the app steps it, one tick per call.
REST_SIZE = (4096, 2048)


def rest_per_call_records(repeats: int = 200) -> list[dict]:
    """A pre-settled generated 4096x2048 cave at rest: ms per ``step(1)`` call and per tick of
    one ``step(100)`` call, against numpy ``count_nonzero`` over the same cells (same run).
    Sleep lasts across calls (``simulation/rowsleep.py``), so at rest a tick proves itself
    quiet from what was written since -- nothing -- and costs no scan at all."""
    from inprofundis_tui.generation.settle import make_cave

    width, height = REST_SIZE
    cave = make_cave(1, width, height, depth=1, settle=True)
    floor = memory_floor(width * height)
    records = []
    for rules in ("pressure", "level"):
        w = cave.copy()
        before = w.units()
        sim = Simulator(w, rules=rules, engine="numba")
        sim.step(2)  # the first ticks prove every row quiet (a full scan)
        samples = []
        changed = 0
        for _ in range(repeats):
            t0 = time.perf_counter()
            changed |= int(sim.step(1)[0])
            samples.append(time.perf_counter() - t0)
        per_call = Timing.of(samples)
        long = []
        for _ in range(5):
            t0 = time.perf_counter()
            changed |= int(sim.step(100).max())
            long.append((time.perf_counter() - t0) / 100)
        in_call = Timing.of(long)
        _check_ledger(before, w, sim)
        for mode, t in (("one tick per call", per_call), ("inside one call", in_call)):
            records.append(_record(f"cave at rest (generated), {mode}", width, height, "numba",
                                   rules, 1 if mode.startswith("one") else 100, t, changed,
                                   floor, w, passes=[p.name for p in sim.active_passes()]))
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
        if "x_level" in r:
            extra = f" ({r['x_level']:.2f}x level)"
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

