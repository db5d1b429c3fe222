"""Every notebook, opened in JupyterLab in headless Chromium, renders its math and its plots.

What a student sees first are the stored outputs, so nothing is run: each ``notebooks/NN_*.ipynb``
is opened as it is, and once JupyterLab has drawn it we check, cell by cell, against the notebook
file itself:

- every formula of a markdown cell (``$...$``, ``$$...$$``, ``\\begin{...}``) became a MathJax
  3 ``mjx-container``, no MathJax error marker is shown and no raw ``$``, ``\\begin{`` or
  ``\\command`` is left in the rendered text;
- every stored ``text/latex`` output (sympy's) is typeset the same way;
- every stored ``image/png`` output is an ``<img>`` that loaded (``naturalWidth > 0``);
- no widget error text, except in notebook 09 (its widget state is not stored, by design; and a
  notebook nobody ran here is not trusted, so JupyterLab shows the text/plain of a stored widget);
- the file on disk is byte for byte unchanged afterwards (autosave is off in the harness).

JupyterLab attaches cells lazily and may skip the rendering of cells out of view
(``windowingMode``), so the viewport is grown to the height of the whole notebook (which also
gives one full-page screenshot per notebook in ``COURSE_KIN_SCREENSHOT_DIR``), and the cells are
read while scrolling through the notebook panel, keyed by their index, in case some are still
detached.

Run by ``tests/browser/run.sh`` (``make test-browser``), which starts the JupyterLab server and
passes ``COURSE_KIN_LAB_URL``, ``COURSE_KIN_LAB_TOKEN`` and ``CHROMIUM``. Without them (a plain
``pytest tests``) the module is skipped.
"""

import json
import os
import re
import time
import urllib.parse
import urllib.request
from pathlib import Path

import pytest

if not os.environ.get("COURSE_KIN_LAB_URL"):
    pytest.skip("run by tests/browser/run.sh (needs a JupyterLab server)", allow_module_level=True)

from harness import WIDGET_ERRORS, chromium, screenshot_dir  # noqa: E402

NOTEBOOK_DIR = Path(__file__).resolve().parents[2] / "notebooks"
NOTEBOOKS = sorted(p.name for p in NOTEBOOK_DIR.glob("[0-9][0-9]_*.ipynb"))
WIDGET_NOTEBOOK = "09_explorer.ipynb"
WIDTH, HEIGHT = 1400, 1000
MAX_HEIGHT = 32_000  # taller notebooks are checked by scrolling; the screenshot shows their top
RENDER_TIMEOUT_S = 30.0
IMAGE_MIMES = ("image/png", "image/jpeg", "image/gif")
# What JupyterLab prefers over text/latex or an image when an output carries several (its ranks).
RICHER_THAN_LATEX = ("application/vnd.jupyter.widget-view+json", "application/javascript",
                     "text/html", "text/markdown")
RICHER_THAN_IMAGE = RICHER_THAN_LATEX + ("text/latex", "image/svg+xml")


def _log(message: str) -> None:
    print(f"[render] {message}", flush=True)


# --- what the notebook file says each cell must show -------------------------------------------

_FENCE = re.compile(r"^(```|~~~).*?^\1", re.S | re.M)
_CODE_SPAN = re.compile(r"(`+)(?!`).*?(?<!`)\1(?!`)", re.S)
_MATH = re.compile(
    r"\$\$.+?\$\$"                                  # display $$...$$
    r"|\\\[.+?\\\]"                                # display \[...\]
    r"|\\begin\{([a-zA-Z*]+)\}.+?\\end\{\1\}"      # a bare environment
    r"|\\\(.+?\\\)"                                # inline \(...\)
    r"|(?<![\\$])\$(?!\$)(?:\\.|[^$\\])+?\$",      # inline $...$
    re.S)


def count_formulas(markdown: str) -> int:
    """How many formulas MathJax must typeset in a markdown cell's source (code is not math).

    >>> count_formulas(r"Let $q$ be $$\\frac{1}{2}$$ and `$not$` nor a price \\$5.")
    2
    """
    text = _CODE_SPAN.sub("", _FENCE.sub("", markdown)).replace(r"\$", "")
    return len(_MATH.findall(text))


def _source(cell) -> str:
    source = cell.get("source", "")
    return "".join(source) if isinstance(source, list) else source


def expectations(path: Path) -> list[dict]:
    """Per cell of the notebook file: its type, formulas, LaTeX outputs and images to show."""
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    expected = []
    for index, cell in enumerate(cells):
        source = _source(cell)
        entry = {"index": index, "type": cell["cell_type"], "formulas": 0, "latex": 0, "images": 0,
                 "head": (source.strip().splitlines() or [""])[0][:60]}
        if cell["cell_type"] == "markdown":
            entry["formulas"] = count_formulas(source)
        for output in cell.get("outputs", []) if cell["cell_type"] == "code" else []:
            data = output.get("data", {})
            if "text/latex" in data and not any(m in data for m in RICHER_THAN_LATEX):
                entry["latex"] += 1
            image = any(m in data for m in IMAGE_MIMES)
            if image and not any(m in data for m in RICHER_THAN_IMAGE):
                entry["images"] += 1
        expected.append(entry)
    return expected


# --- what the browser shows -----------------------------------------------------------------------

# One record per attached cell of the visible notebook, keyed by its index in the notebook.
_READ_CELLS = r"""() => {
  const panel = document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden)');
  if (!panel) return null;
  const nb = panel.querySelector('.jp-Notebook');
  const outer = panel.querySelector('.jp-WindowedPanel-outer');
  const leftover = (el) => {
    const copy = el.cloneNode(true);
    copy.querySelectorAll('mjx-container, code, pre, .MathJax, script').forEach(n => n.remove());
    return copy.textContent;
  };
  const errors = (el) => el.querySelectorAll('mjx-merror, merror, [data-mjx-error]').length;
  const cells = [...nb.querySelectorAll('.jp-Cell')].map((cell, position) => {
    const attr = cell.getAttribute('data-windowed-list-index');
    const record = {
      index: attr === null ? position : Number(attr),
      type: cell.classList.contains('jp-MarkdownCell') ? 'markdown'
          : cell.classList.contains('jp-CodeCell') ? 'code' : 'raw',
      rendered: true, formulas: 0, errors: 0, raw: '', latex: [], images: [], widget_error: '',
      output_errors: 0,
    };
    if (record.type === 'markdown') {
      const md = cell.querySelector('.jp-RenderedMarkdown');
      record.rendered = cell.classList.contains('jp-mod-rendered') && md !== null;
      if (md) {
        record.formulas = md.querySelectorAll('mjx-container').length;
        record.errors = errors(md);
        record.raw = leftover(md);
      }
    } else if (record.type === 'code') {
      record.latex = [...cell.querySelectorAll('.jp-RenderedLatex')].map(el => ({
        formulas: el.querySelectorAll('mjx-container').length, errors: errors(el),
        raw: leftover(el)}));
      record.images = [...cell.querySelectorAll('.jp-OutputArea-output img')].map(img => ({
        complete: img.complete, width: img.naturalWidth}));
      const outputs = cell.querySelector('.jp-OutputArea');
      record.widget_error = outputs ? outputs.textContent : '';
      record.output_errors = outputs ? errors(outputs) : 0;  // also markdown or HTML outputs
    }
    return record;
  });
  return {cells, scrollTop: outer.scrollTop, scrollHeight: outer.scrollHeight,
          clientHeight: outer.clientHeight};
}"""


def _raw_tex(text: str) -> str:
    """The first piece of TeX source left visible in rendered text ('' if none)."""
    match = re.search(r"\$\$|\\begin\{|\\[A-Za-z]{2,}|\$[^$\n]*\$", text)
    if not match:
        return ""
    start = max(match.start() - 20, 0)
    return " ".join(text[start:match.end() + 30].split())


def problems(name: str, expected: list[dict], seen: dict[int, dict]) -> list[str]:
    """Every difference between what the file says and what the browser shows, one line each."""
    out = []
    for want in expected:
        where = f"{name} cell {want['index']} ({want['type']}, {want['head']!r})"
        got = seen.get(want["index"])
        if got is None:
            out.append(f"{where}: never attached to the page")
            continue
        if got["type"] != want["type"]:
            out.append(f"{where}: shown as a {got['type']} cell")
            continue
        if want["type"] == "markdown":
            if not got["rendered"]:
                out.append(f"{where}: the markdown is not rendered")
            if got["formulas"] != want["formulas"]:
                out.append(f"{where}: {got['formulas']} MathJax formulas shown, "
                           f"{want['formulas']} in the source")
            if got["errors"]:
                out.append(f"{where}: {got['errors']} MathJax error marker(s)")
            if raw := _raw_tex(got["raw"]):
                out.append(f"{where}: raw TeX left in the rendered text: {raw!r}")
        elif want["type"] == "code":
            if len(got["latex"]) != want["latex"]:
                out.append(f"{where}: {len(got['latex'])} LaTeX outputs shown, "
                           f"{want['latex']} stored")
            for k, latex in enumerate(got["latex"]):
                if latex["formulas"] == 0:
                    out.append(f"{where}: LaTeX output {k} is not typeset")
                if latex["errors"]:
                    out.append(f"{where}: LaTeX output {k} has {latex['errors']} MathJax error(s)")
                if raw := _raw_tex(latex["raw"]):
                    out.append(f"{where}: LaTeX output {k} shows raw TeX: {raw!r}")
            if got["output_errors"] and not any(latex["errors"] for latex in got["latex"]):
                out.append(f"{where}: {got['output_errors']} MathJax error marker(s) "
                           "in its outputs")
            if len(got["images"]) != want["images"]:
                out.append(f"{where}: {len(got['images'])} images shown, {want['images']} stored")
            for k, image in enumerate(got["images"]):
                if not (image["complete"] and image["width"] > 0):
                    out.append(f"{where}: image {k} did not load (naturalWidth {image['width']})")
            if name != WIDGET_NOTEBOOK:
                for message in WIDGET_ERRORS:
                    if message in got["widget_error"]:
                        out.append(f"{where}: the output says {message!r}")
    return out


def _read_all(page) -> tuple[dict[int, dict], dict]:
    """Read every cell, scrolling the notebook panel top to bottom in steps of its height."""
    seen: dict[int, dict] = {}
    page.evaluate("() => document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden) "
                  ".jp-WindowedPanel-outer').scrollTo(0, 0)")
    while True:
        state = page.evaluate(_READ_CELLS)
        seen.update({cell["index"]: cell for cell in state["cells"]})
        if state["scrollTop"] + state["clientHeight"] >= state["scrollHeight"] - 2:
            return seen, state
        page.evaluate("(y) => document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden) "
                      ".jp-WindowedPanel-outer').scrollTo(0, y)",
                      state["scrollTop"] + max(state["clientHeight"] - 50, 100))
        page.wait_for_timeout(150)


_CONTENT_HEIGHT = r"""() => {
  // The height the page needs to show every cell without scrolling: the cells' own height (not
  // the scroll height, which the 'scroll past end' padding makes grow with the viewport), plus
  // everything around the notebook panel.
  const panel = document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden)');
  const outer = panel.querySelector('.jp-WindowedPanel-outer');
  const inner = panel.querySelector('.jp-WindowedPanel-inner');
  const footer = panel.querySelector('.jp-Notebook-footer');
  return Math.ceil(inner.getBoundingClientRect().height + (footer ? footer.offsetHeight : 0)
                   + window.innerHeight - outer.clientHeight + 40);
}"""


def _fit_viewport(page, height: int = HEIGHT) -> int:
    """Grow the viewport until every cell fits without scrolling (up to MAX_HEIGHT)."""
    for _ in range(6):
        wanted = min(max(page.evaluate(_CONTENT_HEIGHT), HEIGHT), MAX_HEIGHT)
        if abs(wanted - height) <= 4:
            break
        height = wanted
        page.set_viewport_size({"width": WIDTH, "height": height})
        page.wait_for_timeout(250)  # content-visibility: cells now in view get their real size
    return height


_ATTACHED = ("() => document.querySelectorAll('.jp-NotebookPanel:not(.lm-mod-hidden) "
             ".jp-Cell').length")


def _wait_attached(page, n_cells: int, timeout_s: float = 20.0) -> int:
    """Wait until the n cells are in the page; return the viewport height that shows them all.

    JupyterLab attaches cells in batches when idle; in windowing mode 'full' it attaches only the
    cells in view, so when the count stops growing the viewport grows to the notebook's height.
    """
    height, last, still = HEIGHT, -1, 0
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        count = page.evaluate(_ATTACHED)
        if count >= n_cells:
            break
        still = still + 1 if count == last else 0
        last = count
        if still >= 4:
            if height >= MAX_HEIGHT:  # taller than the cap: _read_all scrolls to the rest
                break
            height, still = _fit_viewport(page, height), 0
        page.wait_for_timeout(200)
    return _fit_viewport(page, height)


def _stop_sessions(notebook: str) -> None:
    """Shut the kernel JupyterLab started for the notebook down (2 cores are shared)."""
    url, token = os.environ["COURSE_KIN_LAB_URL"], os.environ["COURSE_KIN_LAB_TOKEN"]
    headers = {"Authorization": f"token {token}"}
    try:
        with urllib.request.urlopen(urllib.request.Request(f"{url}/api/sessions", headers=headers),
                                    timeout=5) as reply:
            sessions = json.load(reply)
        for session in sessions:
            if session.get("path") == notebook:
                request = urllib.request.Request(
                    f"{url}/api/sessions/{urllib.parse.quote(session['id'])}", headers=headers,
                    method="DELETE")
                urllib.request.urlopen(request, timeout=5).close()
    except OSError as error:  # the server stops with the harness anyway
        _log(f"could not stop the kernel of {notebook}: {error}")


@pytest.fixture(scope="module")
def browser():
    with chromium(WIDTH, HEIGHT) as context:
        yield context


@pytest.fixture(scope="module")
def shots() -> Path:
    return screenshot_dir()


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 2, f"no notebooks/NN_*.ipynb found in {NOTEBOOK_DIR}"


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_notebook_renders_its_math_and_plots(notebook, browser, shots):
    url, token = os.environ["COURSE_KIN_LAB_URL"], os.environ["COURSE_KIN_LAB_TOKEN"]
    path = NOTEBOOK_DIR / notebook
    before = path.read_bytes()
    expected = expectations(path)
    start = time.monotonic()
    console_errors: list[str] = []
    page = browser.new_page()
    page.set_default_timeout(60_000)
    page.on("console", lambda m: console_errors.append(m.text) if m.type == "error" else None)
    shot = shots / f"render_{path.stem}.png"
    try:
        # A workspace of its own, reset: only this notebook is open, nothing else is restored.
        workspace = "render-" + path.stem.split("_")[0]
        page.goto(f"{url}/lab/workspaces/{workspace}/tree/{notebook}?reset&token={token}")
        page.wait_for_selector(".jp-NotebookPanel:not(.lm-mod-hidden) .jp-Notebook .jp-Cell",
                               timeout=60_000)
        # Fold the file browser away: the notebook gets the width, the screenshot the notebook.
        page.locator(".jp-SideBar.jp-mod-left .lm-TabBar-tab.lm-mod-current").first.click()
        height = _wait_attached(page, len(expected))

        # Wait until what the page shows matches the file, or stops changing, or time is up.
        deadline = time.monotonic() + RENDER_TIMEOUT_S
        previous = None
        while True:
            seen, state = _read_all(page)
            found = problems(notebook, expected, seen)
            if not found or time.monotonic() > deadline:
                break
            if found == previous:  # stable but wrong: one more look after a pause, then judge
                page.wait_for_timeout(1000)
                seen, state = _read_all(page)
                found = problems(notebook, expected, seen)
                if found == previous:
                    break
            previous = found
            page.wait_for_timeout(300)
            height = _fit_viewport(page, height)

        # All attached now: the final size of the page, a last reading, the screenshot.
        if not found:
            height = _fit_viewport(page, height)
            seen, state = _read_all(page)
            found = problems(notebook, expected, seen)
        page.evaluate("() => document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden) "
                      ".jp-WindowedPanel-outer').scrollTo(0, 0)")
        page.screenshot(path=str(shot), full_page=True)
        formulas = sum(c["formulas"] for c in seen.values()) + \
            sum(len(c["latex"]) for c in seen.values())
        images = sum(len(c["images"]) for c in seen.values())
        _log(f"{notebook}: {len(seen)}/{len(expected)} cells, {formulas} typeset formulas and "
             f"LaTeX outputs, {images} images, page {height} px, {time.monotonic() - start:.1f} s, "
             f"screenshot {shot}")
        assert not found, (f"{notebook} does not render as stored ({len(found)} problem(s), "
                           f"screenshot {shot}):\n  " + "\n  ".join(found))
        # Opening must not modify it: JupyterLab marks a notebook dirty when its stored metadata
        # (the kernel's display name, say) differs from the running kernel's, and a student's
        # autosave would then rewrite every notebook she merely opens.
        page.get_by_text(re.compile(r"\| Idle$")).first.wait_for(timeout=60_000)
        page.wait_for_timeout(500)
        dirty = page.locator(".lm-TabBar-tab.jp-mod-dirty").count()
        assert dirty == 0, f"{notebook}: JupyterLab marks it modified as soon as it is opened"
    except Exception:
        if console_errors:
            _log("browser console errors:\n  " + "\n  ".join(console_errors[-10:]))
        raise
    finally:
        page.close()
        _stop_sessions(notebook)
    assert path.read_bytes() == before, f"{notebook} was written to while open in JupyterLab"
