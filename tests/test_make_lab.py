"""`make lab` serves JupyterLab on 127.0.0.1 with a token and opens no browser."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import time
import urllib.error
import urllib.request

import pytest


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def other_addresses() -> list[str]:
    try:
        out = subprocess.run(["hostname", "-I"], capture_output=True, text=True).stdout
    except FileNotFoundError:
        return []
    return [a for a in out.split() if "." in a and not a.startswith("127.")]


@pytest.mark.slow
def test_make_lab_serves_the_course_on_loopback(repo_root, tmp_path):
    port = free_port()
    env = dict(os.environ, JUPYTER_RUNTIME_DIR=str(tmp_path), BROWSER="false")
    process = subprocess.Popen(
        ["make", "--no-print-directory", "lab", f"LAB_PORT={port}"],
        cwd=repo_root,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    try:
        url = None
        deadline = time.monotonic() + 120
        lines = []
        while time.monotonic() < deadline and url is None:
            line = process.stdout.readline()
            if not line:
                if process.poll() is not None:
                    break
                continue
            lines.append(line)
            match = re.search(rf"(http://127\.0\.0\.1:{port}/lab[^\s]*\?token=\w+)", line)
            if match:
                url = match.group(1)
        assert url, "make lab printed no URL with a token:\n" + "".join(lines[-30:])
        body, status = fetch(url, until=time.monotonic() + 60)
        assert status == 200 and "JupyterLab" in body
        for address in other_addresses():
            with socket.socket() as sock, pytest.raises(OSError):
                sock.settimeout(2)
                sock.connect((address, port))
    finally:
        stop(process)


def fetch(url: str, until: float) -> tuple[str, int]:
    """GET ``url``, retrying while the server is still starting to listen."""
    while True:
        try:
            with urllib.request.urlopen(url, timeout=30) as response:
                return response.read().decode(), response.status
        except urllib.error.URLError:
            if time.monotonic() > until:
                raise
            time.sleep(0.5)


def stop(process: subprocess.Popen) -> None:
    """Stop make and the Jupyter server it started (one process group)."""
    try:
        os.killpg(process.pid, signal.SIGTERM)
        process.wait(timeout=30)
    except ProcessLookupError:
        pass  # already gone
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=30)
