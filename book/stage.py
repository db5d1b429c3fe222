"""A notebook as the course website shows it (``book/build.py`` stages copies; nothing is run).

``stage_notebook`` returns a changed copy of a stored notebook:

- nbval's ``# NBVAL_...`` marker lines are dropped (they are for the tests, not for readers);
- the cells tagged ``solution`` are folded behind a "reference solution" toggle, or left out
  with ``student=True``;
- an exercise's check (a code cell with metadata ``course_kin``) loses its stored outputs: they
  are the verdict the check gave the *reference solution* when the notebook was run, and shown
  under the student's stub (``answer = None``) they would say "Correct" to an empty answer. The
  verdict goes inside the folded solution before it, introduced as such; in the student edition
  (no solutions) it is left out;
- every image output gets a text alternative (myst-nb's cell metadata ``mystnb.image.alt``),
  unless the cell already has one: "Figure N of notebook NN: " and the plot's titles as the
  cell's code sets them (``set_title("...")``, ``suptitle("...")``, ``title="..."``), or else
  the heading of the section it is in;
  or the text ``book/alt_texts.json`` gives the cell (by notebook and cell id), for figures whose
  titles do not say what they show;
- "notebook NN" (and "notebooks NN and MM") in the text links to that notebook's page (a link
  to ``NN_name.ipynb``, which also works in the downloaded notebook, beside the others);
- the works the text names (the paper by its title, "Mooring, Roth and Driels", "Craig"...) are
  cited at their first mention in a notebook (``{cite:p}``, sphinxcontrib-bibtex), which links
  to the bibliography page (``book/references.bib``); ``cite=False`` leaves the text as it is,
  for the copy of the notebook that the page offers for download (a notebook shows no role);
- a live widget (an ``application/vnd.jupyter.widget-view+json`` output, which needs a kernel) is
  replaced by its picture ``book/widgets/<notebook stem>.png`` when there is one, as an image
  output of the cell (so that the page's downloadable notebook holds it), and a line saying how
  to run it live (with the page's launch buttons when the site has them); the stored widget
  state is dropped (it would pull widget scripts from a CDN and still could not draw without a
  kernel).
"""

import base64

import json
import re
from pathlib import Path

WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
SOLUTION_TAG = "solution"
CHECK_KEY = "course_kin"  # the cell metadata of an exercise's check (its exercise id)
IMAGE_MIMES = ("image/png", "image/jpeg", "image/gif", "image/svg+xml")
VERDICT_LABEL = "*With this solution, the check below prints:*"
_TITLE_CALL = re.compile(r"""\b(?:(?:set_title|suptitle|title)\(\s*|title\s*=\s*)(["'])(.+?)\1""")


def _live_line(name: str, picture: bool, launch: bool) -> str:
    what = "Above is a picture of it as it looks in JupyterLab: the" if picture else "The"
    live = ("open this page live with a launch button above (Binder, JupyterHub), or run the "
            "course" if launch else "run the course")
    return (f"*{what} widget is live only in a running notebook. To use it, {live} "
            f"(`make lab`, see the start page) and open `{name}`, or download this page's "
            f"notebook with the download button above.*")


def widget_note(notebook: Path, pictures: Path, index: int, launch: bool = False) -> dict:
    """The markdown cell that follows a live widget's picture on the static page."""
    picture = (pictures / f"{notebook.stem}.png").exists()
    return {"cell_type": "markdown", "id": f"course-kin-widget-{index}", "metadata": {},
            "source": _live_line(notebook.name, picture, launch)}


def widget_picture(notebook: Path, pictures: Path) -> dict | None:
    """The widget's picture as an image output (inside the notebook), or None without one."""
    picture = pictures / f"{notebook.stem}.png"
    if not picture.exists():
        return None
    data = base64.b64encode(picture.read_bytes()).decode("ascii")
    return {"output_type": "display_data", "metadata": {},
            "data": {"image/png": data,
                     "text/plain": f"<the widget of {notebook.name}, as it looks in JupyterLab>"}}


_NOT_PROSE = re.compile(r"(`[^`\n]*`|\$\$.*?\$\$|\$[^$\n]*\$|\[[^\]\n]*\]\([^)\n]*\)|<[^>\n]*>)",
                        re.DOTALL)
# "Notebook **09 · The error explorer**": the bold title is the link's text.
_NOTEBOOK_TITLE = re.compile(r"\b([Nn]otebook)(\s+)\*\*(\d\d)([^*]*)\*\*")
_NOTEBOOK_REF = re.compile(r"\b([Nn]otebooks?)(\s+)(\d\d(?:(?:\s*(?:,|and|or|to|-|–)\s*)\d\d)*)\b")


# The works the notebooks name, as their text names them, and their keys in references.bib.
CITATIONS = (
    (r"\s+".join("Geometric model of FANUC LR Mate 100iB considering the dimensional and "
                 "generalized coordinates errors".split()) + r"[”\"]?\*?", "detesan2019"),
    (r"Mooring,\s+Roth\s+and\s+Driels", "mooring1991"),
    (r"\bLynch\s+(?:and|&)\s+Park\b", "lynch2017"),
    (r"\bCraig\b", "craig2005"),
    (r"\bSpong\b", "spong2006"),
    (r"\bCorke\b", "corke2023"),
    (r"\bHayati\b", "hayati1983"),
    (r"\bDenavit-Hartenberg\b", "denavit1955"),
)


def cite_works(markdown: str, cited: set[str]) -> str:
    """``markdown`` with a citation after the first mention of each work not yet in ``cited``
    (which it updates); not in headings, code, math or links.

    >>> cited = set()
    >>> cite_works("As Mooring, Roth and\\nDriels do (Craig, Spong).\\n## Craig", cited)
    'As Mooring, Roth and\\nDriels {cite:p}`mooring1991` do (Craig {cite:p}`craig2005`, Spong {cite:p}`spong2006`).\\n## Craig'
    >>> cite_works("Craig again", cited)
    'Craig again'
    """
    blocks = re.split(r"(^#.*$)", markdown, flags=re.MULTILINE)  # headings stay as they are
    for i in range(0, len(blocks), 2):
        parts = _NOT_PROSE.split(blocks[i])
        for pattern, key in CITATIONS:
            for j in range(0, len(parts), 2):
                found = None if key in cited else re.search(pattern, parts[j])
                if found:
                    parts[j] = (parts[j][:found.end()] + f" {{cite:p}}`{key}`"
                                + parts[j][found.end():])
                    cited.add(key)
        blocks[i] = "".join(parts)
    return "".join(blocks)


def link_notebooks(markdown: str, pages: dict[str, str], here: str) -> str:
    """ "notebook NN" in ``markdown`` as links to ``pages[NN]`` (a file name); not in code, math,
    links, HTML or headings, and not to the page ``here`` itself.

    >>> pages = {"03": "03_robot.ipynb", "04": "04_dgm.ipynb"}
    >>> link_notebooks("as in notebook 03, `notebook 04` and notebooks 03 and 04", pages, "04")
    'as in [notebook 03](03_robot.ipynb), `notebook 04` and notebooks [03](03_robot.ipynb) and 04'
    >>> link_notebooks("## From notebook 03", pages, "04")
    '## From notebook 03'
    >>> link_notebooks("Notebook\\n**03 · The\\nrobot**: next", pages, "04")
    '[Notebook\\n**03 · The\\nrobot**](03_robot.ipynb): next'
    """
    def numbers(match: re.Match) -> str:
        one = match.group(3)
        if one in pages and one != here:  # one notebook: its words are the link
            return f"[{match.group(1)}{match.group(2)}{one}]({pages[one]})"
        linked = re.sub(r"\d\d", lambda n: f"[{n.group(0)}]({pages[n.group(0)]})"
                        if n.group(0) in pages and n.group(0) != here else n.group(0),
                        match.group(3))
        return match.group(1) + match.group(2) + linked

    def titled(match: re.Match) -> str:
        word, space, number, title = match.groups()
        if number not in pages or number == here:
            return match.group(0)
        return f"[{word}{space}**{number}{title}**]({pages[number]})"

    blocks = re.split(r"(^#.*$)", markdown, flags=re.MULTILINE)  # headings stay as they are
    for i in range(0, len(blocks), 2):
        block = _NOTEBOOK_TITLE.sub(titled, blocks[i])
        parts = _NOT_PROSE.split(block)
        blocks[i] = "".join(part if j % 2 else _NOTEBOOK_REF.sub(numbers, part)
                            for j, part in enumerate(parts))
    return "".join(blocks)


def _source(cell: dict) -> str:
    return "".join(cell.get("source", ""))


def _plain(markdown: str) -> str:
    """A heading or title as plain words (no TeX delimiters, backslashes or emphasis).

    >>> _plain(r"Rotation matrices about $x$, $\\Delta q$ and `z`")
    'Rotation matrices about x, Delta q and z'
    """
    return re.sub(r"[$\\`*_{}]", "", markdown).strip()


def figure_alt(cell: dict, heading: str, notebook: Path, first: int, count: int,
               what: str = "") -> str:
    """The text alternative of a cell's ``count`` image(s), numbered from ``first``: ``what``
    they show, or else the plot's titles, or else the section they are in.

    >>> cell = {"source": 'ax.set_title("Error against t")\\nfig.suptitle(f"{n} runs")'}
    >>> figure_alt(cell, "Exact and linear", Path("07_sensitivity.ipynb"), 2, 1)
    'Figure 2 of notebook 07: Error against t'
    >>> figure_alt({"source": 'new_axes_3d(title="The arm")'}, "", Path("12_own.ipynb"), 1, 1)
    'Figure 1 of notebook 12: The arm'
    >>> figure_alt({"source": "plt.show()"}, "The $x$ axis", Path("01_r.ipynb"), 1, 2)
    'Figures 1-2 of notebook 01: a plot of the section "The x axis"'
    """
    titles = [_plain(m.group(2)) for m in _TITLE_CALL.finditer(_source(cell))]
    what = what or "; ".join(dict.fromkeys(t for t in titles if t)) or \
        f'a plot of the section "{_plain(heading)}"'
    number = f"Figure {first}" if count == 1 else f"Figures {first}-{first + count - 1}"
    return f"{number} of notebook {notebook.stem.split('_')[0]}: {what}"


def _verdict_outputs(outputs: list[dict]) -> list[dict]:
    label = {"output_type": "display_data", "metadata": {},
             "data": {"text/markdown": VERDICT_LABEL, "text/plain": VERDICT_LABEL.strip("*")}}
    return [label, *outputs]


def _move_check_outputs(cells: list[dict], student: bool) -> None:
    """Each check's stored outputs into the solution cell before it (or out, see the module)."""
    solution = None  # the solution of the exercise being read
    for cell in cells:
        if SOLUTION_TAG in cell["metadata"].get("tags", []):
            solution = cell
        elif CHECK_KEY in cell["metadata"] and cell["cell_type"] == "code":
            if cell.get("outputs") and solution is not None and not student:
                solution["outputs"] = [*solution.get("outputs", []),
                                       *_verdict_outputs(cell["outputs"])]
            cell["outputs"] = []
            solution = None


def _add_alt_texts(cells: list[dict], notebook: Path, given: dict[str, str]) -> None:
    heading, figures = notebook.stem, 0
    for cell in cells:
        if cell["cell_type"] == "markdown":
            found = re.findall(r"^#{1,6}\s+(.+)$", _source(cell), re.MULTILINE)
            heading = found[-1] if found else heading
            continue
        count = sum(any(m in out.get("data", {}) for m in IMAGE_MIMES)
                    for out in cell.get("outputs", []))
        if not count:
            continue
        options = cell["metadata"].setdefault("mystnb", {}).setdefault("image", {})
        options.setdefault("alt", figure_alt(cell, heading, notebook, figures + 1, count,
                                             given.get(cell.get("id"), "")))
        figures += count


def stage_notebook(nb: dict, path: Path, pictures: Path, student: bool,
                   alt_texts: dict[str, str] | None = None, launch: bool = False,
                   pages: dict[str, str] | None = None, cite: bool = True) -> dict:
    """The notebook as the site shows it (see the module docstring); ``nb`` is not changed.
    ``alt_texts``: text alternatives by cell id; ``launch``: the page has launch buttons;
    ``pages``: the notebooks' file names by number, for the "notebook NN" links; ``cite``:
    cite the works the text names (the page's copy), or not (the copy for download).

    >>> cell = {"cell_type": "code", "metadata": {"tags": ["solution"]}, "source": "x = 1",
    ...         "outputs": [], "execution_count": 1}
    >>> check = {"cell_type": "code", "metadata": {"course_kin": {"exercise": "00-x"}},
    ...          "source": "check_answer('00-x', x)", "execution_count": 2,
    ...          "outputs": [{"output_type": "stream", "name": "stdout", "text": "Correct: x\\n"}]}
    >>> nb = {"cells": [cell, check], "metadata": {}, "nbformat": 4, "nbformat_minor": 5}
    >>> student = stage_notebook(nb, Path("00_x.ipynb"), Path("."), student=True)
    >>> [c["outputs"] for c in student["cells"]]
    [[]]
    >>> staged = stage_notebook(nb, Path("00_x.ipynb"), Path("."), student=False)
    >>> staged["cells"][0]["metadata"]["tags"]
    ['solution', 'hide-cell']
    >>> [out["output_type"] for out in staged["cells"][0]["outputs"]], staged["cells"][1]["outputs"]
    (['display_data', 'stream'], [])
    """
    nb = json.loads(json.dumps(nb))
    nb["metadata"].pop("widgets", None)
    for cell in nb["cells"]:
        cell.setdefault("metadata", {})
    alt_texts = alt_texts or {}
    missing = set(alt_texts) - {cell.get("id") for cell in nb["cells"]}
    if missing:
        raise ValueError(f"alt_texts.json names cells {sorted(missing)} of {path.name}, "
                         f"which it does not have")
    _move_check_outputs(nb["cells"], student)
    here = path.stem.split("_")[0]
    cited: set[str] = set()
    cells = []
    for cell in nb["cells"]:
        tags = cell["metadata"].get("tags", [])
        if SOLUTION_TAG in tags:
            if student:
                continue
            cell["metadata"]["tags"] = [*tags, "hide-cell"]
            cell["metadata"].setdefault("mystnb", {}).update(
                code_prompt_show="Show the reference solution",
                code_prompt_hide="Hide the reference solution")
        if cell["cell_type"] == "code":  # nbval's markers are for the tests, not for readers
            source = _source(cell).splitlines(keepends=True)
            cell["source"] = "".join(x for x in source if not x.startswith("# NBVAL_"))
        elif cell["cell_type"] == "markdown":
            text = link_notebooks(_source(cell), pages, here) if pages else _source(cell)
            cell["source"] = cite_works(text, cited) if cite else text
        cells.append(cell)
        outputs = cell.get("outputs", [])
        if any(WIDGET_MIME in out.get("data", {}) for out in outputs):
            picture = widget_picture(path, pictures)
            cell["outputs"] = [o for o in outputs if WIDGET_MIME not in o.get("data", {})] + \
                ([picture] if picture else [])
            cells.append(widget_note(path, pictures, len(cells), launch))
    _add_alt_texts(cells, path, alt_texts)
    nb["cells"] = cells
    return nb
