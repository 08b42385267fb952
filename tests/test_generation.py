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
from inprofundis_tui.simulation.engine import Simulator

from conftest import REPO, rest_violations

SIZES = [(80, 24), (81, 25), (133, 47), (256, 128), (640, 200), (1024, 512)]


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
    assert _reachable(world)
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
    assert _reachable(world)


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
