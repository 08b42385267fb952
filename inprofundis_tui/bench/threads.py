"""Threads (issue 9): ``step(n)`` on one thread against two (``simulation/wavefront.py``).

The scene is the flood (``bench.scenes.flowing_cave``: water over the upper half of a 4-5
cave, water only), stepped ``TICKS`` ticks per call from a copy of the same world, one thread
and two threads interleaved run by run, for the level, classic and pressure rules.  Each row
gives the median ms per tick, the speed-up (one thread's median over two threads'), the CPU
time the process used per tick (every thread's: ``time.process_time``) over the wall time --
how many cores the run actually got on this shared machine --, ``threads_used`` as the
simulator reports it, and whether every run's final world hash and per-tick changed counts
equal one thread's.  Under pressure each tick's pass is built bottom-up behind the tick
before (``simulation/pressure_up.py``), at about twice the one-thread pass's CPU time.
Target (issue 9): two threads >= 1.7x one thread.

A second scene, issue 9's wet target: the wet 4-5 cave at 1024x512 (``bench.scenes.wet_cave``:
a fifth of its open cells holding 1..8 units), under the default rules (``pressure``) and
``level``, one thread against the default thread count (every core, as ``sim`` and the app
run; "default" in the records), ``WET_TICKS`` ticks a call.  Target: <= 1.2 ms a tick with
default threads (3x the samf1986/falling-sand peer's ~3.6 ms on such a cave here).

A control row per ruleset ("2 worlds"): two independent copies of the world stepped at once on
two threads, one thread each (nothing shared, no handshakes), time per tick = wall time over
both worlds' ticks.  Its speed-up is what this machine gives two threads at that moment (a
shared VM's second core is not always a free one), the ceiling for the wavefront's.
"""

from __future__ import annotations

import os
import statistics
import threading
import time

from inprofundis_tui.bench.scenes import flowing_cave, wet_cave
from inprofundis_tui.simulation.engine import Simulator, compile_kernels

FULL_SIZE = (4096, 2048)
QUICK_SIZE = (1024, 512)
RULES = ("level", "classic", "pressure")
TARGET = 1.7
WET_SIZE = (1024, 512)
WET_TICKS = 47  # (the engine table's ticks a call at this size)
WET_TARGET_MS = 1.2


def _run(base, rules: str, threads, ticks: int):
    """One call of ``ticks`` ticks on a copy of ``base`` (``threads`` None: every core, the
    default of ``sim`` and the app)."""
    w = base.copy()
    sim = Simulator(w, rules=rules, threads=threads if threads is not None else
                    (os.cpu_count() or 1))
    c0, t0 = time.process_time(), time.perf_counter()
    changed = sim.step(ticks)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    return wall / ticks, cpu / ticks, sim.threads_used, (w.state_hash(), tuple(changed.tolist()))


def _run_pair(base, rules: str, ticks: int):
    """The control: two copies stepped at once, one thread each."""
    ws = [base.copy(), base.copy()]
    th = [threading.Thread(target=lambda w=w: Simulator(w, rules=rules).step(ticks))
          for w in ws]
    c0, t0 = time.process_time(), time.perf_counter()
    for t in th:
        t.start()
    for t in th:
        t.join()
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    return wall / (2 * ticks), cpu / (2 * ticks), 1, (ws[0].state_hash(), ws[1].state_hash())


def _rows(scene: str, base, rules_list, counts, ticks: int, repeats: int) -> list[dict]:
    """Interleaved runs of ``base`` for each ruleset and thread count (``counts``: 1 first; an
    int, None for the default, or "2 worlds" for the control), one record each."""
    height, width = base.water.shape
    records = []
    for rules in rules_list:
        runs = {n: [] for n in counts}
        for _ in range(repeats):
            for n in runs:
                if n == "2 worlds":
                    runs[n].append(_run_pair(base, rules, ticks))
                else:
                    runs[n].append(_run(base, rules, n, ticks))
        results = {r[3] for n in counts if n != "2 worlds" for r in runs[n]}
        pair = {h for r in runs.get("2 worlds", []) for h in r[3]}
        one = statistics.median(r[0] for r in runs[1])
        for n in runs:
            ms = statistics.median(r[0] for r in runs[n])
            cpu = statistics.median(r[1] for r in runs[n])
            records.append(dict(
                table="threads", scene=scene, width=width, height=height, rules=rules,
                engine="numba", ticks=ticks, repeats=repeats,
                threads="default" if n is None else n,
                threads_used=2 if n == "2 worlds" else max(r[2] for r in runs[n]),
                ms_tick=1e3 * ms, cpu_ms_tick=1e3 * cpu, cores_used=cpu / ms,
                speedup=one / ms,
                identical=len(results) == 1 and (n != "2 worlds" or pair == {
                    h[0] for h in results}),
                load=os.getloadavg()[0],
            ))
    return records


def threads_table(quick: bool, threads: int = 2) -> list[dict]:
    width, height = QUICK_SIZE if quick else FULL_SIZE
    ticks = 16 if quick else 8
    repeats = 3 if quick else 5
    compile_kernels()
    base = flowing_cave(width, height)
    Simulator(base.copy(), "level", threads=threads).step(2)  # load the row-range kernels
    Simulator(base.copy(), "classic", threads=threads).step(2)
    records = _rows("flood (flowing cave, water only)", base, RULES, (1, threads, "2 worlds"),
                    ticks, repeats)
    wet = wet_cave(*WET_SIZE, seed=1)
    records += _rows("wet 4-5 cave", wet, ("pressure", "level"), (1, None), WET_TICKS,
                     3 if quick else 5)
    return records


def format_table(records: list[dict]) -> str:
    lines = [f"{'scene':<6} {'rules':<9} {'size':>10} {'threads':>8} {'used':>5} "
             f"{'ms/tick':>9} {'cpu ms/tick':>11} {'cores got':>9} {'speed-up':>8} "
             f"{'same':>5}  target"]
    for r in records:
        target = ""
        wet = r["scene"].startswith("wet")
        if wet:
            if r["threads"] == "default":  # (the one-thread row is its reference)
                ok = r["ms_tick"] <= WET_TARGET_MS
                target = f"<= {WET_TARGET_MS} ms: {'met' if ok else 'NOT met'}"
        elif r["threads"] == "2 worlds":
            target = "(control: the machine's two-thread ceiling)"
        elif r["threads"] > 1:
            target = f">= {TARGET}x: {'met' if r['speedup'] >= TARGET else 'NOT met'}"
        lines.append(
            f"{'wet' if wet else 'flood':<6} {r['rules']:<9} {r['width']}x{r['height']:<5} "
            f"{str(r['threads']):>8} {r['threads_used']:>5} {r['ms_tick']:>9.2f} "
            f"{r['cpu_ms_tick']:>11.2f} {r['cores_used']:>9.2f} {r['speedup']:>7.2f}x "
            f"{'yes' if r['identical'] else 'NO':>5}"
            f"  {target}")
    loads = [r["load"] for r in records]
    lines.append(f"(load average during the runs: {min(loads):.1f}..{max(loads):.1f} on "
                 f"{os.cpu_count()} cpus; 'cores got' = process CPU time / wall time)")
    return "\n".join(lines)
