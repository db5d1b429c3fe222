"""Notebook 09 in JupyterLab in headless Chromium: the explorer renders and follows its sliders.

Run by ``tests/browser/run.sh`` (``make test-browser``), which starts the JupyterLab server and
passes its address and token in ``COURSE_KIN_LAB_URL`` and ``COURSE_KIN_LAB_TOKEN``. Without them
(a plain ``pytest tests``) the module is skipped.
"""

import os
import re
import time

import pytest

if not os.environ.get("COURSE_KIN_LAB_URL"):
    pytest.skip("run by tests/browser/run.sh (needs a JupyterLab server)", allow_module_level=True)

from harness import WIDGET_ERRORS, chromium, screenshot_dir  # noqa: E402
from playwright.sync_api import expect  # noqa: E402

NOTEBOOK = "09_explorer.ipynb"


def _log(message: str) -> None:
    print(f"[browser] {message}", flush=True)


def _readout(page) -> str:
    # text_content, not inner_text: JupyterLab may leave cells out of view unrendered.
    return (page.locator(".course-kin-readout").text_content() or "").strip()


def _line(readout: str, marker: str) -> str:
    return next((line for line in readout.splitlines() if marker in line), "")


def _wait_readout(page, condition, what: str, before: str, timeout_s: float = 20.0) -> str:
    """Wait until the readout satisfies ``condition`` (and differs from ``before``)."""
    deadline = time.monotonic() + timeout_s
    now = before
    while time.monotonic() < deadline:
        now = _readout(page)
        if now and now != before and condition(now):
            return now
        page.wait_for_timeout(200)
    raise AssertionError(f"the readout did not follow {what}; it says:\n{now}")


def _assert_no_widget_error(page) -> None:
    text = page.locator(".jp-Notebook").text_content() or ""
    for message in WIDGET_ERRORS:
        assert message not in text, f"the notebook shows {message!r}"
    _assert_no_traceback(page)


def _assert_no_traceback(page) -> None:
    stderr = '.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.stderr"]'
    for output in page.locator(stderr).all():
        text = output.text_content() or ""
        assert "Traceback" not in text, "a cell failed:\n" + text[-1500:]


def _accept_kernel_dialog(page) -> bool:
    """If JupyterLab asks which kernel to use (it can, while the session is still starting),
    keep its choice (Python 3) and say so."""
    dialog = page.locator(".jp-Dialog", has_text="Select Kernel")
    if dialog.count() and dialog.first.is_visible():
        dialog.first.locator(".jp-mod-accept").click()
        _log("accepted the 'Select Kernel' dialog (Python 3)")
        return True
    return False


def _wait_kernel_idle(page, timeout_s: float) -> None:
    """Wait until the notebook has a kernel and it is idle: the status bar says '| Idle' and the
    toolbar's execution indicator 'idle' (it says so even before a kernel exists)."""
    status = page.get_by_text(re.compile(r"\| Idle$"))
    indicator = page.locator('.jp-Notebook-ExecutionIndicator[data-status="idle"]')
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        _accept_kernel_dialog(page)
        if status.count() and indicator.count():
            return
        page.wait_for_timeout(250)
    raise AssertionError(f"the kernel was not idle within {timeout_s:.0f} s")


def _wait_all_cells_ran(page, timeout_s: float) -> None:
    """Wait until every code cell shows an execution count '[n]:' (none '[ ]:' or '[*]:')."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        _accept_kernel_dialog(page)
        _assert_no_traceback(page)
        done = page.evaluate(
            """() => {
                const prompts = [...document.querySelectorAll('.jp-CodeCell .jp-InputPrompt')];
                return prompts.length > 0 && prompts.every(p => /\\[\\d+\\]/.test(p.textContent));
            }""")
        if done:
            return
        page.wait_for_timeout(250)
    raise AssertionError(f"the cells did not all run within {timeout_s:.0f} s")


def _menu(page, menu: str, item: str) -> None:
    page.locator(".lm-MenuBar-itemLabel", has_text=re.compile(f"^{menu}$")).click()
    page.locator(".lm-Menu-itemLabel", has_text=re.compile(f"^{item}$")).click()


def test_explorer_renders_and_follows_its_sliders():
    url = os.environ["COURSE_KIN_LAB_URL"]
    token = os.environ["COURSE_KIN_LAB_TOKEN"]
    shots = screenshot_dir()
    console_errors = []
    with chromium(1400, 1000) as context:
        try:
            page = context.pages[0] if context.pages else context.new_page()
            page.set_default_timeout(60_000)
            page.on("console",
                    lambda m: console_errors.append(m.text) if m.type == "error" else None)
            page.goto(f"{url}/lab/tree/{NOTEBOOK}?token={token}")
            page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=60_000)
            _wait_kernel_idle(page, 60)
            _log("notebook open, kernel idle")

            # Clear the stored outputs first, so that what follows can only come from this run;
            # then Run > Run All Cells, as a student would.
            _menu(page, "Edit", "Clear Outputs of All Cells")
            expect(page.locator(".course-kin-readout")).to_have_count(0, timeout=10_000)
            page.wait_for_function(
                """() => [...document.querySelectorAll('.jp-CodeCell .jp-InputPrompt')]
                           .every(p => !/\\d/.test(p.textContent))""", timeout=10_000)
            _menu(page, "Run", "Run All Cells")
            _wait_all_cells_ran(page, 60)
            _wait_kernel_idle(page, 30)
            _log("all cells ran")

            _assert_no_widget_error(page)
            explorer = page.locator(".course-kin-explorer")
            expect(explorer).to_be_visible()
            sliders = page.locator(".course-kin-explorer .widget-slider").count()
            assert sliders >= 16, f"expected the 16 sliders of the explorer, found {sliders}"
            expect(page.locator(".course-kin-figure")).to_be_visible()
            first = _readout(page)
            assert "4.585 mm" in first and "not magnified" in first, first
            image_before = page.locator(".course-kin-figure").get_attribute("src")
            explorer.scroll_into_view_if_needed()
            page.screenshot(path=str(shots / "explorer_before.png"))
            _log("readout: " + first.splitlines()[0])

            # 1. The keyboard on the handle of the q1 slider: one step of 0.5 deg.
            handle = page.locator(".course-kin-q1 .noUi-handle")
            handle.focus()
            handle.press("ArrowRight")
            after_keys = _wait_readout(page, lambda text: text.startswith("pose q = (45.5,"),
                                       "pressing ArrowRight on the q1 slider", first)
            _log("after the key: " + after_keys.splitlines()[0])

            # 2. Typing a value into the number box of the dq5 slider: the orientation error
            #    changes, the tool point stays (q5 turns about the tool offset, see notebook 09).
            box = page.locator(".course-kin-dq5 .widget-readout")
            box.click()
            page.keyboard.press("Control+A")
            page.keyboard.type("0.900")
            page.keyboard.press("Enter")
            after_typing = _wait_readout(page, lambda text: _line(text, "|w|") != _line(
                after_keys, "|w|"), "typing 0.9 into the dq5 box", after_keys)
            _log("after typing: " + _line(after_typing, "|w|"))
            assert _line(after_typing, "|dp|") == _line(after_keys, "|dp|"), "dq5 moved the tool"
            assert after_typing.startswith("pose q = (45.5,"), after_typing

            # The drawing was redrawn, and still no widget error anywhere.
            page.wait_for_function(
                "(before) => document.querySelector('.course-kin-figure').src !== before",
                arg=image_before, timeout=20_000)
            _assert_no_widget_error(page)
            explorer.scroll_into_view_if_needed()
            page.screenshot(path=str(shots / "explorer_after.png"))
            explorer.screenshot(path=str(shots / "explorer_widget.png"))
            _log(f"screenshots in {shots}")
        except Exception:
            try:
                page.screenshot(path=str(shots / "failure.png"))
                _log(f"failure screenshot: {shots / 'failure.png'}")
            except Exception:  # noqa: BLE001 - the original error matters more
                pass
            if console_errors:
                _log("browser console errors:\n  " + "\n  ".join(console_errors[-10:]))
            raise
