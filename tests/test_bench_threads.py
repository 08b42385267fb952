"""The threads table's rows (``bench/threads.py``), on a small world: the records it builds and
the verdicts the table prints.  (Its timings belong to ``inprofundis bench --only threads``.)"""

from __future__ import annotations

from inprofundis_tui.bench import threads as T
from inprofundis_tui.bench.scenes import wet_cave


def test_rows_record_every_thread_count_with_equal_results():
    world = wet_cave(96, 48, seed=3)
    recs = T._rows("wet 4-5 cave", world, ("pressure", "level"), (1, None), 3, 1)
    assert [(r["rules"], r["threads"]) for r in recs] == [
        ("pressure", 1), ("pressure", "default"), ("level", 1), ("level", "default")]
    assert all(r["identical"] and r["width"] == 96 and r["height"] == 48 for r in recs)
    assert all(r["threads_used"] == 1 for r in recs)  # (under thread_min_cells: one thread)
    assert recs[0]["speedup"] == 1.0


def _rec(scene, rules, threads, ms, speedup=1.0):
    return dict(scene=scene, rules=rules, width=1024, height=512, threads=threads,
                threads_used=1, ms_tick=ms, cpu_ms_tick=ms, cores_used=1.0, speedup=speedup,
                identical=True, load=0.5)


def test_the_table_names_each_target_and_its_verdict():
    text = T.format_table([
        _rec("flood (flowing cave, water only)", "level", 2, 10.0, 1.75),
        _rec("flood (flowing cave, water only)", "classic", 2, 10.0, 1.5),
        _rec("flood (flowing cave, water only)", "level", "2 worlds", 9.0, 1.9),
        _rec("flood (flowing cave, water only)", "pressure", 2, 30.0, 1.25),
        _rec("wet 4-5 cave", "pressure", "default", 2.0),
        _rec("wet 4-5 cave", "level", "default", 1.1),
    ]).splitlines()
    assert text[1].startswith("flood") and text[1].endswith(">= 1.7x: met")
    assert text[2].endswith(">= 1.7x: NOT met")
    assert "control" in text[3]
    assert text[4].endswith(">= 1.7x: NOT met")  # (pressure: judged like the others now)
    assert text[5].startswith("wet") and text[5].endswith("<= 1.2 ms: NOT met")
    assert text[6].endswith("<= 1.2 ms: met")
