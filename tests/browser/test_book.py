"""The course website (``make book``) works in a real browser, offline, page by page.

``build/book`` is served on 127.0.0.1 (a random free port, Python's ``http.server`` in a thread of
this test) and crawled from ``index.html`` in headless Chromium, following every internal link.
On every HTML page, at 1400 px:

- math is typeset: every ``.math`` element Sphinx wrote holds a MathJax ``mjx-container``, no
  MathJax error (``merror``) is shown, and no raw TeX (``$...$``, ``\\(``, ``\\[``, ``\\begin{``,
  ``\\frac``...) is left in the text outside code;
- every image loaded (``naturalWidth > 0``) and has a text alternative (an ``alt`` that is
  neither empty nor a file name);
- every internal ``a[href]`` answers HTTP 200 and its ``#anchor``, if any, exists on the target;
- nothing is fetched from another host (the site must not depend on a CDN) and no script fails;
- no verdict of an exercise check (``Correct: ...``, ``Not yet: ...``) is visible: the page shows
  no stub of an exercise as answered;
- the accessibility audit of axe-core (from the npm registry, installed by ``run.sh``) finds no
  violation of any impact;
- it weighs at most 1 MB with all it loads (uncached, MathJax aside), has a meta description
  (its notebook's first paragraph) and a favicon; no formula is a Tab stop unless it scrolls;
- no section is bold text instead of a heading, "notebook NN" is a link, every block of code
  has a copy button, and (with a repository) a "Suggest edit" link goes to its own source.

A page is tabbed through in light and dark (every stop with a visible focus ring, no formula a
stop unless it scrolls); at 375 px no word of a table cell is split, plots are shown at their
size, no solution toggle is covered (by "Back to top"), and the page-contents drawer closes
after a link in it; a page printed to PDF has nothing wider than the page and no shadow. The
bibliography page lists the paper and the works cited. ``COURSE_KIN_BOOK_PAGES=04_nominal_dgm``
checks only the pages named (the checks of the whole site are skipped).

On every page at 375 px (a phone) and at 1400 px: the page itself is never wider than the screen,
and a formula, table or block of code wider than its column is not cut: the box that holds it
scrolls, and shows a cue (a shadow, as a gradient or box shadow) that there is more; at 375 px
the page title takes at most a third of the first screen.

And the site as a whole: the start page lists every ``notebooks/NN_*.ipynb`` in order and cites
the paper, each notebook page links to the previous and the next one, the search finds a word of
the course and its snippets show neither raw TeX nor the labels of the page's buttons, each page
has one search box, the reference solutions are folded (closed ``details``, each holding the
verdict its check gave when the notebook was run) or, in a student edition, absent, a live
widget is replaced by a picture and a line saying how to run it live, the menu and the page's
contents open by a click at 1280 px and at 375 px and a link in them navigates, and the launch
buttons (Binder, JupyterHub through nbgitpuller) and the repository and issue links point where
``COURSE_KIN_REPOSITORY``, ``COURSE_KIN_BRANCH``, ``COURSE_KIN_BINDERHUB`` and
``COURSE_KIN_JUPYTERHUB`` say (which ``make test-browser`` sets, as ``make book`` reads them),
or are absent when no repository is given.

Run by ``tests/browser/run.sh`` (``make test-browser``, which builds the book first), which sets
``COURSE_KIN_BOOK_DIR`` and ``COURSE_KIN_AXE``. Without them (a plain ``pytest tests``) the
module is skipped.
"""

import functools
import json
import os
import re
import urllib.error
import urllib.parse
import urllib.request
from collections import deque
from html.parser import HTMLParser
from pathlib import Path

import pytest

if not os.environ.get("COURSE_KIN_BOOK_DIR"):
    pytest.skip("run by tests/browser/run.sh (needs the built book)", allow_module_level=True)

from harness import axe_source, chromium, screenshot_dir, static_server  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
BOOK_DIR = Path(os.environ["COURSE_KIN_BOOK_DIR"]).resolve()
NOTEBOOK_DIR = ROOT / "notebooks"
NOTEBOOKS = sorted(p.stem for p in NOTEBOOK_DIR.glob("[0-9][0-9]_*.ipynb"))
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
MATHJAX_TIMEOUT_MS = 30_000
WIDE, NARROW = (1400, 1000), (375, 667)
# COURSE_KIN_BOOK_PAGES=04_nominal_dgm,12_your_own_robot checks those pages only (no crawl; the
# checks of the whole site are skipped): for working on a page without the CPU of every page.
SELECTED = [name.strip().removesuffix(".html") for name in
            os.environ.get("COURSE_KIN_BOOK_PAGES", "").split(",") if name.strip()]
MAX_PAGE_BYTES = 1_000_000  # a page and its assets, uncompressed, MathJax excepted
MAX_TAB_STOPS = 400
# Raw TeX a reader must never see (outside code): delimiters, environments, common commands.
RAW_TEX = re.compile(r"\\\(|\\\)|\\\[|\\\]|\$\$|\\begin\{|\\end\{|\\frac|\\mathrm|\\left|"
                     r"\\right|\\Delta|\\theta|(?<![\w$])\$[^$\s][^$\n]{0,200}?\$(?![\w$])")
# What an exercise check prints (course_kin.checks), at the start of a line.
VERDICT = re.compile(r"^\s*(Correct|Not yet):", re.MULTILINE)
# The theme switcher's labels, which a search snippet showed instead of the course's text.
SWITCHER_LABELS = re.compile(r"System Settings|\bLight\b\s+\bDark\b")


def _log(message: str) -> None:
    print(f"[book] {message}", flush=True)


@pytest.fixture(scope="module")
def site():
    """The book served on 127.0.0.1 at a random port: its base URL."""
    assert (BOOK_DIR / "index.html").is_file(), f"no {BOOK_DIR}/index.html: run `make book`"
    with static_server(BOOK_DIR) as base:
        yield base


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


_MATHJAX_DONE = """async () => {
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    await MathJax.startup.promise;
  }
}"""

# Wide content (formulas, tables, code) that does not fit the box that would cut it: that box
# must scroll (overflow-x auto or scroll) and draw a cue that there is more (a gradient or a
# shadow); content outside the sidebars and dialogs, visible (not in a closed details).
_WIDE_CONTENT = """() => {
  const cut = [], uncued = [];
  const label = (kind, el) => kind + " '" +
      (el.textContent || "").replace(/\\s+/g, " ").trim().slice(0, 40) + "'";
  const items = [
    ...Array.from(document.querySelectorAll("mjx-container > mjx-math")).map(e => ["formula", e]),
    ...Array.from(document.querySelectorAll("table")).map(e => ["table", e]),
    ...Array.from(document.querySelectorAll("pre")).map(e => ["code", e]),
  ];
  for (const [kind, el] of items) {
    if (!el.checkVisibility() || el.closest(".bd-sidebar-primary, .bd-sidebar-secondary, dialog")) {
      continue;
    }
    let box = kind === "code" ? el : el.parentElement;
    // An inline box does not scroll whatever its overflow says: the box is further out.
    while (box !== document.documentElement && (getComputedStyle(box).overflowX === "visible"
                                               || getComputedStyle(box).display === "inline")) {
      box = box.parentElement;
    }
    const r = el.getBoundingClientRect(), b = box.getBoundingClientRect();
    const right = r.left + Math.max(r.width, el.scrollWidth - (box === el ? el.clientLeft : 0));
    const inner = box === document.documentElement ? innerWidth
                  : b.left + box.clientLeft + box.clientWidth;
    if (right <= inner + 2) { continue; }
    const style = getComputedStyle(box);
    if (!["auto", "scroll"].includes(style.overflowX) || box === document.documentElement) {
      cut.push(label(kind, el) + ` ${Math.round(right - inner)} px cut`);
    } else if (style.backgroundImage === "none" && style.boxShadow === "none") {
      uncued.push(label(kind, el) + ` scrolls ${Math.round(right - inner)} px with no cue`);
    }
  }
  return {cut, uncued, pageWidth: document.documentElement.scrollWidth, screen: innerWidth};
}"""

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
  const folded = Array.from(document.querySelectorAll("details.hide"));
  return {
    mathjax: !!window.MathJax,
    math: math.length,
    untypeset: math.filter(m => !m.querySelector("mjx-container"))
                   .map(m => m.textContent.slice(0, 80)),
    merror: document.querySelectorAll("mjx-merror, [data-mjx-error], .MathJax_Error").length,
    text: texts.join(" "),
    shown: document.body.innerText,
    images: imgs.map(img => ({src: img.currentSrc || img.src, width: img.naturalWidth,
                              alt: img.getAttribute("alt")})),
    links: Array.from(document.querySelectorAll("a[href]")).map(a => a.href),
    prev: (document.querySelector(".prev-next-area a.left-prev") || {}).href || null,
    next: (document.querySelector(".prev-next-area a.right-next") || {}).href || null,
    folded: folded.map(d => ({open: d.open, summary: d.querySelector("summary").textContent.trim(),
                              text: d.textContent})),
    // A paragraph that is only bold words: a section that is not a heading ("**Objectives**").
    // (A short one, without a full stop: a bold sentence of its own is emphasis, not a title.)
    boldLines: Array.from(document.querySelectorAll(".bd-article p")).filter(p =>
      p.children.length === 1 && p.firstElementChild.tagName === "STRONG"
      && p.textContent.trim() === p.firstElementChild.textContent.trim()
      && p.textContent.trim().length <= 60 && !/[.!?]$/.test(p.textContent.trim()))
      .map(p => p.textContent.trim()),
    // "notebook NN" in the prose that is not a link.
    unlinked: Array.from(document.querySelectorAll(".bd-article p, .bd-article li")).flatMap(p => {
      const copy = p.cloneNode(true);
      copy.querySelectorAll("a, code, .math, mjx-container, ul, ol").forEach(e => e.remove());
      return Array.from(copy.textContent.matchAll(/\\bnotebook\\s+(\\d\\d)\\b/gi), m => m[0]);
    }),
    code: document.querySelectorAll(".bd-article div.highlight pre").length,
    copyButtons: document.querySelectorAll(".bd-article div.highlight button.copybtn").length,
    editLinks: Array.from(document.querySelectorAll("a[href*='/edit/']")).map(a => a.href),
  };
}"""

# What a page weighs: it and every file it loaded, uncompressed (decodedBodySize), MathJax's
# files excepted (the budget leaves them out: they are the same on every page).
_WEIGHT = """() => {
  const files = [performance.getEntriesByType("navigation")[0],
                 ...performance.getEntriesByType("resource")];
  const counted = files.filter(f => !/\\/_static\\/mathjax\\//.test(f.name));
  return {bytes: counted.reduce((sum, f) => sum + (f.decodedBodySize || 0), 0),
          requests: counted.length,
          largest: counted.sort((a, b) => b.decodedBodySize - a.decodedBodySize).slice(0, 3)
                          .map(f => `${f.name.split("/").pop()} ${f.decodedBodySize}`),
          description: (document.querySelector('meta[name="description"]') || {}).content || "",
          icon: (document.querySelector('link[rel~="icon"]') || {}).href || "",
          formulaStops: Array.from(document.querySelectorAll("mjx-container, span.math"))
            .filter(e => e.tabIndex >= 0 && !(e.scrollWidth > e.clientWidth + 1)).length};
}"""

_AXE_RUN = """async () => {
  const result = await axe.run(document, {resultTypes: ["violations"]});
  return result.violations.map(v => ({
    id: v.id, impact: v.impact, help: v.help,
    nodes: v.nodes.slice(0, 3).map(n => n.target.join(" ") + ": " + n.failureSummary),
  }));
}"""


# axe cannot measure text on a gradient (it reports it "incomplete", not passed): the scroll
# boxes' shadows hid the contrast of every code block and formula from the audit. Measured
# again with the gradients taken off (each box keeps its own background colour), then put back.
_AXE_CONTRAST_UNDER_SHADOWS = """async () => {
  const style = document.createElement("style");
  style.textContent = ".bd-article * { background-image: none !important; }";
  document.head.appendChild(style);
  try {
    const result = await axe.run(document, {runOnly: ["color-contrast"],
                                            resultTypes: ["violations"]});
    return result.violations.map(v => ({
      id: v.id + " (scroll shadows off)", impact: v.impact, help: v.help,
      nodes: v.nodes.slice(0, 3).map(n => n.target.join(" ") + ": " + n.failureSummary),
    }));
  } finally {
    style.remove();
  }
}"""


def _raw_tex(text: str) -> list[str]:
    """The raw TeX left in a page's text (the text outside code and typeset math).

    >>> _raw_tex(r"a price of 5 $ and a formula $x$ and \\frac{1}{2}")
    ['$x$', '\\\\frac']
    """
    return [m.group(0) for m in RAW_TEX.finditer(text)]


def _bad_alt(image: dict) -> bool:
    """An image's ``alt`` is missing, empty or only its file name (which says nothing).

    >>> _bad_alt({"src": "http://h/_images/ab12.png", "alt": "_images/ab12.png"})
    True
    >>> _bad_alt({"src": "http://h/_images/ab12.png", "alt": "Figure 1 of notebook 07: a plot"})
    False
    """
    alt = (image.get("alt") or "").strip()
    name = urllib.parse.urlsplit(image["src"]).path.rsplit("/", 1)[-1]
    return not alt or name in alt or re.fullmatch(r"[\w./-]+\.(png|jpe?g|gif|svg)", alt) is not None


def _is_page(url: str) -> bool:
    path = urllib.parse.urlsplit(url).path
    return path.endswith((".html", "/"))


def _page_problems(name: str, facts: dict) -> list[str]:
    problems = []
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
    return problems


@pytest.fixture(scope="module")
def crawl(site):
    """Every internal HTML page reachable from the start page, visited at 1400 px: its facts,
    its axe violations and what of it is too wide; and the problems found on the way."""
    base = site
    pages: dict[str, dict] = {}
    queue = deque([base + f"{name}.html" for name in SELECTED] or
                  [base + "index.html", base + "search.html"])
    problems: list[str] = []
    foreign: list[str] = []
    errors: list[str] = []
    axe = axe_source()
    with chromium(*WIDE) as context:
        page = context.new_page()
        # Every page weighed as a first visit: nothing comes from the browser's cache.
        context.new_cdp_session(page).send("Network.setCacheDisabled", {"cacheDisabled": True})
        page.on("request", lambda r: foreign.append(r.url)
                if not r.url.startswith((base, "data:", "blob:", "about:")) else None)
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
            facts["wide"] = page.evaluate(_WIDE_CONTENT)
            facts["weight"] = page.evaluate(_WEIGHT)
            page.add_script_tag(content=axe)
            facts["axe"] = page.evaluate(_AXE_RUN)
            facts["axe"] += page.evaluate(_AXE_CONTRAST_UNDER_SHADOWS)
            pages[url] = facts
            name = url.removeprefix(base)
            problems += _page_problems(name, facts)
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
                elif kind == "text/html" and _is_page(target) and target not in pages \
                        and not SELECTED:
                    queue.append(target)
            _log(f"{name}: {facts['math']} formulas, {len(facts['images'])} images, "
                 f"{len(facts['links'])} links, {len(facts['axe'])} axe violations, "
                 f"{facts['weight']['bytes'] / 1e3:.0f} kB in {facts['weight']['requests']} "
                 "requests")
        shots = screenshot_dir()
        for name in SELECTED[:1] or ("index", NOTEBOOKS[-1]):
            page.goto(f"{base}{name}.html", wait_until="load")
            page.evaluate(_MATHJAX_DONE)
            page.screenshot(path=str(shots / f"book_{name}.png"), full_page=True)
        page.close()
    _log(f"{len(pages)} pages checked; screenshots in {shots}")
    return pages, problems


@pytest.fixture(scope="module")
def narrow(site, crawl):
    """Every page of the crawl at 375 px: what of it is too wide, and the height of its title."""
    pages, _ = crawl
    found = {}
    with chromium(*NARROW) as context:
        page = context.new_page()
        for url in pages:
            page.goto(url, wait_until="load")
            page.evaluate(_MATHJAX_DONE)
            facts = page.evaluate(_WIDE_CONTENT)
            facts["title"] = page.evaluate("""() => {
              const h1 = Array.from(document.querySelectorAll("h1")).find(h => h.checkVisibility());
              return h1 ? h1.getBoundingClientRect().height : 0;
            }""")
            facts["phone"] = page.evaluate(_PHONE_FACTS)
            found[url] = facts
        shots = screenshot_dir()
        for name in ("index", "04_nominal_dgm", "09_explorer"):
            if f"{site}{name}.html" in pages:
                page.goto(f"{site}{name}.html", wait_until="load")
                page.evaluate(_MATHJAX_DONE)
                page.screenshot(path=str(shots / f"book_375_{name}.png"))
    return found


def _notebook(stem: str) -> dict:
    return json.loads((NOTEBOOK_DIR / f"{stem}.ipynb").read_text(encoding="utf-8"))


def _stored_verdicts(stem: str) -> list[str]:
    """The verdicts the notebook's checks printed when it was last run (its stored outputs)."""
    found = []
    for cell in _notebook(stem)["cells"]:
        for out in cell.get("outputs", []):
            text = out.get("text") or out.get("data", {}).get("text/plain", "")
            text = "".join(text) if isinstance(text, list) else text
            found += [line.strip() for line in text.splitlines() if VERDICT.match(line)]
    return found


def _student(pages: dict, site: str) -> bool:
    index = pages.get(site + "index.html")
    if index is None:  # a selection without the start page: the start page says it
        return "student edition" in urllib.request.urlopen(site + "index.html").read().decode()
    return "student edition" in index["text"]


def _whole_site() -> None:
    if SELECTED:
        pytest.skip("COURSE_KIN_BOOK_PAGES selects pages: the checks of the whole site wait")


def test_every_page_typesets_its_math_loads_its_images_and_links_resolve(site, crawl):
    pages, problems = crawl
    assert not problems, "the book has broken pages:\n" + "\n".join(problems)
    _whole_site()
    with chromium(*WIDE) as context:
        # The search (Sphinx's, in JavaScript over searchindex.js) finds a word of the course.
        page = context.new_page()
        page.goto(f"{site}search.html?q=situation", wait_until="load")
        page.wait_for_selector("#search-results li", timeout=MATHJAX_TIMEOUT_MS)
        assert page.locator("#search-results li").count() >= 2
        page.close()

    index = pages[site + "index.html"]
    assert "Acta Technica Napocensis" in index["text"] and "Detesan" in index["text"]
    listed = [u.removeprefix(site).removesuffix(".html") for u in index["links"]
              if u.startswith(site) and u.removeprefix(site).removesuffix(".html") in NOTEBOOKS]
    assert list(dict.fromkeys(listed)) == NOTEBOOKS, "the start page lists every notebook in order"

    student = _student(pages, site)
    order = ["index", *NOTEBOOKS, "references"]
    for before, stem, after in zip(order[:-2], order[1:-1], order[2:], strict=True):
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


def test_no_page_shows_a_verdict_for_an_unanswered_exercise(site, crawl):
    """The stored outputs of the checks are those of the reference solutions: shown under the
    student's stub (``answer = None``) they would say "Correct" to an empty answer."""
    pages, _ = crawl
    student = _student(pages, site)
    shown = {u.removeprefix(site): VERDICT.findall(f["shown"]) for u, f in pages.items()}
    shown = {name: found for name, found in shown.items() if found}
    assert not shown, f"verdicts shown on the pages: {shown}"
    for stem in [s for s in NOTEBOOKS if f"{site}{s}.html" in pages]:
        folded = [line.strip() for d in pages[f"{site}{stem}.html"]["folded"]
                  for line in d["text"].splitlines() if VERDICT.match(line)]
        # Beside the folded reference solution, the verdict it earned; none without solutions.
        assert folded == ([] if student else _stored_verdicts(stem)), stem


def test_every_page_passes_the_accessibility_audit(site, crawl):
    pages, _ = crawl
    violations = {u.removeprefix(site): f["axe"] for u, f in pages.items() if f["axe"]}
    assert not violations, "axe violations:\n" + json.dumps(violations, indent=1)
    no_alt = {u.removeprefix(site): [(i["src"].rsplit("/", 1)[-1], i["alt"]) for i in f["images"]
                                     if _bad_alt(i)] for u, f in pages.items()}
    assert not any(no_alt.values()), f"images without a text alternative: {no_alt}"


@pytest.mark.parametrize("width", ["1400 px", "375 px"])
def test_wide_content_scrolls_with_a_cue_and_the_page_fits_the_screen(site, crawl, narrow, width):
    found = ({u: f["wide"] for u, f in crawl[0].items()} if width == "1400 px" else narrow)
    problems = []
    for url, wide in found.items():
        name = url.removeprefix(site)
        if wide["pageWidth"] > wide["screen"]:
            problems.append(f"{name}: the page is {wide['pageWidth']} px wide on a "
                            f"{wide['screen']} px screen")
        problems += [f"{name}: {p}" for p in wide["cut"][:3] + wide["uncued"][:3]]
    assert not problems, f"at {width}:\n" + "\n".join(problems)


def test_the_title_leaves_room_on_a_phone(site, narrow):
    tall = {u.removeprefix(site): round(f["title"]) for u, f in narrow.items()
            if f["title"] > NARROW[1] / 3}
    assert not tall, f"titles taller than a third of a {NARROW[1]} px screen: {tall}"


def _title(stem: str) -> str:
    cell = next(c for c in _notebook(stem)["cells"] if c["cell_type"] == "markdown")
    return "".join(cell["source"]).splitlines()[0].lstrip("# ").strip()


@pytest.mark.parametrize("size", [(1280, 900), NARROW], ids=["1280 px", "375 px"])
def test_the_menu_and_the_contents_open_by_a_click_and_navigate(site, size):
    """The menu button shows the list of notebooks (or, on a wide screen where it is shown from
    the start, hides it and shows it again); a notebook's link in it opens that notebook. The
    page-contents button (where the contents are not shown from the start) shows the page's
    sections; a link in them goes to its section."""
    start, target = "04_nominal_dgm", "10_calibration"
    with chromium(*size) as context:
        page = context.new_page()
        page.goto(f"{site}{start}.html", wait_until="load")
        menu = page.locator(".primary-toggle").filter(visible=True)
        assert menu.count() == 1, "one visible menu button"
        # The entry of the menu: the notebook's title, exactly (prev/next links say "next ...").
        entry = page.get_by_role("link", name=_title(target), exact=True)
        if entry.is_visible():  # wide screen: the menu is open; the button closes it first
            menu.click()
            entry.wait_for(state="hidden", timeout=5_000)
        menu.click()
        entry.wait_for(state="visible", timeout=5_000)
        entry.click()
        page.wait_for_url(f"{site}{target}.html", timeout=10_000)
        assert page.locator("h1").filter(visible=True).first.inner_text().startswith("10 ·")

        page.goto(f"{site}{start}.html", wait_until="load")
        section = page.get_by_role("link", name="Exercises", exact=True)
        if not section.is_visible():
            contents = page.locator(".secondary-toggle").filter(visible=True)
            assert contents.count() == 1, "one visible page-contents button"
            contents.click()
            section.wait_for(state="visible", timeout=5_000)
        section.click()
        page.wait_for_url(f"{site}{start}.html#exercises", timeout=10_000)
        # The drawer (a dialog on a narrow screen) closed behind the link it followed.
        page.wait_for_function("() => !document.querySelector('dialog[open]')", timeout=5_000)
        heading = page.locator("#exercises h2, h2#exercises, section#exercises > h2").first
        assert heading.is_visible()


def test_search_snippets_are_clean_and_each_page_has_one_search_box(site, crawl):
    pages, _ = crawl
    with chromium(*WIDE) as context:
        page = context.new_page()
        for word in ("tolerance", "situation", "matrix", "calibration"):
            page.goto(f"{site}search.html?q={word}", wait_until="load")
            page.wait_for_function(
                "() => /finished|did not match/.test((Search.status || {}).innerText || '')",
                timeout=MATHJAX_TIMEOUT_MS)
            snippets = page.locator("#search-results p.context").all_inner_texts()
            assert len(snippets) >= 2, word
            # Raw TeX (a backslash command, not "\\n" in a line of code) or a button's label.
            dirty = [s for s in snippets if _raw_tex(s) or re.search(r"\\[A-Za-z]{2,}", s)
                     or SWITCHER_LABELS.search(s)]
            assert not dirty, f"{word}: snippets with raw TeX or button labels: {dirty[:3]}"
        page.close()
    counted = {}
    for size in (WIDE, NARROW):
        with chromium(*size) as context:
            page = context.new_page()
            for url in pages:
                if url.endswith("search.html"):
                    continue  # the search page has its own search box
                page.goto(url, wait_until="load")
                counted[f"{url.removeprefix(site)} at {size[0]} px"] = page.evaluate("""() =>
                  Array.from(document.querySelectorAll("input, button, a")).filter(e =>
                    e.checkVisibility({checkOpacity: true, checkVisibilityCSS: true})
                    && e.getBoundingClientRect().width > 0
                    && (e.type === "search" || e.name === "q"
                        || /search/i.test((e.getAttribute("aria-label") || "") + e.title)
                        || /^\\s*search\\b/i.test(e.innerText))).length""")
    assert set(counted.values()) == {1}, {k: v for k, v in counted.items() if v != 1}


def _launch_config(student: bool) -> dict | None:
    """What the book was built with (the variables make book reads); None: no repository.
    In a student edition the launch buttons open the student edition (``COURSE_KIN_STUDENT_...``);
    ``launch`` is None when none of those is set (then there must be no launch button)."""
    env = {name: os.environ.get(f"COURSE_KIN_{name.upper()}", "").strip().rstrip("/")
           for name in ("repository", "branch", "binderhub", "jupyterhub", "student_repository",
                        "student_branch", "student_path")}
    if not env["repository"]:
        return None
    config = {"repository": env["repository"], "branch": env["branch"] or "main",
              "path": "notebooks",
              "binder": os.environ.get("COURSE_KIN_BINDERHUB", "https://mybinder.org").rstrip("/"),
              "hub": env["jupyterhub"], "launch": True}
    if student:
        own = [env["student_repository"], env["student_branch"], env["student_path"]]
        config["launch"] = any(own)
        config["repository"] = env["student_repository"] or config["repository"]
        config["branch"] = env["student_branch"] or config["branch"]
        config["path"] = env["student_path"].strip("/") or "notebooks"
    return config


def _is_launch(link: str) -> bool:
    return "/v2/gh/" in link or "/v2/gl/" in link or "git-pull" in link


def _one_link(links: list[str], prefix: str, name: str) -> urllib.parse.SplitResult:
    found = [link for link in links if link.startswith(prefix)]
    assert len(found) == 1, f"{name}: one link to {prefix}, found {found}"
    return urllib.parse.urlsplit(found[0])


def test_launch_buttons_and_repository_links(site, crawl):
    pages, _ = crawl
    config = _launch_config(_student(pages, site))
    external = {u.removeprefix(site): [link for link in f["links"] if not link.startswith(site)]
                for u, f in pages.items()}
    if config is None:  # no repository given: no launch button, no link to a guessed repository
        assert not any(_is_launch(link) for links in external.values() for link in links)
        return
    owner, repo = urllib.parse.urlsplit(config["repository"]).path.strip("/").split("/")[:2]
    assert (ROOT / "environment.yml").is_file(), "Binder builds from environment.yml"
    for name, links in external.items():
        assert config["repository"] in links, f"{name}: no link to the repository"
        assert any(link.startswith(config["repository"] + "/issues") for link in links), \
            f"{name}: no link to the issues"
        stem = name.removesuffix(".html")
        if stem not in NOTEBOOKS or not config["launch"]:
            assert not any(_is_launch(link) for link in links), f"{name}: a launch button"
            continue
        if config["binder"]:  # mybinder.org/v2/gh/OWNER/REPO/BRANCH?urlpath=lab/tree/notebooks/..
            binder = _one_link(links, config["binder"] + "/v2/", name)
            assert binder.path == f"/v2/gh/{owner}/{repo}/{config['branch']}", binder.geturl()
            assert urllib.parse.parse_qs(binder.query) == \
                {"urlpath": [f"lab/tree/{config['path']}/{stem}.ipynb"]}, binder.geturl()
        if config["hub"]:  # nbgitpuller clones REPO into the home folder, then opens the notebook
            hub = _one_link(links, config["hub"] + "/", name)
            assert hub.path.endswith("/hub/user-redirect/git-pull"), hub.geturl()
            assert urllib.parse.parse_qs(hub.query) == {
                "repo": [config["repository"]], "branch": [config["branch"]],
                "urlpath": [f"lab/tree/{repo}/{config['path']}/{stem}.ipynb"]}, hub.geturl()
        expected = bool(config["binder"]) + bool(config["hub"])
        assert sum(_is_launch(link) for link in links) == expected, f"{name}: launch buttons"


def _first_words(markdown: str, count: int = 5) -> list[str]:
    """The first words of the first paragraph after a notebook's title, as plain words.

    >>> _first_words("# 04 · Title\\n\\nThe *direct* model $q_1$ (DGM) answers")
    ['The', 'direct', 'model', '(DGM)', 'answers']
    """
    lines = markdown.split("\n\n", 1)[1] if markdown.lstrip().startswith("#") else markdown
    text = re.sub(r"\$[^$]*\$", " ", lines.strip().split("\n\n")[0])
    return re.sub(r"[*_`]", "", text).split()[:count]


def _quotes(text: str) -> str:
    """Typographic quotes as plain ones (Sphinx writes "x" as “x”)."""
    return re.sub(r"[“”]", '"', re.sub(r"[‘’]", "'", text))


def test_every_page_is_light_and_has_a_description_and_an_icon(site, crawl):
    """Each page with all it loads at most 1 MB uncompressed, MathJax aside (the icon script
    of 1.56 MB is gone); a meta description, the first words of the notebook's first
    paragraph, in plain text; a favicon that loads."""
    pages, _ = crawl
    heavy, described, icons = {}, {}, {}
    for url, facts in pages.items():
        name, weight = url.removeprefix(site), facts["weight"]
        if weight["bytes"] > MAX_PAGE_BYTES:
            heavy[name] = f"{weight['bytes']} bytes in {weight['requests']}: {weight['largest']}"
        icon = weight["icon"]
        if not icon or _fetch(icon)[0] != 200:
            icons[name] = icon or "none"
        stem = name.removesuffix(".html")
        text = weight["description"]
        if stem in NOTEBOOKS:
            cell = next(c for c in _notebook(stem)["cells"] if c["cell_type"] == "markdown")
            first = _first_words("".join(cell["source"]))
            if _quotes(text).split()[:len(first)] != [_quotes(w) for w in first] \
                    or _raw_tex(text) or "\\" in text:
                described[name] = (text[:80], first)
        elif stem == "index" and len(text) < 50:
            described[name] = text
    assert not heavy, f"pages over {MAX_PAGE_BYTES} bytes: {heavy}"
    assert not described, f"meta descriptions missing or not the first paragraph: {described}"
    assert not icons, f"no favicon: {icons}"
    stops = {u.removeprefix(site): f["weight"]["formulaStops"] for u, f in pages.items()
             if f["weight"]["formulaStops"]}
    assert not stops, f"formulas that are Tab stops without scrolling: {stops}"


_FOCUSED = """() => {
  const el = document.activeElement;
  if (!el || el === document.body || el === document.documentElement) { return null; }
  const style = getComputedStyle(el);
  const page = getComputedStyle(document.body).backgroundColor;
  const formula = el.closest("mjx-container, span.math");
  return {
    name: el.tagName.toLowerCase() + (el.id ? "#" + el.id : "") + " '" +
          (el.innerText || el.getAttribute("aria-label") || el.title || "").trim().slice(0, 30)
          + "'",
    key: el.outerHTML.slice(0, 300),
    formula: !!formula,
    scrolls: !!formula && el === formula && el.scrollWidth > el.clientWidth + 1
             && (el.matches("mjx-container") || el.matches("span.math.course-wide")),
    box: formula ? formula.outerHTML.slice(0, 120) : "",
    outline: [style.outlineStyle, parseFloat(style.outlineWidth), style.outlineColor],
    shadow: style.boxShadow,
    page,
  };
}"""


def _rgb(css: str) -> tuple[float, float, float]:
    """An rgb()/rgba() colour as three 0-255 numbers."""
    return tuple(float(x) for x in re.findall(r"[\d.]+", css)[:3])


def _contrast(a: str, b: str) -> float:
    """WCAG contrast ratio of two CSS colours (rgb/rgba), from their relative luminances.

    >>> round(_contrast("rgb(0, 0, 0)", "rgb(255, 255, 255)"), 1)
    21.0
    >>> _contrast("rgb(11, 87, 208)", "rgb(255, 255, 255)") > 3
    True
    """
    def luminance(rgb):
        c = [v / 255 for v in rgb]
        c = [v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4 for v in c]
        return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]

    la, lb = sorted((luminance(_rgb(a)), luminance(_rgb(b))), reverse=True)
    return (la + 0.05) / (lb + 0.05)


@pytest.mark.parametrize("theme", ["light", "dark"])
def test_the_keyboard_tabs_through_a_page_past_no_formula_with_a_visible_ring(site, theme):
    """Tab from the top of a page until the focus comes back round: no formula is a stop
    unless it is a box that scrolls (one stop per box), and every stop shows a focus ring of
    2 px or more in a colour of at least 3:1 against the page, in the light and dark themes."""
    name = SELECTED[0] if SELECTED else "04_nominal_dgm"
    with chromium(1280, 900) as context:
        page = context.new_page()
        page.add_init_script(f"localStorage.setItem('theme', '{theme}');"
                             f"localStorage.setItem('mode', '{theme}');")
        page.goto(f"{site}{name}.html", wait_until="load")
        page.evaluate(_MATHJAX_DONE)
        page.wait_for_timeout(200)  # course.js marks the wide boxes after MathJax
        assert page.evaluate("document.documentElement.dataset.theme") == theme
        stops, seen = [], set()
        for _ in range(MAX_TAB_STOPS):
            page.keyboard.press("Tab")
            focused = page.evaluate(_FOCUSED)
            if focused is None or focused["key"] in seen:
                break
            seen.add(focused["key"])
            stops.append(focused)
        page.screenshot(path=str(screenshot_dir() / f"book_tab_{name}_{theme}.png"))
    assert len(stops) > 10, f"only {len(stops)} Tab stops on {name}"
    formulas = [f for f in stops if f["formula"]]
    still = [f["name"] for f in formulas if not f["scrolls"]]
    assert not still, f"formulas that are Tab stops without scrolling: {still[:5]}"
    boxes = [f["box"] for f in formulas]
    assert len(boxes) == len(set(boxes)), "a formula box is more than one Tab stop"
    ringless = [f["name"] for f in stops
                if not ((f["outline"][0] != "none" and f["outline"][1] >= 2
                         and _contrast(f["outline"][2], f["page"]) >= 3)
                        or f["shadow"] != "none")]
    assert not ringless, f"{theme}: Tab stops without a visible focus ring: {ringless}"


# At 375 px: words of table cells split across lines, pictures shown smaller than their size,
# solution toggles that a fixed element (Back to top, a header) covers.
_PHONE_FACTS = """async () => {
  const split = [];
  for (const cell of document.querySelectorAll(".bd-article td, .bd-article th")) {
    if (!cell.checkVisibility()) { continue; }
    const walker = document.createTreeWalker(cell, NodeFilter.SHOW_TEXT);
    for (let node = walker.nextNode(); node; node = walker.nextNode()) {
      if (node.parentElement.closest("mjx-container, .visually-hidden")) { continue; }
      // A word, between spaces, hyphens or slashes (a line may break after "course-").
      for (const m of node.textContent.matchAll(/[^\\s\\-\u2010/]+/g)) {
        const range = document.createRange();
        range.setStart(node, m.index);
        range.setEnd(node, m.index + m[0].length);
        const tops = new Set(Array.from(range.getClientRects()).map(r => Math.round(r.top)));
        if (tops.size > 1) { split.push(m[0]); }
      }
    }
  }
  const small = Array.from(document.querySelectorAll(".bd-article img"))
    .filter(img => img.checkVisibility() && img.naturalWidth > 0
            && img.getBoundingClientRect().width < 0.95 * Math.min(img.naturalWidth, 1000))
    .map(img => `${img.alt.slice(0, 50)}: ${Math.round(img.getBoundingClientRect().width)} `
                + `of ${img.naturalWidth} px`);
  const covered = [];
  const top = document.getElementById("pst-back-to-top");
  for (const summary of document.querySelectorAll(".bd-article details > summary")) {
    if (!summary.checkVisibility()) { continue; }
    // The toggle's words at several heights of the screen, down to its bottom edge.
    for (const at of [0.5, 0.75, 0.85, 0.9, 0.95]) {
      const y0 = summary.getBoundingClientRect().top + scrollY;
      window.scrollTo(0, y0 - at * innerHeight + 40);
      await new Promise(r => setTimeout(r, 50));
      window.scrollTo(0, y0 - at * innerHeight);  // scrolling up is what shows "Back to top"
      await new Promise(r => setTimeout(r, 150));
      if (top) { top.style.display = "block"; }  // and in any case as if it were shown
      const words = document.createTreeWalker(summary, NodeFilter.SHOW_TEXT);
      for (let node = words.nextNode(); node; node = words.nextNode()) {
        const text = document.createRange();
        text.selectNodeContents(node);
        for (const r of Array.from(text.getClientRects()).filter(r => r.width > 0)) {
          const y = r.top + r.height / 2;
          for (const x of [r.left + 2, r.right - 2, (r.left + r.right) / 2]) {
            const hit = document.elementFromPoint(x, y);
            if (y > 0 && y < innerHeight && hit && !summary.contains(hit)) {
              covered.push(`'${summary.innerText.trim().slice(0, 30)}' (at ${at}) under ` +
                           `${hit.tagName.toLowerCase()}#${hit.id}.` +
                           String(hit.className).slice(0, 30));
            }
          }
        }
      }
      if (top) { top.style.display = ""; }
    }
  }
  return {split, small, covered};
}"""


def test_on_a_phone_cells_keep_their_words_pictures_their_size_and_toggles_stay_clear(site, narrow):
    problems = []
    for url, facts in narrow.items():
        name = url.removeprefix(site)
        phone = facts["phone"]
        problems += [f"{name}: a word split in a table cell: '{w}'" for w in phone["split"][:3]]
        problems += [f"{name}: a picture shrunk: {p}" for p in phone["small"][:3]]
        problems += [f"{name}: a solution toggle covered: {c}" for c in phone["covered"][:3]]
    assert not problems, "at 375 px:\n" + "\n".join(problems)


def test_a_page_prints_within_the_page(site):
    """Printed (A4, 15 mm margins: 180 mm, 680 px at 96 dpi), no element of the page is wider
    than the paper and nothing is left to scroll; no box prints a shadow; the PDF is made."""
    name = SELECTED[0] if SELECTED else "04_nominal_dgm"
    with chromium(680, 1000) as context:
        page = context.new_page()
        page.goto(f"{site}{name}.html", wait_until="load")
        page.evaluate(_MATHJAX_DONE)
        page.emulate_media(media="print")
        page.wait_for_timeout(200)
        found = page.evaluate("""() => {
          const width = document.documentElement.clientWidth, wide = [], shadows = [];
          for (const el of document.querySelectorAll("body *")) {
            if (!el.checkVisibility() || el.closest("mjx-assistive-mml, .visually-hidden")) {
              continue;
            }
            const r = el.getBoundingClientRect(), style = getComputedStyle(el);
            if (r.width === 0) { continue; }
            const what = el.tagName.toLowerCase() + "." + String(el.className).slice(0, 40);
            if (r.right > width + 1) { wide.push(`${what} ends at ${Math.round(r.right)} px`); }
            else if (style.overflowX !== "visible" && el.scrollWidth > el.clientWidth + 1) {
              wide.push(`${what} hides ${el.scrollWidth - el.clientWidth} px`);
            }
            if (el.closest(".bd-article") && (/gradient/.test(style.backgroundImage)
                                              || style.boxShadow !== "none")) {
              shadows.push(what);
            }
          }
          return {width, wide, shadows};
        }""")
        pdf = page.pdf(format="A4", margin={side: "15mm" for side in
                                            ("top", "bottom", "left", "right")})
    assert found["width"] == 680
    assert not found["wide"], f"{name} printed: wider than the page: {found['wide'][:5]}"
    assert not found["shadows"], f"{name} printed: shadows: {found['shadows'][:5]}"
    assert pdf.startswith(b"%PDF") and len(pdf) > 10_000


def test_sections_are_headings_notebooks_linked_code_copyable_works_cited(site, crawl):
    """No section is bold text instead of a heading; "notebook NN" in the text is a link (not
    to the page itself); every block of code has a copy button; the bibliography page lists the
    paper and the works the notebooks cite, and the pages link to it; with a repository, each
    page has an "edit" link to its own source."""
    pages, _ = crawl
    problems = []
    for url, facts in pages.items():
        name = url.removeprefix(site)
        stem = name.removesuffix(".html")
        problems += [f"{name}: bold text as a heading: {b!r}" for b in facts["boldLines"][:3]]
        own = stem.split("_")[0]
        problems += [f"{name}: not a link: {u!r}" for u in facts["unlinked"]
                     if not u.endswith(own)][:3]
        if facts["copyButtons"] != facts["code"]:
            problems.append(f"{name}: {facts['copyButtons']} copy buttons, {facts['code']} code")
        config = _launch_config(_student(pages, site))
        if config and not _student(pages, site) and stem in [*NOTEBOOKS, "index"]:
            source = f"notebooks/{stem}.ipynb" if stem in NOTEBOOKS else f"book/{stem}.md"
            edit = f"{config['repository']}/edit/{config['branch']}/{source}"
            if facts["editLinks"] != [edit]:
                problems.append(f"{name}: edit links {facts['editLinks']}, not [{edit}]")
    assert not problems, "\n".join(problems)
    _whole_site()
    references = pages.get(f"{site}references.html")
    assert references, "no bibliography page (references.html) in the site"
    for author in ("Detesan", "Mooring", "Craig", "Spong", "Corke", "Lynch", "Hayati",
                   "Denavit"):
        assert author in references["text"], f"the bibliography lacks {author}"
    citing = [u for u, f in pages.items()
              if any(link.startswith(f"{site}references.html#") for link in f["links"])]
    assert len(citing) >= len(NOTEBOOKS) // 2, f"pages citing the bibliography: {citing}"
