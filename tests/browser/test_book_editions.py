"""The launch buttons of both editions of the website, built here (``book/build.py``).

The full edition's Binder and JupyterHub buttons open the repository's notebooks, reference
solutions included. The student edition's must never do that: they open the student edition
where its own settings (``--student-repository``, ``--student-branch``, ``--student-path``) say
it is published, and with none of them there is no launch button at all. Each edition is built
into a temporary folder and every link of every page is read from its HTML; the expected URLs
are written here from the formats Binder (``/v2/gh/OWNER/REPO/BRANCH?urlpath=...``) and
nbgitpuller (``/hub/user-redirect/git-pull?repo=...&branch=...&urlpath=...``) document.

Needs the website's venv (``.venv-book``, made by ``make book``); run by ``tests/browser/run.sh``.
"""

import json
import os
import re
import subprocess
import urllib.parse
from html.parser import HTMLParser
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BOOK_PYTHON = ROOT / ".venv-book" / "bin" / "python"
if not BOOK_PYTHON.is_file():
    pytest.skip("needs .venv-book (make book)", allow_module_level=True)

NOTEBOOKS = sorted(p.stem for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
REPOSITORY, HUB, BINDER = ("https://github.com/example/course_kin", "https://hub.example.org",
                           "https://mybinder.org")
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
SETTINGS = ("REPOSITORY", "BRANCH", "BINDERHUB", "JUPYTERHUB", "STUDENT_REPOSITORY",
            "STUDENT_BRANCH", "STUDENT_PATH")


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []

    def handle_starttag(self, tag, attrs) -> None:
        self.links += [value for key, value in attrs if key == "href" and value]


def _build(tmp: Path, *options: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("COURSE_KIN_", "GITHUB_"))}  # only what the options say
    return subprocess.run([str(BOOK_PYTHON), str(ROOT / "book" / "build.py"), "--out",
                           str(tmp / "site"), "--src", str(tmp / "src"), "--repository",
                           REPOSITORY, "--jupyterhub", HUB, *options],
                          env=env, capture_output=True, text=True, cwd=ROOT)


def _site_links(site: Path) -> dict[str, list[str]]:
    found = {}
    for page in sorted(site.glob("*.html")):
        parser = _Links()
        parser.feed(page.read_text(encoding="utf-8"))
        found[page.stem] = parser.links
    return found


def _is_launch(link: str) -> bool:
    return any(part in link for part in ("/v2/gh/", "/v2/gl/", "/v2/git/", "git-pull",
                                         "colab.research", "deepnote", "jupyterlite"))


def _expected(stem: str, repository: str, branch: str, path: str) -> set[str]:
    owner, repo = urllib.parse.urlsplit(repository).path.strip("/").split("/")
    binder = f"{BINDER}/v2/gh/{owner}/{repo}/{branch}?urlpath=lab/tree/{path}/{stem}.ipynb"
    pull = urllib.parse.urlencode({"repo": repository, "urlpath":
                                   f"lab/tree/{repo}/{path}/{stem}.ipynb", "branch": branch})
    return {binder, f"{HUB}/hub/user-redirect/git-pull?{pull}"}


def _launch_urls(links: dict[str, list[str]]) -> dict[str, set[str]]:
    return {page: {urllib.parse.unquote(x) for x in found if _is_launch(x)}
            for page, found in links.items() if not page.startswith("_")}


def _canonical(urls: set[str]) -> set[str]:
    return {urllib.parse.unquote(u) for u in urls}


@pytest.fixture(scope="module")
def editions(tmp_path_factory):
    """Three builds: full; student with no student setting; student with branch and folder."""
    built = {}
    for name, options in (("full", ()), ("student", ("--student",)),
                          ("student-branch", ("--student", "--student-branch", "student",
                                              "--student-path", "student"))):
        tmp = tmp_path_factory.mktemp(name)
        done = _build(tmp, *options)
        assert done.returncode == 0, f"{name}: {done.stderr[-2000:]}"
        built[name] = _site_links(tmp / "site")
        built[name]["_site"] = tmp / "site"  # type: ignore[assignment]
    return built


def test_the_full_edition_launches_the_repository_notebooks(editions):
    launches = _launch_urls(editions["full"])
    for stem in NOTEBOOKS:
        assert launches[stem] == _canonical(_expected(stem, REPOSITORY, "main", "notebooks")), stem
    assert not any(v for k, v in launches.items() if k not in NOTEBOOKS)


def test_the_student_edition_without_its_settings_has_no_launch_button(editions):
    launches = _launch_urls(editions["student"])
    assert not any(launches.values()), {k: v for k, v in launches.items() if v}
    links = editions["student"]
    # The repository and issue links stay; no "Suggest edit" (it opens a notebook with solutions).
    assert all(REPOSITORY in links[stem] for stem in NOTEBOOKS)
    assert not [x for page, found in links.items() if not page.startswith("_") for x in found
                if "/edit/" in x]


def test_the_student_edition_launches_the_student_edition(editions):
    launches = _launch_urls(editions["student-branch"])
    for stem in NOTEBOOKS:
        assert launches[stem] == _canonical(_expected(stem, REPOSITORY, "student", "student")), \
            stem
    everything = {x for urls in launches.values() for x in urls}
    assert not [x for x in everything if "/notebooks/" in x or "/main?" in x or "=main" in x]


def test_student_settings_that_name_the_full_edition_are_refused(tmp_path):
    done = _build(tmp_path, "--student", "--student-branch", "main")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "hold the solutions" in done.stderr, done.stderr
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "site").exists()


_PICTURE_REF = re.compile(r"!\[[^\]]*\]\((?!attachment:|data:|https?:)([^)\s]+)|"
                          r"<img[^>]*src=[\"'](?!data:|https?:)([^\"']+)|"
                          r"\{figure\}\s+(?!https?:)(\S+)")


@pytest.mark.parametrize("edition", ["full", "student"])
def test_downloaded_notebooks_are_complete_and_plain(editions, edition):
    """The notebook each page offers for download shows every picture from inside itself (no
    file beside it that the download would miss: the widget's picture is an output of its
    cell), has no Sphinx citation role in its text, and its "notebook NN" links name notebooks
    that are downloaded beside it."""
    site = editions[edition]["_site"]
    widget_pictures = 0
    for stem in NOTEBOOKS:
        nb = json.loads((site / "_sources" / f"{stem}.ipynb").read_text(encoding="utf-8"))
        for cell in nb["cells"]:
            text = "".join(cell["source"])
            if cell["cell_type"] == "markdown":
                refs = [r for m in _PICTURE_REF.finditer(text) for r in m.groups() if r]
                assert not refs, f"{stem}: pictures outside the notebook: {refs}"
                assert "{cite" not in text, f"{stem}: a citation role in the text"
                for target in re.findall(r"\]\((\d\d_[\w]+\.ipynb)\)", text):
                    assert (site / "_sources" / target).is_file(), f"{stem}: {target}"
            outputs = cell.get("outputs", [])
            assert not any(WIDGET_MIME in o.get("data", {}) for o in outputs)
            widget_pictures += any("widget" in "".join(o.get("data", {}).get("text/plain", ""))
                                   and "image/png" in o.get("data", {}) for o in outputs)
    stored = sum(WIDGET_MIME in o.get("data", {}) for stem in NOTEBOOKS
                 for c in _stored(stem)["cells"] for o in c.get("outputs", []))
    assert widget_pictures == stored > 0


def _stored(stem: str) -> dict:
    return json.loads((ROOT / "notebooks" / f"{stem}.ipynb").read_text(encoding="utf-8"))
