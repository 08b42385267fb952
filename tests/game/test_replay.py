"""Recordings: round trip through `inprofundis replay`, a forced desync, bad files."""

import json

import pytest

from inprofundis_tui.cli.main import main
from inprofundis_tui.game.explorer import Game
from inprofundis_tui.game.record import Recorder, load, replay

from .helpers import level_game

WALK = ["right", "right", "right", "right", "dig_right", "right", "wait", "left", "rest"]


def record(tmp_path, game, actions, name="rec.json"):
    rec = Recorder(game)
    for a in actions:
        rec.act(a)
    path = tmp_path / name
    rec.write(path)
    return path, rec


def test_round_trip_on_a_level(tmp_path, capsys):
    path, rec = record(tmp_path, level_game("walk"), WALK)
    assert main(["replay", str(path)]) == 0
    out = json.loads(capsys.readouterr().out)
    g = rec.game
    assert out["hash"] == g.state_hash() and out["turns"] == g.turn
    assert out["outcome"] == "alive" and out["depth"] == 1 and out["score"] == g.score


def test_round_trip_generated_with_a_death(tmp_path, capsys):
    g = Game(3, size=(80, 24))
    path, rec = record(tmp_path, g, ["down", "left", "left", "right", "dig_down", "wait"] * 5)
    assert main(["replay", str(path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["hash"] == rec.game.state_hash()
    path, rec = record(tmp_path, level_game("pond"), ["right", "down", "down"] + ["wait"] * 40,
                       "drown.json")
    assert main(["replay", str(path)]) == 0
    assert json.loads(capsys.readouterr().out)["outcome"] == "dead: drowned"


def test_forced_desync_names_the_turn(tmp_path, capsys):
    path, rec = record(tmp_path, level_game("walk"), WALK)
    doc = json.loads(path.read_text())
    doc["inputs"][3] = "wait"  # the 4th input changed: the game differs from turn 4 on
    path.write_text(json.dumps(doc))
    assert main(["replay", str(path)]) == 1
    err = capsys.readouterr().err
    assert f"desync at turn {rec.turns[3]}" in err


def test_changed_final_hash_is_a_desync(tmp_path, capsys):
    path, rec = record(tmp_path, level_game("walk"), WALK[:3])
    doc = json.loads(path.read_text())
    doc["final"]["hash"] = "0" * 16
    path.write_text(json.dumps(doc))
    assert main(["replay", str(path)]) == 1
    assert "desync at turn 3" in capsys.readouterr().err


@pytest.mark.parametrize("content, what", [
    (b"\xff\xfe", "not valid UTF-8"),
    (b"{", "not JSON"),
    (b"[]", "not an inprofundis recording"),
    (b'{"format": "inprofundis-recording", "version": 99}', "format version 99"),
])
def test_bad_files_one_line_exit_2(tmp_path, capsys, content, what):
    p = tmp_path / "bad.json"
    p.write_bytes(content)
    assert main(["replay", str(p)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"error: {p}: ") and what in err


def test_missing_file_and_bad_input(tmp_path, capsys):
    assert main(["replay", str(tmp_path / "nope.json")]) == 2
    assert "no such file" in capsys.readouterr().err
    path, _ = record(tmp_path, level_game("walk"), WALK[:2])
    doc = json.loads(path.read_text())
    doc["inputs"][0] = "teleport"
    path.write_text(json.dumps(doc))
    assert main(["replay", str(path)]) == 2
    assert "unknown input 'teleport'" in capsys.readouterr().err


def test_replay_in_process_matches(tmp_path):
    path, rec = record(tmp_path, level_game("pond"), ["right", "down", "up", "wait"])
    res = replay(load(path))
    assert res.desync_turn is None and res.summary == rec.game.summary()


@pytest.mark.parametrize("size", [[10, 10], [100000, 100000], [80, 0]])
def test_a_size_generation_cannot_make_is_refused_up_front(tmp_path, capsys, size):
    """A level recording only generates a cave when the player takes the exit: a bad size
    was accepted, then a replay that descended died with the generator's ValueError traceback."""
    from inprofundis_tui.core.levelfile import parse_level

    g = Game(1, world=parse_level("#####\n#@> #\n#####\n"), size=(80, 24), name="x")
    path, rec = record(tmp_path, g, ["right", "descend", "wait"])
    assert rec.game.depth == 2  # the replay really generates a cave at the recorded size
    doc = json.loads(path.read_text())
    doc["size"] = size
    path.write_text(json.dumps(doc))
    assert main(["replay", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"error: {path}: field 'size': ")
