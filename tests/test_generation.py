"""The cave generator (generation/caves.py and friends), the seed catalog and ``generate``."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import format_level, read_level
from inprofundis_tui.generation.caves import (
    MAX_HEIGHT,
    MAX_WIDTH,
    MIN_HEIGHT,
    MIN_WIDTH,
    generate_cave,
    mix_for_depth,
)
from inprofundis_tui.generation.regions import bfs_distance, label_regions
from inprofundis_tui.generation.settle import make_cave
from inprofundis_tui.generation.walkable import has_walk
from inprofundis_tui.simulation.engine import Simulator

from conftest import REPO, rest_violations

# The two big sizes take minutes with numba's JIT off: the coverage run skips them (conftest).
SIZES = [(80, 24), (81, 25), (133, 47), (256, 128),
         pytest.param((640, 200), marks=pytest.mark.needs_jit),
         pytest.param((1024, 512), marks=pytest.mark.needs_jit)]


def _reachable(world) -> bool:
    open_ = (~world.solid).astype(np.uint8)
    dist = bfs_distance(open_, world.start[0], world.start[1])
    return dist[world.exit[1], world.exit[0]] > 0


# ----------------------------------------------------------------------- determinism
def test_same_seed_and_size_give_identical_arrays():
    a = generate_cave(123, 160, 50)
    b = generate_cave(123, 160, 50)
    assert a.same_cells(b) and a.start == b.start and a.exit == b.exit and a.seed == b.seed == 123


def test_same_seed_gives_the_same_bytes_in_a_fresh_process(tmp_path):
    # A second interpreter (its own JIT cache load, its own numpy state) writes the same file.
    out = tmp_path / "cave.txt"
    code = (
        "from inprofundis_tui.generation.settle import make_cave;"
        "from inprofundis_tui.core.levelfile import format_level;"
        f"open({str(out)!r}, 'w', encoding='utf-8', newline='\\n')"
        ".write(format_level(make_cave(77, 120, 40)))"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=REPO)
    assert out.read_text(encoding="utf-8") == format_level(make_cave(77, 120, 40))


def test_different_seeds_and_depths_differ():
    worlds = [generate_cave(s, 120, 40) for s in range(6)]
    hashes = {w.state_hash() for w in worlds}
    assert len(hashes) == 6
    assert generate_cave(1, 120, 40, depth=1).state_hash() != generate_cave(1, 120, 40, depth=9).state_hash()


@pytest.mark.needs_jit  # uncompiled, seed 1 of the living caves below covers every depth
def test_depth_makes_caves_tighter_and_wetter():
    shallow, deep = mix_for_depth(1), mix_for_depth(12)
    assert deep.open_base < shallow.open_base and deep.water_permille > shallow.water_permille
    open_share = []
    water_share = []
    for depth in (1, 12):
        ws = [generate_cave(s, 256, 96, depth) for s in range(4)]
        open_share.append(np.mean([(w.mat == M.AIR).mean() for w in ws]))
        water_share.append(np.mean([w.total_water() / (8 * (w.mat == M.AIR).sum()) for w in ws]))
    assert open_share[1] < open_share[0]
    assert water_share[1] > water_share[0]


# ----------------------------------------------------------------------- contents and shape
@pytest.mark.parametrize("seed", range(12))
def test_one_start_one_exit_reachable_and_on_dry_floor(seed):
    world = make_cave(seed, 80, 24)
    text = format_level(world)
    assert text.count("@") == 1 and text.count(">") == 1
    assert world.start != world.exit
    assert _reachable(world) and has_walk(world)
    for x, y in (world.start, world.exit):
        assert world.mat[y, x] == M.AIR and world.water[y, x] == 0  # dry open air
        assert world.solid[y + 1, x]  # standing on the floor


@pytest.mark.parametrize("seed", range(4))
def test_water_only_in_open_cells_and_a_rock_border(seed):
    world = generate_cave(seed, 200, 60)
    world.validate()  # no liquid inside rock
    assert world.total_water() > 0
    solid = world.solid
    assert solid[0].all() and solid[-1].all() and solid[:, 0].all() and solid[:, -1].all()


def test_the_cave_is_one_network_with_chambers_and_several_lakes():
    world = make_cave(3, 256, 128)
    open_ = (~world.solid).astype(np.uint8)
    labels, sizes = label_regions(open_)
    main = sizes.max()
    # Most open space is one connected network (the rest: sealed pockets), neither a thin
    # maze nor one void.
    assert main >= 0.9 * sizes.sum()
    assert 0.25 <= main / world.mat.size <= 0.7
    # Water ended in more than one basin: several separate bodies of water.
    wet = (world.water > 0).astype(np.uint8)
    _lab, lakes = label_regions(wet)
    assert (lakes >= 8).sum() >= 3
    assert rest_violations(world) == []  # nothing floats in mid-air


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_every_size_is_at_rest_after_the_default_warm_up(size):
    w, h = size
    world = make_cave(size[0] + size[1], w, h)
    assert (world.width, world.height) == size
    report = world.meta["settle"]
    assert report["at_rest"] and report["method"] == "fast"
    assert Simulator(world).step(1)[0] == 0
    assert _reachable(world) and has_walk(world)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(width=MIN_WIDTH - 1, height=24),
        dict(width=80, height=MIN_HEIGHT - 1),
        dict(width=MAX_WIDTH + 1, height=100),
        dict(width=100, height=MAX_HEIGHT + 1),
        dict(width=0, height=0),
        dict(width=80.0, height=24),
        dict(width=80, height=24, seed=-1),
        dict(width=80, height=24, seed="1"),
        dict(width=80, height=24, depth=0),
    ],
)
def test_out_of_range_arguments_raise_a_clear_value_error(kwargs):
    kwargs = dict(kwargs)
    seed = kwargs.pop("seed", 1)
    with pytest.raises(ValueError, match="must be"):
        generate_cave(seed, **kwargs)


# ----------------------------------------------------------------------- seed catalog
@pytest.mark.needs_jit
def test_seed_catalog():
    """Generation changes only deliberately: regenerate with tests/regen_seed_catalog.py."""
    sys.path.insert(0, str(REPO / "tests"))
    try:
        import regen_seed_catalog as regen
    finally:
        sys.path.pop(0)
    stored = json.loads(regen.CATALOG.read_text(encoding="utf-8"))
    assert [(int(e["seed"]), e["width"], e["height"], e["depth"]) for e in stored] == list(regen.CASES)
    for entry, case in zip(stored, regen.CASES):
        assert regen.summarise(*case) == entry, f"cave {case} changed"


# ----------------------------------------------------------------------- the CLI
def test_generate_writes_a_settled_level_and_a_summary(cli, tmp_path):
    out = tmp_path / "cave.txt"
    rc, stdout, _err = cli("generate", "--seed", "5", "--width", "120", "--height", "40",
                           "--out", out)
    assert rc == 0
    summary = json.loads(stdout)
    world = read_level(out)
    assert (world.width, world.height, world.seed) == (120, 40, 5)
    assert summary["at_rest"] and summary["hash"] == world.state_hash()
    assert summary["water"] == world.total_water()
    assert tuple(summary["start"]) == world.start and tuple(summary["exit"]) == world.exit
    assert Simulator(world).step(1)[0] == 0
    first = out.read_bytes()
    assert cli("generate", "--seed", "5", "--width", "120", "--height", "40", "--out", out)[0] == 0
    assert out.read_bytes() == first  # same seed and size -> same bytes


def test_generate_no_settle_writes_the_raw_cave(cli, tmp_path):
    out = tmp_path / "raw.txt"
    rc, stdout, _ = cli("generate", "--seed", "5", "--width", "120", "--height", "40",
                        "--out", out, "--no-settle", "--depth", "2")
    assert rc == 0 and json.loads(stdout)["settled"] is False
    assert read_level(out).same_cells(generate_cave(5, 120, 40, depth=2))


@pytest.mark.parametrize(
    "args, match",
    [
        (["--width", "0"], r"--width must be between 80 and 4096, got 0"),
        (["--width", "100000"], r"--width must be between"),
        (["--height", "5000"], r"--height must be between 24 and 2048"),
        (["--seed", "abc"], r"--seed must be a whole number, got 'abc'"),
        (["--seed", "1.5"], r"--seed must be a whole number"),
        (["--seed", "-3"], r"--seed must be 0 or more"),
        (["--depth", "0"], r"--depth must be between 1 and"),
        (["--width", "12x"], r"--width must be a whole number"),
    ],
)
def test_generate_bad_arguments(cli_error, tmp_path, args, match):
    out = tmp_path / "never.txt"
    cli_error("generate", "--out", out, *args, match=match)
    assert list(tmp_path.iterdir()) == []


def test_generate_needs_out(cli_error):
    cli_error("generate", "--seed", "1", match=r"--out")


def test_generate_out_in_a_missing_folder_or_a_directory(cli_error, tmp_path):
    cli_error("generate", "--out", tmp_path / "nope" / "x.txt", match=r"folder .* does not exist")
    cli_error("generate", "--out", tmp_path, match=r"is a directory")
    assert list(tmp_path.iterdir()) == []


def test_generate_keeps_an_existing_file_when_arguments_are_bad(cli_error, tmp_path):
    out = tmp_path / "keep.txt"
    out.write_text("#@>#\n", encoding="utf-8")
    cli_error("generate", "--out", out, "--width", "1", match=r"--width")
    assert out.read_text(encoding="utf-8") == "#@>#\n"


# ----------------------------------------------------------------------- the living cave
from inprofundis_tui.generation.drypath import has_dry_path  # noqa: E402
from inprofundis_tui.generation.strata import strata_for_depth  # noqa: E402
from inprofundis_tui.generation.wetcontents import moss_eligible  # noqa: E402

LIVING_SEEDS = (1, 2, 3)
LIVING_SIZE = (160, 60)


def _living(seed, depth, size=LIVING_SIZE):
    return make_cave(seed, size[0], size[1], depth)


def _counts(world) -> dict:
    n = np.bincount(world.mat.ravel(), minlength=M.NCELL)
    out = {str(M.MATERIALS["name"][i]): int(n[i]) for i in range(M.NCELL)}
    out.update({f"{k}_units": v for k, v in world.units().items()})
    return out


@pytest.mark.needs_jit  # uncompiled, seed 1 of the living caves below covers every depth
def test_materials_appear_by_depth_as_the_table_says():
    """docs/generation.md: depth 1 gentle (sand, wood, moss, boulders; no gas, oil, lava), gas
    and oil from depth 2, lava from depth 3, more danger deeper down."""
    assert strata_for_depth(1).lava_pools_per_100k == 0 and strata_for_depth(1).gas_dome_permille == 0
    per_depth = {d: [_counts(_living(s, d)) for s in LIVING_SEEDS] for d in (1, 2, 3, 4, 5)}
    for c in per_depth[1]:
        assert c["gas_units"] == c["oil_units"] == c["lava_units"] == 0
        assert c["wood"] > 0 and c["boulder"] > 0
    assert sum(c["sand"] > 0 for c in per_depth[1]) >= 2
    assert sum(c["moss"] > 0 for c in per_depth[1]) >= 2
    for c in per_depth[2]:
        assert c["lava_units"] == 0 and c["gas_units"] > 0
    assert sum(c["oil_units"] > 0 for d in (2, 3, 4, 5) for c in per_depth[d]) >= 6
    for d in (3, 4, 5):
        assert sum(c["lava_units"] > 0 for c in per_depth[d]) >= 1, d
    danger = {d: sum(c["gas_units"] + c["lava_units"] + c["water_units"] for c in per_depth[d])
              for d in per_depth}
    assert danger[1] < danger[2] < danger[3] < danger[4] < danger[5]


@pytest.mark.needs_jit
def test_lava_and_gas_grow_with_depth_in_a_big_cave():
    counts = [_counts(_living(1, d, (512, 256))) for d in (2, 3, 5)]
    assert counts[0]["lava_units"] == 0 < counts[1]["lava_units"] < counts[2]["lava_units"]
    assert counts[0]["gas_units"] < counts[1]["gas_units"] < counts[2]["gas_units"]


def _check_living_cave(world):
    world.validate()
    mat = world.mat
    solid = world.solid
    assert not (mat == M.FIRE).any(), "no fire in a generated cave"
    assert has_dry_path(world), "a dry path from the start to the exit"
    assert has_walk(world), "a walk on foot from the start to the exit (generation.walkable)"
    # Falling solids are supported and cannot slide or roll.
    H, W = mat.shape
    for y, x in zip(*np.nonzero((mat == M.SAND) | (mat == M.BOULDER))):
        assert y + 1 < H and solid[y + 1, x], f"unsupported {mat[y, x]} at {x},{y}"
        for dx in (-1, 1):
            side_open = not solid[y, x + dx] and not solid[y + 1, x + dx]
            if mat[y, x] == M.SAND or mat[y + 1, x] == M.BOULDER:
                assert not side_open, f"{M.MATERIALS['name'][mat[y, x]]} at {x},{y} would move"
    # Liquids in density order: no oil under a cell holding water, none under lava.
    liquid = world.liquid_total()
    above_water = np.zeros_like(solid)
    above_water[1:] = world.water[:-1] > 0
    assert not ((world.oil > 0) & above_water).any()
    held = np.ones_like(solid)
    held[:-1] = solid[1:] | (liquid[1:] == M.CAPACITY)
    assert not ((world.oil > 0) & ~held).any() and not ((world.lava > 0) & ~held).any()
    # Lava touches no water, oil, gas or fuel (it would react or ignite).
    lava = world.lava > 0
    for dy, dx in ((0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)):
        nb = np.roll(np.roll(lava, dy, axis=0), dx, axis=1)
        assert not (nb & ((world.water > 0) | (world.oil > 0) | (world.gas > 0))).any()
        assert not (nb & ((mat == M.WOOD) | (mat == M.MOSS))).any()
    # Moss is saturated: no cell the growth rule could still turn to moss touches moss.
    moss = mat == M.MOSS
    near = np.zeros_like(moss)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            near |= np.roll(np.roll(moss, dy, axis=0), dx, axis=1)
    assert not (moss_eligible(world) & near).any()


# Uncompiled (the coverage run) seed 1 alone, at every depth.
@pytest.mark.parametrize("seed", (1, *(pytest.param(s, marks=pytest.mark.needs_jit) for s in (2, 3, 4))))
@pytest.mark.parametrize("depth", (1, 2, 3, 4, 5))
def test_every_living_cave_is_at_rest_dry_and_unburnt(seed, depth):
    world = make_cave(seed, 120, 48, depth)
    _check_living_cave(world)
    assert Simulator(world.copy()).step(1)[0] == 0
    # What the file loads as is at rest too (tick 0, no flags).
    loaded = read_level_text(format_level(world))
    assert loaded.same_cells(world)
    assert Simulator(loaded).step(1)[0] == 0


def read_level_text(text):
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "cave.txt"
        p.write_text(text, encoding="utf-8")
        return read_level(p)


@pytest.mark.needs_jit
def test_a_big_deep_cave_holds_every_material_at_rest():
    world = _living(1, 5, (512, 256))
    c = _counts(world)
    for name in ("sand", "boulder", "wood", "moss"):
        assert c[name] > 0, name
    for name in ("water", "oil", "lava", "gas"):
        assert c[f"{name}_units"] > 0, name
    _check_living_cave(world)
    assert Simulator(world.copy()).step(1)[0] == 0


def test_living_caves_give_the_same_bytes_twice():
    for depth in (2, 5):
        assert format_level(make_cave(8, 140, 50, depth)) == format_level(make_cave(8, 140, 50, depth))


def test_an_attempt_that_fails_the_pre_settle_checks_is_rejected_for_the_next(monkeypatch):
    from inprofundis_tui.generation import walkable

    plain = make_cave(6, 100, 40, 3)
    real = walkable.has_walk
    calls = []

    def first_fails(world):
        calls.append(world.meta["attempt"])
        return real(world) and len(calls) > 1

    monkeypatch.setattr(walkable, "has_walk", first_fails)
    world = make_cave(6, 100, 40, 3)
    assert world.meta["attempt"] > plain.meta["attempt"]
    assert world.meta["rejected"] == [f"attempt {plain.meta['attempt']}: the walk to the exit was lost"]
    assert Simulator(world.copy()).step(1)[0] == 0 and real(world)


def test_a_cave_that_cannot_rest_within_the_budget_is_never_returned(monkeypatch):
    from inprofundis_tui.generation import settle

    monkeypatch.setattr(settle, "SETTLE_TICKS", 0)  # no tick may run: no attempt can pass
    with pytest.raises(RuntimeError, match="no cave met the targets"):
        make_cave(6, 100, 40, 3)
