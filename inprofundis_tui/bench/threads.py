"""Threads (issue 9): ``step(n)`` on one thread against two (``simulation/wavefront.py``).

The scene is the flood (``bench.scenes.flowing_cave``: water over the upper half of a 4-5
cave, water only), stepped ``TICKS`` ticks per call from a copy of the same world, one thread
and two threads interleaved run by run, for the level, classic and pressure rules.  Each row
gives the median ms per tick, the speed-up (one thread's median over two threads'), the CPU
time the process used per tick (every thread's: ``time.process_time``) over the wall time --
how many cores the run actually got on this shared machine --, ``threads_used`` as the
simulator reports it, and whether every run's final world hash and per-tick changed counts
equal one thread's.  Pressure runs one thread whatever is asked (its pass over every water
body before each tick is a barrier: ``docs/threads.md``), so its ratio shows the noise.
Target (issue 9): two threads >= 1.7x one thread under level and classic.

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

from inprofundis_tui.bench.scenes import flowing_cave
from inprofundis_tui.simulation.engine import Simulator, compile_kernels

FULL_SIZE = (4096, 2048)
QUICK_SIZE = (1024, 512)
RULES = ("level", "classic", "pressure")
TARGET = 1.7


def _run(base, rules: str, threads: int, ticks: int):
    w = base.copy()
    sim = Simulator(w, rules=rules, threads=threads)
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


def threads_table(quick: bool, threads: int = 2) -> list[dict]:
    width, height = QUICK_SIZE if quick else FULL_SIZE
    ticks = 16 if quick else 8
    repeats = 3 if quick else 5
    compile_kernels()
    base = flowing_cave(width, height)
    Simulator(base.copy(), "level", threads=threads).step(2)  # load the row-range kernels
    Simulator(base.copy(), "classic", threads=threads).step(2)
    records = []
    for rules in RULES:
        runs = {1: [], threads: [], "2 worlds": []}
        for _ in range(repeats):
            for n in runs:
                if n == "2 worlds":
                    runs[n].append(_run_pair(base, rules, ticks))
                else:
                    runs[n].append(_run(base, rules, n, ticks))
        results = {r[3] for n in (1, threads) for r in runs[n]}
        pair = {h for r in runs["2 worlds"] for h in r[3]}
        one = statistics.median(r[0] for r in runs[1])
        for n in runs:
            ms = statistics.median(r[0] for r in runs[n])
            cpu = statistics.median(r[1] for r in runs[n])
            records.append(dict(
                table="threads", scene="flood (flowing cave, water only)", width=width,
                height=height, rules=rules, engine="numba", ticks=ticks, repeats=repeats,
                threads=n, threads_used=2 if n == "2 worlds" else max(r[2] for r in runs[n]),
                ms_tick=1e3 * ms, cpu_ms_tick=1e3 * cpu, cores_used=cpu / ms,
                speedup=one / ms,
                identical=len(results) == 1 and (n != "2 worlds" or pair == {
                    h[0] for h in results}),
                load=os.getloadavg()[0],
            ))
    return records


def format_table(records: list[dict]) -> str:
    lines = [f"{'rules':<9} {'size':>10} {'threads':>8} {'used':>5} {'ms/tick':>9} "
             f"{'cpu ms/tick':>11} {'cores got':>9} {'speed-up':>8} {'same':>5}  target"]
    for r in records:
        target = ""
        if r["threads"] == "2 worlds":
            target = "(control: the machine's two-thread ceiling)"
        elif r["threads"] > 1:
            if r["rules"] == "pressure":
                target = "(one thread: pressure pass)"
            else:
                target = f">= {TARGET}x: {'met' if r['speedup'] >= TARGET else 'NOT met'}"
        lines.append(
            f"{r['rules']:<9} {r['width']}x{r['height']:<5} {str(r['threads']):>8} "
            f"{r['threads_used']:>5} {r['ms_tick']:>9.2f} {r['cpu_ms_tick']:>11.2f} "
            f"{r['cores_used']:>9.2f} {r['speedup']:>7.2f}x {'yes' if r['identical'] else 'NO':>5}"
            f"  {target}")
    loads = [r["load"] for r in records]
    lines.append(f"(load average during the runs: {min(loads):.1f}..{max(loads):.1f} on "
                 f"{os.cpu_count()} cpus; 'cores got' = process CPU time / wall time)")
    return "\n".join(lines)
