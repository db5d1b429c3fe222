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
- a live widget (an ``application/vnd.jupyter.widget-view+json`` output, which needs a kernel) is
  replaced by its picture ``book/widgets/<notebook stem>.png`` when there is one, and a line
  saying how to run it live; the stored widget state is dropped (it would pull widget scripts
  from a CDN and still could not draw without a kernel).
"""

import json
import re
from pathlib import Path

WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
SOLUTION_TAG = "solution"
CHECK_KEY = "course_kin"  # the cell metadata of an exercise's check (its exercise id)
IMAGE_MIMES = ("image/png", "image/jpeg", "image/gif", "image/svg+xml")
VERDICT_LABEL = "*With this solution, the check below prints:*"
_TITLE_CALL = re.compile(r"""\b(?:(?:set_title|suptitle|title)\(\s*|title\s*=\s*)(["'])(.+?)\1""")


def _live_line(name: str, picture: bool) -> str:
    what = "This is a picture: the" if picture else "The"
    return (f"*{what} widget is live only in a running notebook. To use it, run the course "
            f"(`make lab`, see the start page) and open `{name}`, or download this page's "
            f"notebook with the download button above.*")


def widget_note(notebook: Path, pictures: Path, index: int) -> dict:
    """The markdown cell that stands for a live widget on the static page."""
    picture = pictures / f"{notebook.stem}.png"
    lines = []
    if picture.exists():
        lines += [f"```{{figure}} widgets/{picture.name}",
                  ":figclass: course-widget",
                  f":alt: the widget of {notebook.name}, as it looks when run live",
                  "",
                  "The widget as it looks in JupyterLab.",
                  "```", ""]
    lines.append(_live_line(notebook.name, picture.exists()))
    return {"cell_type": "markdown", "id": f"course-kin-widget-{index}", "metadata": {},
            "source": "\n".join(lines)}


def _source(cell: dict) -> str:
    return "".join(cell.get("source", ""))


def _plain(markdown: str) -> str:
    """A heading or title as plain words (no TeX delimiters, backslashes or emphasis).

    >>> _plain(r"Rotation matrices about $x$, $\\Delta q$ and `z`")
    'Rotation matrices about x, Delta q and z'
    """
    return re.sub(r"[$\\`*_{}]", "", markdown).strip()


def figure_alt(cell: dict, heading: str, notebook: Path, first: int, count: int) -> str:
    """The text alternative of a cell's ``count`` image(s), numbered from ``first``.

    >>> cell = {"source": 'ax.set_title("Error against t")\\nfig.suptitle(f"{n} runs")'}
    >>> figure_alt(cell, "Exact and linear", Path("07_sensitivity.ipynb"), 2, 1)
    'Figure 2 of notebook 07: Error against t'
    >>> figure_alt({"source": 'new_axes_3d(title="The arm")'}, "", Path("12_own.ipynb"), 1, 1)
    'Figure 1 of notebook 12: The arm'
    >>> figure_alt({"source": "plt.show()"}, "The $x$ axis", Path("01_r.ipynb"), 1, 2)
    'Figures 1-2 of notebook 01: a plot of the section "The x axis"'
    """
    titles = [_plain(m.group(2)) for m in _TITLE_CALL.finditer(_source(cell))]
    what = "; ".join(dict.fromkeys(t for t in titles if t)) or \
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


def _add_alt_texts(cells: list[dict], notebook: Path) -> None:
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
        options.setdefault("alt", figure_alt(cell, heading, notebook, figures + 1, count))
        figures += count


def stage_notebook(nb: dict, path: Path, pictures: Path, student: bool) -> dict:
    """The notebook as the site shows it (see the module docstring); ``nb`` is not changed.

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
    _move_check_outputs(nb["cells"], student)
    _add_alt_texts(nb["cells"], path)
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
        cells.append(cell)
        outputs = cell.get("outputs", [])
        if any(WIDGET_MIME in out.get("data", {}) for out in outputs):
            cell["outputs"] = [o for o in outputs if WIDGET_MIME not in o.get("data", {})]
            cells.append(widget_note(path, pictures, len(cells)))
    nb["cells"] = cells
    return nb
