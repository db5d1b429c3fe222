"""`make lab` serves the notebooks on loopback only and refuses requests without the token."""

import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _status(url: str) -> int:
    try:
        with urllib.request.urlopen(url, timeout=5) as response:
            return response.status
    except urllib.error.HTTPError as exc:
        return exc.code


@pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")
def test_make_lab_listens_on_loopback_with_token():
    port = _free_port()
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, JUPYTER_RUNTIME_DIR=tmp, JUPYTER_CONFIG_DIR=tmp, BROWSER="true")
        log = Path(tmp) / "lab.log"
        with log.open("w") as out:
            proc = subprocess.Popen(
                ["make", "-s", "lab", f"LAB_ARGS=--no-browser --ServerApp.port={port}"],
                cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True,
            )
        try:
            url = None
            for _ in range(120):
                match = re.search(r"http://127\.0\.0\.1:\d+/lab\?token=(\w+)", log.read_text())
                if match:
                    url = match.group(0)
                    break
                assert proc.poll() is None, log.read_text()
                time.sleep(0.5)
            assert url, "no URL printed:\n" + log.read_text()
            token = url.split("token=")[1]
            base = f"http://127.0.0.1:{port}"
            assert _status(f"{base}/api/contents") == 403
            assert _status(f"{base}/api/contents?token=wrong") == 403
            assert _status(f"{base}/api/contents?token={token}") == 200
            with urllib.request.urlopen(f"{base}/api/contents?token={token}", timeout=5) as r:
                assert b'"00_' in r.read(), "the lab's root is not notebooks/"
            # Loopback only: nothing answers on the machine's other addresses.
            other = socket.gethostbyname(socket.gethostname())
            if not other.startswith("127."):
                with socket.socket() as s:
                    s.settimeout(2)
                    assert s.connect_ex((other, port)) != 0
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGTERM)
                proc.wait(timeout=20)
