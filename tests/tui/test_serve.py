"""`inprofundis serve`: textual-serve on 127.0.0.1 answers with the app's page."""

import socket
import subprocess
import sys
import time
import urllib.request

import pytest

from .helpers import ROOT


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_serve_answers_with_the_page():
    pytest.importorskip("textual_serve")
    port = _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "inprofundis_tui", "serve", "--port", str(port)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        body = None
        end = time.monotonic() + 30
        while time.monotonic() < end and proc.poll() is None:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2) as r:
                    assert r.status == 200
                    body = r.read().decode("utf-8", "replace")
                    break
            except OSError:
                time.sleep(0.2)
        assert body is not None, proc.stdout.read().decode(errors="replace") if proc.poll() else "no answer"
        assert "In Profundis" in body and f"ws://127.0.0.1:{port}/ws" in body
        assert "New game" in _app_output(port), "the app did not draw its title screen"
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def _app_output(port: int, timeout: float = 60.0) -> str:
    """What the app a browser tab starts writes (the websocket's terminal bytes)."""
    import asyncio

    import aiohttp

    async def run() -> str:
        seen = b""
        async with aiohttp.ClientSession() as session:
            url = f"http://127.0.0.1:{port}/ws?width=100&height=30"
            async with session.ws_connect(url) as ws:
                end = asyncio.get_running_loop().time() + timeout
                while asyncio.get_running_loop().time() < end:
                    try:
                        msg = await ws.receive(timeout=1.0)
                    except asyncio.TimeoutError:
                        continue
                    if msg.type == aiohttp.WSMsgType.BINARY:
                        seen += msg.data
                    elif msg.type == aiohttp.WSMsgType.TEXT:
                        seen += msg.data.encode()
                    elif msg.type in (aiohttp.WSMsgType.CLOSED, aiohttp.WSMsgType.ERROR):
                        break
                    if b"New game" in seen:
                        break
        return seen.decode("utf-8", "replace")

    return asyncio.run(run())


def test_serve_bad_port(capsys):
    from inprofundis_tui.cli.main import main

    assert main(["serve", "--port", "70000"]) == 2
    assert "--port must be between 1 and 65535" in capsys.readouterr().err
