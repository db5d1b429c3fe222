"""The course website (``make book``) works in a real browser, offline, page by page.

``build/book`` is served on 127.0.0.1 (a random free port, Python's ``http.server`` in a thread of
this test) and crawled from ``index.html`` in headless Chromium, following every internal link.
On every HTML page:

- math is typeset: every ``.math`` element Sphinx wrote holds a MathJax ``mjx-container``, no
  MathJax error (``merror``) is shown, and no raw TeX (``$...$``, ``\\(``, ``\\[``, ``\\begin{``,
  ``\\frac``...) is left in the text outside code;
- every image loaded (``naturalWidth > 0``);
- every internal ``a[href]`` answers HTTP 200 and its ``#anchor``, if any, exists on the target;
- nothing is fetched from another host (the site must not depend on a CDN) and no script fails.

And the site as a whole: the start page lists every ``notebooks/NN_*.ipynb`` in order and cites
the paper, each notebook page links to the previous and the next one, the search finds a word of
the course, the reference solutions are folded (closed ``details``) or, in a student edition,
absent, and a live widget is replaced by a picture and a line saying how to run it live.

Run by ``tests/browser/run.sh`` (``make test-browser``, which builds the book first), which sets
``COURSE_KIN_BOOK_DIR``. Without it (a plain ``pytest tests``) the module is skipped.
"""

import functools
import http.server
import json
import os
import re
import threading
import urllib.error
import urllib.parse
import urllib.request
from collections import deque
from html.parser import HTMLParser
from pathlib import Path

import pytest

if not os.environ.get("COURSE_KIN_BOOK_DIR"):
    pytest.skip("run by tests/browser/run.sh (needs the built book)", allow_module_level=True)

from harness import chromium, screenshot_dir  # noqa: E402

BOOK_DIR = Path(os.environ["COURSE_KIN_BOOK_DIR"]).resolve()
NOTEBOOK_DIR = Path(__file__).resolve().parents[2] / "notebooks"
NOTEBOOKS = sorted(p.stem for p in NOTEBOOK_DIR.glob("[0-9][0-9]_*.ipynb"))
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
MATHJAX_TIMEOUT_MS = 30_000
# Raw TeX a reader must never see (outside code): delimiters, environments, common commands.
RAW_TEX = re.compile(r"\\\(|\\\)|\\\[|\\\]|\$\$|\\begin\{|\\end\{|\\frac|\\mathrm|\\left|"
                     r"\\right|\\Delta|\\theta|(?<![\w$])\$[^$\s][^$\n]{0,200}?\$(?![\w$])")


def _log(message: str) -> None:
    print(f"[book] {message}", flush=True)


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args) -> None:  # no line per request in the test output
        pass

    def list_directory(self, path):  # a static host (GitHub Pages) lists no folder: 404
        self.send_error(404, "no index.html in this folder")


@pytest.fixture(scope="module")
def site():
    """The book served on 127.0.0.1 at a random port: its base URL."""
    assert (BOOK_DIR / "index.html").is_file(), f"no {BOOK_DIR}/index.html: run `make book`"
    handler = functools.partial(_Quiet, directory=str(BOOK_DIR))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()


class _Anchors(HTMLParser):
    """The ids and names an HTML file defines (what ``#fragment`` links may point to)."""

    def __init__(self) -> None:
        super().__init__()
        self.anchors: set[str] = set()

    def handle_starttag(self, tag, attrs) -> None:
        for key, value in attrs:
            if key in ("id", "name") and value:
                self.anchors.add(value)


@functools.cache
def _fetch(url: str) -> tuple[int, str, set[str]]:
    """HTTP status, content type and (for HTML) anchors of a URL of the served book."""
    try:
        with urllib.request.urlopen(url, timeout=10) as reply:
            kind = reply.headers.get_content_type()
            body = reply.read()
            status = reply.status
    except urllib.error.HTTPError as error:
        return error.code, "", set()
    anchors: set[str] = set()
    if kind == "text/html":
        parser = _Anchors()
        parser.feed(body.decode("utf-8", "replace"))
        anchors = parser.anchors
    return status, kind, anchors


# What each page is checked for, in the page (after MathJax has finished).
_PAGE_FACTS = """async () => {
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    await MathJax.startup.promise;
  }
  const imgs = Array.from(document.images);
  for (const img of imgs) { img.loading = "eager"; }
  await Promise.all(imgs.map(img => img.decode().catch(() => null)));
  const skip = "pre, code, script, style, textarea, mjx-container, .highlight, .linenodiv";
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  const texts = [];
  for (let node = walker.nextNode(); node; node = walker.nextNode()) {
    if (!node.parentElement.closest(skip)) { texts.push(node.textContent); }
  }
  const math = Array.from(document.querySelectorAll(".math"));
  return {
    mathjax: !!window.MathJax,
    math: math.length,
    untypeset: math.filter(m => !m.querySelector("mjx-container"))
                   .map(m => m.textContent.slice(0, 80)),
    merror: document.querySelectorAll("mjx-merror, [data-mjx-error], .MathJax_Error").length,
    text: texts.join(" "),
    images: imgs.map(img => ({src: img.currentSrc || img.src, width: img.naturalWidth})),
    links: Array.from(document.querySelectorAll("a[href]")).map(a => a.href),
    prev: (document.querySelector(".prev-next-area a.left-prev") || {}).href || null,
    next: (document.querySelector(".prev-next-area a.right-next") || {}).href || null,
    folded: Array.from(document.querySelectorAll("details.hide")).map(d => ({
      open: d.open, summary: d.querySelector("summary").textContent.trim()})),
  };
}"""


def _raw_tex(text: str) -> list[str]:
    """The raw TeX left in a page's text (the text outside code and typeset math).

    >>> _raw_tex(r"a price of 5 $ and a formula $x$ and \\frac{1}{2}")
    ['$x$', '\\\\frac']
    """
    return [m.group(0) for m in RAW_TEX.finditer(text)]


def _is_page(url: str) -> bool:
    path = urllib.parse.urlsplit(url).path
    return path.endswith((".html", "/"))


def _crawl(context, base: str) -> dict[str, dict]:
    """Visit every internal HTML page reachable from the start page; check it; its facts."""
    pages: dict[str, dict] = {}
    queue = deque([base + "index.html", base + "search.html"])
    problems: list[str] = []
    foreign: list[str] = []
    page = context.new_page()
    page.on("request", lambda r: foreign.append(r.url)
            if not r.url.startswith((base, "data:", "blob:", "about:")) else None)
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    while queue:
        url = queue.popleft()
        if url in pages:
            continue
        foreign.clear()
        errors.clear()
        status, _, _ = _fetch(url)
        assert status == 200, f"{url}: HTTP {status}"
        page.goto(url, wait_until="load")
        facts = page.evaluate(_PAGE_FACTS)
        pages[url] = facts
        name = url.removeprefix(base)
        if facts["math"] and not facts["mathjax"]:
            problems.append(f"{name}: {facts['math']} formulas but MathJax is not loaded")
        if facts["untypeset"]:
            problems.append(f"{name}: formulas not typeset: {facts['untypeset'][:3]}")
        if facts["merror"]:
            problems.append(f"{name}: {facts['merror']} MathJax error(s) shown")
        if raw := _raw_tex(facts["text"]):
            problems.append(f"{name}: raw TeX in the text: {raw[:5]}")
        if broken := [i["src"] for i in facts["images"] if not i["width"]]:
            problems.append(f"{name}: images that did not load: {broken}")
        if foreign:
            problems.append(f"{name}: fetched from another host: {sorted(set(foreign))[:5]}")
        if errors:
            problems.append(f"{name}: script errors: {errors[:3]}")
        for link in facts["links"]:
            if not link.startswith(base):
                continue  # external links are not followed (the test runs offline)
            target, _, fragment = link.partition("#")
            status, kind, anchors = _fetch(target)
            if status != 200:
                problems.append(f"{name}: link to {link.removeprefix(base)}: HTTP {status}")
            elif fragment and kind == "text/html" \
                    and urllib.parse.unquote(fragment) not in anchors:
                problems.append(f"{name}: link to {link.removeprefix(base)}: no such anchor")
            elif kind == "text/html" and _is_page(target) and target not in pages:
                queue.append(target)
        _log(f"{name}: {facts['math']} formulas, {len(facts['images'])} images, "
             f"{len(facts['links'])} links")
    page.close()
    assert not problems, "the book has broken pages:\n" + "\n".join(problems)
    return pages


def _notebook(stem: str) -> dict:
    return json.loads((NOTEBOOK_DIR / f"{stem}.ipynb").read_text(encoding="utf-8"))


def test_every_page_typesets_its_math_loads_its_images_and_links_resolve(site):
    with chromium() as context:
        pages = _crawl(context, site)
        shots = screenshot_dir()
        page = context.new_page()
        for name in ("index", NOTEBOOKS[-1]):
            page.goto(f"{site}{name}.html", wait_until="load")
            page.evaluate("() => window.MathJax && MathJax.startup && MathJax.startup.promise")
            page.screenshot(path=str(shots / f"book_{name}.png"), full_page=True)
        _log(f"{len(pages)} pages checked; screenshots in {shots}")

        # The search (Sphinx's, in JavaScript over searchindex.js) finds a word of the course.
        page.goto(f"{site}search.html?q=situation", wait_until="load")
        page.wait_for_selector("#search-results li", timeout=MATHJAX_TIMEOUT_MS)
        assert page.locator("#search-results li").count() >= 2
        page.close()

    index = pages[site + "index.html"]
    assert "Acta Technica Napocensis" in index["text"] and "Detesan" in index["text"]
    listed = [u.removeprefix(site).removesuffix(".html") for u in index["links"]
              if u.startswith(site) and u.removeprefix(site).removesuffix(".html") in NOTEBOOKS]
    assert list(dict.fromkeys(listed)) == NOTEBOOKS, "the start page lists every notebook in order"

    student = "student edition" in index["text"]
    order = ["index", *NOTEBOOKS]
    for before, stem, after in zip(order[:-1], order[1:], [*order[2:], None], strict=True):
        facts = pages.get(f"{site}{stem}.html")
        assert facts, f"{stem}.html is not reachable from the start page"
        assert facts["prev"] == f"{site}{before}.html", f"{stem}: previous is not {before}"
        assert facts["next"] == (f"{site}{after}.html" if after else None), f"{stem}: next"
        cells = _notebook(stem)["cells"]
        solutions = [c for c in cells if "solution" in c["metadata"].get("tags", [])]
        folded = [d for d in facts["folded"] if "reference solution" in d["summary"]]
        assert len(folded) == (0 if student else len(solutions)), f"{stem}: solutions"
        assert not any(d["open"] for d in folded), f"{stem}: a solution is shown unfolded"
        widgets = sum(WIDGET_MIME in o.get("data", {}) for c in cells for o in c.get("outputs", []))
        assert facts["text"].count("the widget is live only in a running notebook") == widgets
