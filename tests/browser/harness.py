"""What the browser tests share: how Chromium is started here, and what a widget error says.

The JupyterLab server itself is started by ``run.sh``; these helpers only open the browser, serve
a folder of static files on 127.0.0.1 and find axe-core (the accessibility audit, which run.sh
installs from the npm registry). Debian's chromium is used (no browser download is possible
here), with the flags that keep it from reaching for the network, in a throw-away profile.
"""

import functools
import http.server
import os
import tempfile
import threading
from contextlib import contextmanager
from pathlib import Path

CHROMIUM_ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-dev-shm-usage",
]
#: Texts JupyterLab shows when a widget cannot be displayed.
WIDGET_ERRORS = ("Error displaying widget", "Failed to load model", "Error creating widget")


@contextmanager
def chromium(width: int = 1400, height: int = 1000):
    """A Playwright browser context of headless Debian chromium in a fresh profile."""
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory(prefix="course-kin-chromium-") as profile, \
            sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            profile, executable_path=os.environ.get("CHROMIUM", "/usr/bin/chromium"),
            headless=True, args=CHROMIUM_ARGS, viewport={"width": width, "height": height})
        try:
            yield context
        finally:
            context.close()


def screenshot_dir() -> Path:
    """The folder for screenshots: ``COURSE_KIN_SCREENSHOT_DIR`` (run.sh sets it) or a new one."""
    folder = Path(os.environ.get("COURSE_KIN_SCREENSHOT_DIR") or tempfile.mkdtemp())
    folder.mkdir(parents=True, exist_ok=True)
    return folder


class _QuietStatic(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args) -> None:  # no line per request in the test output
        pass

    def list_directory(self, path):  # a static host (GitHub Pages) lists no folder: 404
        self.send_error(404, "no index.html in this folder")


@contextmanager
def static_server(directory: Path):
    """``directory`` served on 127.0.0.1 at a random free port (a thread); yields its base URL."""
    handler = functools.partial(_QuietStatic, directory=str(directory))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()


def axe_source() -> str:
    """The text of ``axe.min.js`` (axe-core, installed by run.sh; ``COURSE_KIN_AXE`` names it)."""
    path = Path(os.environ.get("COURSE_KIN_AXE", "build/axe/node_modules/axe-core/axe.min.js"))
    if not path.is_file():
        raise FileNotFoundError(f"no axe-core at {path}: run tests/browser/run.sh (npm ci)")
    return path.read_text(encoding="utf-8")
