"""What the browser tests share: how Chromium is started here, and what a widget error says.

The JupyterLab server itself is started by ``run.sh``; these helpers only open the browser.
Debian's chromium is used (no browser download is possible here), with the flags that keep it
from reaching for the network, in a throw-away profile.
"""

import os
import tempfile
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
