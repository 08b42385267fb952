"""The world schema (core.world.LAYERS): one declaration drives copy, compare, hash, validate,
level-file cell lines and the npz form; the tick pipeline equals the water-only fast path."""

from __future__ import annotations

import json

import numpy as np
import pytest

from inprofundis_tui.core import materials as M
from inprofundis_tui.core.levelfile import LevelError, format_level, parse_level
from inprofundis_tui.core.npzfile import read_npz, write_npz
from inprofundis_tui.core.world import LAYER_NAMES, LAYERS, World
from inprofundis_tui.simulation.engine import Simulator


def mixed_world() -> World:
    w = World.empty(6, 4, seed=7)
    w.mat[3, :] = M.ROCK
    w.mat[2, 0] = M.SAND
    w.mat[0, 5] = M.WOOD
    w.water[2, 2] = 5
    w.oil[2, 2] = 3  # a mixture: no one-character form
    w.oil[2, 3] = 8  # full oil: 'O'
    w.lava[2, 4] = 2  # a partial lava cell
    w.gas[1, 1] = 8
    w.steam[1, 2] = 3
    w.water[1, 2] = 4  # steam over water in one cell
    w.flags[2, 2] = 3
    w.timer[0, 0] = 9
    w.start, w.exit = (1, 2), (5, 2)
    return w


def test_layers_are_declared_once_and_fluids_have_their_own_ids():
    assert LAYER_NAMES[0] == "mat"
    assert [n for n in LAYER_NAMES if n in M.FLUID_NAMES] == list(M.FLUID_NAMES)
    assert {layer.fluid for layer in LAYERS if layer.fluid >= 0} == set(range(M.NFLUID))
    w = mixed_world()
    assert np.shares_memory(w.water, w.cells)  # layers are views of one array
    assert w.units() == {"water": 9, "oil": 11, "lava": 2, "steam": 3, "gas": 8}


def test_copy_compare_and_hash_cover_every_layer():
    w = mixed_world()
    c = w.copy()
    assert c.same_cells(w) and c.state_hash() == w.state_hash()
    for name in LAYER_NAMES:
        d = w.copy()
        d.layer(name)[0, 3] ^= 1
        assert not d.same_cells(w), name
        assert d.state_hash() != w.state_hash(), name
    c.water[...] = 0
    assert w.water.sum() == 9  # a copy shares nothing


def test_hash_of_a_water_only_world_ignores_unused_layers():
    # golden hashes of the water levels predate the extra layers and must not change
    w = parse_level("#  #\n#~~#\n####\n")
    before = w.state_hash()
    w.oil[0, 1] = 1
    w.oil[0, 1] = 0
    assert w.state_hash() == before


def test_validate_names_the_broken_invariant():
    w = mixed_world()
    w.validate()
    bad = w.copy()
    bad.water[2, 3] = 1  # 8 oil + 1 water
    with pytest.raises(ValueError, match="liquids of a cell"):
        bad.validate()
    bad = w.copy()
    bad.gas[3, 0] = 1
    with pytest.raises(ValueError, match="gas inside a solid"):
        bad.validate()


def test_level_text_round_trip_is_exact_for_mixtures():
    w = mixed_world()
    text = format_level(w)
    assert "; cell 2 2 water=5 oil=3" in text and "; cell 4 2 lava=2" in text
    back = parse_level(text)
    for name in LAYER_NAMES:
        if name in ("flags", "timer"):
            continue  # level files hold materials and fluids; flags/timers start at zero
        assert np.array_equal(back.layer(name), w.layer(name)), name
    assert format_level(back) == text
    grid = text.splitlines()[-4:]
    assert grid[2][3] == "O" and grid[1][1] == "g" and grid[2][0] == "s"


def test_bad_cell_metadata_is_one_line_error():
    with pytest.raises(LevelError, match=r"bad fluid amount 'tar=3'"):
        parse_level("; cell 1 0 tar=3\n   \n###\n", "x.txt")
    with pytest.raises(LevelError, match="inside a solid"):
        parse_level("; cell 0 1 oil=3\n   \n###\n", "x.txt")
    with pytest.raises(LevelError, match="liquids of a cell total"):
        parse_level("; cell 0 0 oil=5 water=5\n   \n###\n", "x.txt")


def test_npz_round_trip_keeps_every_layer(tmp_path):
    w = mixed_world()
    w.tick = 12
    p = tmp_path / "w.npz"
    write_npz(w, p)
    back = read_npz(p)
    assert back.same_cells(w) and (back.seed, back.tick, back.start, back.exit) == (7, 12, (1, 2), (5, 2))
    with np.load(p) as z:
        assert list(z["mat_names"]) == [str(n) for n in M.MATERIALS["name"]]
        assert z["oil"].dtype == np.uint8 and z["solid"].dtype == bool


def test_npz_refuses_other_versions_and_garbage(tmp_path):
    p = tmp_path / "junk.npz"
    p.write_bytes(b"not a zip")
    with pytest.raises(LevelError, match="not a readable .npz world: not an .npz archive$"):
        read_npz(p)  # (not numpy's advice to load it as a pickle "unsafely")
    np.savez(p, water=np.zeros((2, 2), np.uint8))
    with pytest.raises(LevelError, match="version 1"):
        read_npz(p)


def test_sim_reads_its_own_npz_and_reports_units_and_ledger(cli, tmp_path, level_paths):
    level = next(p for p in level_paths if p.name == "u_tube.txt")
    mid = tmp_path / "mid.npz"
    rc, out, _ = cli("sim", level, "--ticks", "30", "--out", mid)
    assert rc == 0
    rc, out2, _ = cli("sim", mid, "--ticks", "20")
    rc3, out3, _ = cli("sim", level, "--ticks", "50")
    a, b = json.loads(out2), json.loads(out3)
    assert a["hash"] == b["hash"]  # 30 + 20 ticks through the npz == 50 ticks in one go
    assert b["units"]["water"] == b["water"] and b["units"]["oil"] == 0
    led = b["ledger"]["water"]
    assert led["start"] + led["created"] - led["destroyed"] == led["end"] == b["water"]


@pytest.mark.parametrize("rules", ["classic", "level"])
def test_pipeline_equals_the_water_only_fast_path(level_paths, rules):
    for p in level_paths:
        from inprofundis_tui.core.levelfile import read_level

        fast, slow = read_level(p), read_level(p)
        a = Simulator(fast, rules=rules).step(40)
        s = Simulator(slow, rules=rules)
        s.force_pipeline = True
        b = s.step(40)
        assert fast.same_cells(slow), p.name
        assert a.tolist() == b.tolist(), p.name


def test_fluid_in_moss_and_fire_round_trips():
    # moss and fire are open: fluid in them keeps the material's character plus a `; cell` line
    w = parse_level("#m*~#\n#####\n")
    w.water[0, 1] = 8
    w.oil[0, 2] = 2
    text = format_level(w)
    assert text.splitlines()[-2] == "#m*~#"
    back = parse_level(text)
    assert np.array_equal(back.cells[:-2], w.cells[:-2])  # all but flags and timer


def test_changed_counts_agree_between_engines_and_count_modes():
    from inprofundis_tui.core.levelfile import read_level
    from conftest import LEVELS_DIR

    for name in ("sand_slide.txt", "torch_gas.txt", "gas_pocket.txt"):
        a, b, c = (read_level(LEVELS_DIR / name) for _ in range(3))
        ca = Simulator(a, engine="numba").step(30)
        cb = Simulator(b, engine="python").step(30)
        cc = Simulator(c, engine="numba").step(30, count="last")
        assert ca.tolist() == cb.tolist(), name
        assert a.same_cells(b) and a.same_cells(c), name
        assert cc[-1] == ca[-1] and (cc[:-1] == -1).all(), name
        assert ca.max() > 0, name  # the levels move: the counts are not all trivially 0


def _npz_with(tmp_path, name: str, **changes):
    """The npz form of ``mixed_world()`` with some arrays replaced (or removed: None)."""
    good = tmp_path / "good.npz"
    write_npz(mixed_world(), good)
    with np.load(good) as z:
        arrays = {k: z[k] for k in z.files}
    for key, value in changes.items():
        if value is None:
            del arrays[key]
        else:
            arrays[key] = value
    p = tmp_path / name
    np.savez(p, **arrays)
    return p


@pytest.mark.parametrize(
    "changes, match",
    [
        # A negative seed sent seed32 into an endless loop (sim hung); a string or a 2-value
        # tick was a traceback; a float seed was silently truncated.
        ({"seed": np.int64(-3)}, r"'seed' must be a whole number 0 or more"),
        ({"seed": np.array("abc")}, r"'seed' must be a whole number 0 or more"),
        ({"seed": np.float64(2.5)}, r"'seed' must be a whole number 0 or more"),
        ({"tick": np.int64(-5)}, r"'tick' must be a whole number 0 or more"),
        ({"tick": np.int64([1, 2])}, r"'tick' must be a whole number 0 or more"),
        ({"npz_version": np.array("x")}, r"'npz_version' must be a whole number"),
        # Markers outside the grid or in rock were loaded, then `--out FILE.txt` raised a
        # traceback; three values were silently read as "no marker".
        ({"start": np.int64([100, 100])}, r"start 100 100 lies outside the 6x4 grid"),
        ({"exit": np.int64([0, 3])}, r"exit 0 3 lies inside a solid cell"),
        ({"start": np.int64([1, 2, 3])}, r"'start' must be two whole numbers X Y"),
        ({"exit": np.float64([1.5, 2])}, r"'exit' must be two whole numbers X Y"),
        # The message named the bad layer's shape but not the one expected.
        ({"water": np.zeros((4, 5), np.uint8)}, r"layer 'water': shape \(4, 5\) uint8, "
                                                r"expected \(4, 6\) uint8"),
    ],
)
def test_npz_refuses_bad_scalars_and_markers(tmp_path, changes, match):
    p = _npz_with(tmp_path, "bad.npz", **changes)
    with pytest.raises(LevelError, match=match) as info:
        read_npz(p)
    assert str(info.value).startswith(f"{p}: ")


def test_npz_object_array_is_named_not_called_a_non_archive(tmp_path):
    p = tmp_path / "obj.npz"
    np.savez(p, water=np.array([object()], dtype=object))
    with pytest.raises(LevelError, match=r"holds an object array \(pickled data\), refused"):
        read_npz(p)


@pytest.mark.parametrize("seed", [2**63 - 1, 2**63, 2**64 + 5, 10**30])
def test_npz_round_trips_any_seed(tmp_path, seed):
    """Seeds are whole numbers 0 or more of any size (seed32 folds them); the npz form used
    np.int64(seed), an OverflowError traceback from 2**63 on."""
    w = mixed_world()
    w.seed = seed
    p = tmp_path / "big.npz"
    write_npz(w, p)
    assert read_npz(p).seed == seed


def test_sim_out_npz_with_a_huge_seed(cli, tmp_path, level_paths):
    level = next(p for p in level_paths if p.name == "u_tube.txt")
    out = tmp_path / "big.npz"
    seed = str(10**30)
    rc, o1, err = cli("sim", level, "--ticks", "5", "--seed", seed, "--out", out)
    assert rc == 0, err
    rc, o2, err = cli("sim", out, "--ticks", "0")
    assert rc == 0, err
    a, b = json.loads(o1), json.loads(o2)
    assert a["seed"] == b["seed"] == 10**30 and a["hash"] == b["hash"]


def test_sim_refuses_a_negative_seed_npz_instead_of_hanging(cli_error, tmp_path):
    p = _npz_with(tmp_path, "neg.npz", seed=np.int64(-1))
    out = tmp_path / "out.txt"
    cli_error("sim", p, "--out", out, match=rf"^error: {p}: 'seed' must be a whole number")
    assert not out.exists()


def test_sim_out_txt_of_a_world_the_level_format_cannot_hold(cli_error, tmp_path):
    """A world holding the player's material (the game's) has no level-file form: one error
    line and nothing written, not a ValueError traceback."""
    w = mixed_world()
    w.mat[0, 0] = M.PLAYER
    src = tmp_path / "player.npz"
    write_npz(w, src)
    out = tmp_path / "out.txt"
    cli_error("sim", src, "--ticks", "0", "--out", out,
              match=rf"^error: {out}: cannot write this world as a level file: .*player")
    assert not out.exists()
