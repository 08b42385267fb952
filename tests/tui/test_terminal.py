"""Real-terminal tests: the app in tmux at 80x24, locally and over a real SSH connection.

They check what a person sees: the map is drawn, `?` answers with the help, `q` quits with
exit status 0 and the terminal restored (normal screen, cursor shown, mouse reporting off,
the tty back in canonical mode with echo).  tmux and the OpenSSH server are installed with
apt-get when missing; where that is impossible the test is skipped with the reason printed.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .helpers import DATA_LEVELS, ROOT

LEVEL = DATA_LEVELS / "pond.txt"
_apt_updated = False


def _skip(reason: str):
    print(f"SKIP: {reason}", file=sys.stderr)
    pytest.skip(reason)


def ensure_tool(binary: str, package: str, extra_paths=()) -> str:
    """The path of ``binary``, installing ``package`` with apt-get if needed (else skip)."""
    global _apt_updated
    found = shutil.which(binary) or next((p for p in extra_paths if os.access(p, os.X_OK)), None)
    if found:
        return found
    if os.geteuid() != 0 or not shutil.which("apt-get"):
        _skip(f"{binary} is missing and cannot be installed here (needs root and apt-get)")
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    try:
        if not _apt_updated:
            subprocess.run(["apt-get", "update", "-qq"], env=env, check=True, timeout=300,
                           capture_output=True)
            _apt_updated = True
        subprocess.run(["apt-get", "install", "-y", "-qq", package], env=env, check=True,
                       timeout=600, capture_output=True)
    except (subprocess.SubprocessError, OSError) as e:
        out = getattr(e, "stderr", b"") or b""
        _skip(f"cannot install {package}: {e} {out.decode(errors='replace')[-300:]}")
    found = shutil.which(binary) or next((p for p in extra_paths if os.access(p, os.X_OK)), None)
    if not found:
        _skip(f"{package} installed but {binary} not found")
    return found


class Tmux:
    def __init__(self, tmux: str, name: str):
        self.tmux, self.name = tmux, name

    def __call__(self, *args, check=True) -> str:
        r = subprocess.run([self.tmux, "-L", self.name, *args], capture_output=True, text=True,
                           timeout=20)
        if check and r.returncode != 0:
            raise AssertionError(f"tmux {args}: {r.stderr}")
        return r.stdout

    def screen(self) -> str:
        return self("capture-pane", "-p", "-J", "-t", "t")  # -J: wrapped lines joined

    def wait_for(self, text: str, timeout: float = 30.0) -> str:
        end = time.monotonic() + timeout
        shown = ""
        while time.monotonic() < end:
            shown = self.screen()
            if text in shown:
                return shown
            time.sleep(0.1)
        raise AssertionError(f"{text!r} never appeared; the screen was:\n{shown}")

    def flag(self, name: str) -> str:
        return self("display-message", "-p", "-t", "t", f"#{{{name}}}").strip()


def run_in_tmux(tmux: str, command: str):
    """Start ``command`` in a detached 80x24 tmux session; yields the Tmux handle."""
    t = Tmux(tmux, f"ipt-{os.getpid()}-{time.monotonic_ns()}")
    # After the app exits: its status and the tty modes, then keep the pane open to read them.
    shell = f"{command}; echo EXIT=$?; stty -a | tr '\\n' ' '; echo; sleep 120"
    t("-f", "/dev/null", "new-session", "-d", "-s", "t", "-x", "80", "-y", "24", shell)
    return t


def check_session(t: Tmux, rock: str = "▓", resize: bool = False) -> None:
    shown = t.wait_for("tick")  # the status bar: the cave screen is up
    assert "@" in shown and (">" in shown), shown  # the map is drawn
    assert all(g in shown for g in rock), shown
    assert t.flag("alternate_on") == "1"
    if resize:  # live resizing: too small, then back
        t("resize-window", "-t", "t", "-x", "30", "-y", "8")
        t.wait_for("too small")
        t("resize-window", "-t", "t", "-x", "80", "-y", "24")
        t.wait_for("tick")
    t("send-keys", "-t", "t", "?")
    t.wait_for("Help")
    t("send-keys", "-t", "t", "Escape")
    t.wait_for("tick")
    t("send-keys", "-t", "t", "q")
    shown = t.wait_for("EXIT=", timeout=15)
    assert "EXIT=0" in shown, shown
    shown = t.wait_for("speed", timeout=15)  # `stty -a` after the exit status
    # the terminal is restored
    assert t.flag("alternate_on") == "0", "still on the alternate screen"
    assert t.flag("cursor_flag") == "1", "cursor left hidden"
    assert t.flag("mouse_any_flag") == "0" and t.flag("mouse_button_flag") == "0", "mouse on"
    stty = shown[shown.index("EXIT=0"):]
    assert " icanon" in stty and " echo" in stty and "-icanon" not in stty, stty


def _python_cmd(extra: str = "") -> str:
    return f"cd {ROOT} && {sys.executable} -m inprofundis_tui sandbox {LEVEL} {extra}"


@pytest.mark.parametrize(
    "env, extra, rock",
    [
        ("TERM=xterm-256color", "", "▓"),
        ("TERM=xterm TEXTUAL_COLOR_SYSTEM=standard", "", "▓"),  # 16 colours
        ("TERM=linux", "", "#"),  # the Linux console: ascii glyphs by default
        ("NO_COLOR=1 TERM=xterm-256color", "--glyphs ascii", "#"),
        # a new user's NO_COLOR=1: rock (▓) and full water (█) still differ by glyph
        ("NO_COLOR=1 TERM=xterm-256color", "--paused", "▓█"),  # paused: the pool stays full
    ],
    ids=["256", "16", "linux-ascii", "no-color", "no-color-unicode"],
)
def test_tmux_80x24_draws_answers_help_and_quits_cleanly(env, extra, rock):
    tmux = ensure_tool("tmux", "tmux")
    t = run_in_tmux(tmux, f"env {env} sh -c '{_python_cmd(extra)}'")
    try:
        check_session(t, rock=rock, resize=env.startswith("TERM=xterm-256"))
        if rock == "#":
            assert not any(0x2580 <= ord(c) <= 0x259F for c in t.screen())
    finally:
        t("kill-server", check=False)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def sshd(tmp_path):
    """An OpenSSH server on 127.0.0.1 with a temporary host key and authorized key."""
    sshd_bin = ensure_tool("sshd", "openssh-server", ("/usr/sbin/sshd",))
    keygen = ensure_tool("ssh-keygen", "openssh-client")
    ensure_tool("ssh", "openssh-client")
    d = tmp_path / "ssh"
    d.mkdir(mode=0o700)
    for name in ("host_key", "id_ed25519"):
        subprocess.run([keygen, "-q", "-t", "ed25519", "-N", "", "-f", str(d / name)], check=True,
                       timeout=30)
    (d / "authorized_keys").write_text((d / "id_ed25519.pub").read_text())
    os.chmod(d / "authorized_keys", 0o600)
    if os.geteuid() == 0:
        Path("/run/sshd").mkdir(mode=0o755, exist_ok=True)  # privilege separation folder
    port = _free_port()
    user = os.environ.get("USER") or __import__("pwd").getpwuid(os.geteuid()).pw_name
    (d / "sshd_config").write_text(
        "\n".join([
            f"Port {port}", "ListenAddress 127.0.0.1", f"HostKey {d / 'host_key'}",
            f"AuthorizedKeysFile {d / 'authorized_keys'}", f"PidFile {d / 'sshd.pid'}",
            "PasswordAuthentication no", "KbdInteractiveAuthentication no",
            "PubkeyAuthentication yes", "PermitRootLogin prohibit-password", "StrictModes no",
            "UsePAM no", "LogLevel ERROR", f"AllowUsers {user}", "",
        ])
    )
    proc = subprocess.Popen([sshd_bin, "-D", "-e", "-f", str(d / "sshd_config")],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        end = time.monotonic() + 10
        while time.monotonic() < end:
            if proc.poll() is not None:
                _skip(f"sshd did not start: {proc.stdout.read().decode(errors='replace')[-300:]}")
            try:
                socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
                break
            except OSError:
                time.sleep(0.05)
        else:
            _skip("sshd did not listen within 10 s")
        yield {"port": port, "key": d / "id_ed25519", "user": user}
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def test_over_ssh_80x24_draws_answers_help_and_quits_cleanly(sshd):
    tmux = ensure_tool("tmux", "tmux")
    remote = f"TERM=xterm-256color {_python_cmd()}"
    ssh = (f"ssh -tt -p {sshd['port']} -i {sshd['key']} -o BatchMode=yes "
           "-o StrictHostKeyChecking=no -o UserKnownHostsFile=/dev/null -o LogLevel=ERROR "
           f"{sshd['user']}@127.0.0.1 '{remote}'")
    t = run_in_tmux(tmux, ssh)
    try:
        check_session(t, resize=True)  # window changes travel over the SSH channel too
    finally:
        t("kill-server", check=False)


@pytest.mark.slow
def test_first_start_with_an_empty_jit_cache_shows_progress(tmp_path):
    """An empty numba cache (NUMBA_CACHE_DIR pointed at an empty folder) means compiling the
    kernels for seconds: the loading screen must show it and keep moving, then the map."""
    tmux = ensure_tool("tmux", "tmux")
    t = run_in_tmux(tmux, f"env NUMBA_CACHE_DIR={tmp_path} sh -c '{_python_cmd()}'")
    try:
        frames = set()
        end = time.monotonic() + 300
        while time.monotonic() < end:
            shown = t.screen()
            if "tick" in shown:
                break
            if "Preparing the simulation kernels" in shown:
                frames.add(shown)
            time.sleep(0.2)
        else:
            raise AssertionError("the map never appeared")
        assert frames, "no loading screen was seen"
        assert len(frames) >= 2, "the loading screen did not move while compiling"
        t("send-keys", "-t", "t", "q")
        assert "EXIT=0" in t.wait_for("EXIT=", timeout=15)
    finally:
        t("kill-server", check=False)


def _game_cmd(tmp_path):
    level = ROOT / "tests" / "game" / "data" / "walk.txt"
    rec = tmp_path / "rec.json"
    data = tmp_path / "data"
    cmd = (f"cd {ROOT} && env TERM=xterm-256color XDG_DATA_HOME={data} {sys.executable} -m "
           f"inprofundis_tui play {level} --seed 3 --record {rec}")
    return cmd, rec, data


def test_tmux_game_plays_a_few_turns_saves_and_records(tmp_path):
    """`inprofundis play LEVEL --record FILE` in tmux: a few turns, q, save; the terminal is
    restored, the save exists and the recording replays without a desync."""
    tmux = ensure_tool("tmux", "tmux")
    cmd, rec, data = _game_cmd(tmp_path)
    t = run_in_tmux(tmux, f"sh -c '{cmd}'")
    _play_save_and_check(t, rec, data)


def test_over_ssh_game_plays_a_few_turns_and_saves(sshd, tmp_path):
    tmux = ensure_tool("tmux", "tmux")
    cmd, rec, data = _game_cmd(tmp_path)
    ssh = (f"ssh -tt -p {sshd['port']} -i {sshd['key']} -o BatchMode=yes "
           "-o StrictHostKeyChecking=no -o UserKnownHostsFile=/dev/null -o LogLevel=ERROR "
           f"{sshd['user']}@127.0.0.1 \"{cmd}\"")
    t = run_in_tmux(tmux, ssh)
    _play_save_and_check(t, rec, data)


def _play_save_and_check(t, rec, data):
    try:
        t.wait_for("turn 0")
        assert "@" in t.screen()
        # One key per turn, as a person plays: a key sent while the last turn still runs
        # would be a held key's repeat, dropped on purpose (tui/keyrepeat.py).
        for turn, key in enumerate(("l", "l", "."), start=1):
            t("send-keys", "-t", "t", key)
            t.wait_for(f"turn {turn} ")
        t("send-keys", "-t", "t", "q")
        t.wait_for("save and quit")
        t("send-keys", "-t", "t", "s")
        shown = t.wait_for("EXIT=", timeout=15)
        assert "EXIT=0" in shown, shown
        t.wait_for("speed", timeout=15)
        assert t.flag("alternate_on") == "0" and t.flag("cursor_flag") == "1"
    finally:
        t("kill-server", check=False)
    assert (data / "inprofundis" / "save.inprofundis").exists()
    r = subprocess.run([sys.executable, "-m", "inprofundis_tui", "replay", str(rec)],
                       capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stderr
    assert '"turns": 3' in r.stdout and '"outcome": "alive"' in r.stdout
