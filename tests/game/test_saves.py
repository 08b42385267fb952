"""Saves (atomic, checksummed, versioned), scores in SQLite, morgue files."""

import io
import json
import os
import signal
import subprocess
import sys
import time
import zipfile

import pytest

from inprofundis_tui.game import userdata
from inprofundis_tui.game.morgue import finish, morgue_text
from inprofundis_tui.game.saves import SaveError, read_save, save_bytes, write_save
from inprofundis_tui.game.scores import add_score, top_scores

from .helpers import DATA, level_game, play

MOVES = ["right", "right", "right", "dig_right"]


def test_save_and_continue_plays_as_the_original(tmp_path):
    a = play(level_game("pond"), ["right", "down"])
    path = tmp_path / "save.inprofundis"
    write_save(a, path)
    b = read_save(path)
    assert b.state_hash() == a.state_hash() and b.player == a.player
    assert b.log.last(3) == a.log.last(3)
    for g in (a, b):
        play(g, ["down", "wait", "up", "left"])
    assert b.state_hash() == a.state_hash()


def _rewrite(path, header_change=None, member=None):
    with zipfile.ZipFile(path) as z:
        items = {n: z.read(n) for n in z.namelist()}
    header = json.loads(items["header.json"])
    if header_change:
        header.update(header_change)
    items["header.json"] = json.dumps(header).encode()
    if member:
        items.update(member)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for n, b in items.items():
            z.writestr(n, b)
    path.write_bytes(buf.getvalue())


def test_a_save_from_another_version_is_refused(tmp_path):
    path = tmp_path / "s"
    write_save(level_game("walk"), path)
    _rewrite(path, {"version": 2, "game_version": "9.9.9"})
    with pytest.raises(SaveError) as e:
        read_save(path)
    assert "saved by game version 9.9.9" in str(e.value) and "cannot load it" in str(e.value)


def test_a_damaged_save_is_refused(tmp_path):
    path = tmp_path / "s"
    write_save(level_game("walk"), path)
    _rewrite(path, member={"state.json": b'{"seed": 5}'})
    with pytest.raises(SaveError, match="fails its checksum"):
        read_save(path)
    path.write_bytes(b"garbage")
    with pytest.raises(SaveError, match="damaged save"):
        read_save(path)
    with pytest.raises(SaveError, match="no saved game"):
        read_save(tmp_path / "none")


_KILLED_WRITER = r"""
import os, sys, time
sys.path.insert(0, {root!r})
from inprofundis_tui.game.saves import write_save
from tests.game.helpers import level_game, play
g = play(level_game("walk"), ["right"] * 5)
real_fsync = os.fsync
def slow_fsync(fd):
    print("writing", flush=True)
    time.sleep(60)  # killed here: the new save's bytes are written but not yet renamed
os.fsync = slow_fsync
write_save(g, {path!r})
"""


def test_a_save_killed_mid_write_leaves_the_old_save(tmp_path):
    from .helpers import DATA

    root = str(DATA.parents[2])
    path = tmp_path / "save.inprofundis"
    old = level_game("walk")
    write_save(old, path)
    before = path.read_bytes()
    proc = subprocess.Popen([sys.executable, "-c", _KILLED_WRITER.format(root=root, path=str(path))],
                            stdout=subprocess.PIPE, cwd=root, text=True)
    try:
        assert proc.stdout.readline().strip() == "writing"
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert path.read_bytes() == before
    assert read_save(path).state_hash() == old.state_hash()


def test_scores_written_and_read_back(tmp_path):
    db = tmp_path / "scores.sqlite3"
    g1 = play(level_game("pond"), ["right", "down", "down"] + ["wait"] * 40)
    g2 = play(level_game("walk", seed=9), ["right"] * 7)
    g2.outcome = "quit"
    add_score(db, g1, date="2026-01-01 00:00:00")
    add_score(db, g2, date="2026-01-02 00:00:00")
    rows = top_scores(db)
    assert len(rows) == 2
    best = rows[0]
    assert best.score >= rows[1].score
    by_seed = {r.seed: r for r in rows}
    assert by_seed[1].cause == "drowned" and by_seed[1].turns == g1.turn
    assert by_seed[9].cause == "quit" and by_seed[9].date == "2026-01-02 00:00:00"
    assert top_scores(tmp_path / "none.sqlite3") == []


def test_morgue_names_the_cause_and_draws_the_map(tmp_path):
    g = play(level_game("pond"), ["right", "down", "down"] + ["wait"] * 40)
    text = morgue_text(g, date="2026-01-01")
    assert "Died: drowned at depth 1" in text and "Seed:     1" in text
    assert "You die: drowned" in text and "@" in text.split("Around the player:")[1]
    env = {"XDG_DATA_HOME": str(tmp_path), "HOME": str(tmp_path)}
    path, row = finish(g, env)
    assert path.parent == tmp_path / "inprofundis" / "morgue" and "drowned" in path.read_text()
    assert top_scores(userdata.scores_path(env))[0].cause == "drowned"


def test_data_dir_follows_xdg():
    assert str(userdata.data_dir({"XDG_DATA_HOME": "/x/y", "HOME": "/h"})) == "/x/y/inprofundis"
    assert str(userdata.data_dir({"HOME": "/h"})) == "/h/.local/share/inprofundis"
    assert str(userdata.data_dir({"XDG_DATA_HOME": "rel", "HOME": "/h"})) == "/h/.local/share/inprofundis"
