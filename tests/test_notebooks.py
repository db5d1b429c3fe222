"""The notebooks keep the house rules: a structural test that reads the stored .ipynb JSON.

No kernel is started: this checks what is committed (numbering, kernelspec, one clean
top-to-bottom run, output hygiene for nbval, title/objectives/what's next, the paper cited by
its title, the exercise pattern, output sizes). Running the notebooks is nbval's job.
Every failure names the notebook and the cell index (0-based, as in ``nb.cells[i]``).
"""

import json
import re
from pathlib import Path

import nbformat
import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
PATHS = sorted(NOTEBOOKS.glob("[0-9][0-9]_*.ipynb"))
IDS = [p.name for p in PATHS]

PAPER_TITLE = "geometric model of fanuc lr mate 100ib"
MAX_OUTPUT_BYTES = 200_000
HEAD_CELLS = 3  # "Objectives" must appear within the first cells
TAIL_CELLS = 2  # the closing section must appear within the last markdown cells

ADDRESS = re.compile(r"0x[0-9a-fA-F]{6,}")
NUMPY_SCALAR = re.compile(r"\bnp\.(float|int|uint|complex|bool)\w*\(")
OBJECTIVES = re.compile(r"^\s*(#+\s*|\*\*)\s*objectives\b", re.IGNORECASE | re.MULTILINE)
WHATS_NEXT = re.compile(r"^\s*#+\s*what[’']?s next\b", re.IGNORECASE | re.MULTILINE)
CLOSING = re.compile(
    r"^\s*#+\s*(what[’']?s next|where to go|closing|conclusion|summary|back to the start"
    r"|the end|going further)\b",
    re.IGNORECASE | re.MULTILINE,
)
CHECK_CALL = re.compile(r"\bcheck_\w+\s*\(")
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
# A cell that makes a live widget: ipywidgets' interact family, or the course's explorer
# (``explore()`` / ``widgets.explore()`` / ``Explorer(...)``; not ``explorer.apply_preset(...)``).
WIDGET_SOURCE = re.compile(r"\b(interact|interactive|interact_manual|explore|Explorer)\s*\(")
IGNORE_OUTPUT = "# NBVAL_IGNORE_OUTPUT"


def _read(path):
    return nbformat.read(path, as_version=4)


def _where(path, i):
    return f"{path.name} cell [{i}]"


def _tags(cell):
    return cell.get("metadata", {}).get("tags", [])


def _text_outputs(cell):
    """Every stored text of a code cell's outputs (streams, text/* mimes, tracebacks)."""
    for out in cell.get("outputs", []):
        if out.output_type == "stream":
            yield out.text
        elif out.output_type == "error":
            yield "\n".join(out.get("traceback", []))
        else:
            for mime, data in out.get("data", {}).items():
                if mime.startswith("text/") or mime.endswith("+json"):
                    yield data if isinstance(data, str) else json.dumps(data)


def _stdout(cell):
    return "".join(
        o.text for o in cell.get("outputs", []) if o.output_type == "stream" and o.name == "stdout"
    )


def _report(problems):
    assert not problems, "\n".join(problems)


def _is_last(path):
    return path == PATHS[-1]


def test_there_are_notebooks():
    assert PATHS, f"no notebooks/NN_*.ipynb found in {NOTEBOOKS}"


def test_numbering_is_00_01_02_without_gaps_or_duplicates():
    numbers = [int(p.name[:2]) for p in PATHS]
    missing = sorted(set(range(max(numbers, default=-1) + 1)) - set(numbers))
    doubled = sorted({n for n in numbers if numbers.count(n) > 1})
    assert not missing and not doubled, (
        f"notebooks/: numbers {[f'{n:02d}' for n in numbers]}; missing "
        f"{[f'{n:02d}' for n in missing]}, duplicated {[f'{n:02d}' for n in doubled]}"
    )


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_valid_nbformat_and_python3_kernelspec(path):
    nb = _read(path)
    nbformat.validate(nb)
    kernelspec = nb.metadata.get("kernelspec", {})
    assert kernelspec.get("name") == "python3", (
        f"{path.name}: kernelspec name expected 'python3', got {kernelspec.get('name')!r}"
    )
    language = nb.metadata.get("kernelspec", {}).get("language", "python")
    assert language == "python", f"{path.name}: kernelspec language expected 'python'"
    # The display name of the kernel the lock installs: any other makes JupyterLab mark the
    # notebook modified on opening (and autosave rewrite it).
    from ipykernel.kernelspec import get_kernel_dict

    shown = get_kernel_dict()["display_name"]
    assert kernelspec.get("display_name") == shown, (
        f"{path.name}: kernelspec display_name expected {shown!r}, "
        f"got {kernelspec.get('display_name')!r}"
    )


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_one_clean_top_to_bottom_run(path):
    nb = _read(path)
    problems = []
    expected = 1
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        if not cell.source.strip():
            problems.append(f"{_where(path, i)}: empty code cell (remove it)")
            continue
        count = cell.execution_count
        if count is None:
            problems.append(f"{_where(path, i)}: not executed (execution_count is None)")
        elif count != expected:
            problems.append(
                f"{_where(path, i)}: execution_count expected {expected}, got {count} "
                "(re-run the whole notebook: nbconvert --execute --inplace)"
            )
        expected += 1
    _report(problems)


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_no_errors_addresses_or_numpy_scalar_reprs_in_outputs(path):
    nb = _read(path)
    problems = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        for out in cell.outputs:
            if out.output_type == "error" and "raises-exception" not in _tags(cell):
                problems.append(
                    f"{_where(path, i)}: stored error {out.ename}: {out.evalue} "
                    "(fix it, or tag the cell 'raises-exception' if the error is the lesson)"
                )
        for text in _text_outputs(cell):
            if m := ADDRESS.search(text):
                problems.append(
                    f"{_where(path, i)}: memory address {m.group()!r} in an output "
                    "(nbval will never match it: end the line with ';' or print something stable)"
                )
            if m := NUMPY_SCALAR.search(text):
                problems.append(
                    f"{_where(path, i)}: numpy scalar repr {m.group()!r}... in an output "
                    "(print with an explicit format, e.g. f'{x:.4f}')"
                )
    _report(problems)


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_title_objectives_and_closing_section(path):
    nb = _read(path)
    cells = nb.cells
    problems = []
    first = cells[0] if cells else None
    if first is None or first.cell_type != "markdown" or not first.source.startswith("# "):
        problems.append(f"{_where(path, 0)}: expected a markdown title starting with '# '")
    head = [c for c in cells[:HEAD_CELLS] if c.cell_type == "markdown"]
    if not any(OBJECTIVES.search(c.source) for c in head):
        problems.append(
            f"{path.name}: no 'Objectives' heading (or **Objectives**) in the first "
            f"{HEAD_CELLS} cells"
        )
    tail = [c for c in cells if c.cell_type == "markdown"][-TAIL_CELLS:]
    pattern = CLOSING if _is_last(path) else WHATS_NEXT
    if not any(pattern.search(c.source) for c in tail):
        wanted = "a closing section" if _is_last(path) else 'a "What\'s next" heading'
        problems.append(f"{path.name}: expected {wanted} in the last {TAIL_CELLS} markdown cells")
    _report(problems)


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_the_paper_is_cited_by_its_title(path):
    nb = _read(path)
    markdown = " ".join(c.source for c in nb.cells if c.cell_type == "markdown")
    markdown = re.sub(r"[*_]", "", re.sub(r"\s+", " ", markdown)).lower()
    assert PAPER_TITLE in markdown, (
        f"{path.name}: the paper is not cited by its title "
        '("Geometric model of FANUC LR Mate 100iB ...") in any markdown cell'
    )


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_at_least_two_exercises_stub_solution_check(path):
    nb = _read(path)
    cells = nb.cells
    solutions = [i for i, c in enumerate(cells) if "solution" in _tags(c)]
    problems = []
    if len(solutions) < 2:
        problems.append(f"{path.name}: {len(solutions)} cell(s) tagged 'solution', expected >= 2")
    for i in solutions:
        if cells[i].cell_type != "code":
            problems.append(f"{_where(path, i)}: tagged 'solution' but is not a code cell")
            continue
        stub = cells[i - 1] if i > 0 else None
        if stub is None or stub.cell_type != "code" or "solution" in _tags(stub):
            problems.append(f"{_where(path, i)}: a solution must follow a stub code cell")
        elif i < 2 or cells[i - 2].cell_type != "markdown":
            problems.append(
                f"{_where(path, i - 1)}: the stub must follow the exercise's markdown statement"
            )
        check = cells[i + 1] if i + 1 < len(cells) else None
        if check is None or check.cell_type != "code" or not CHECK_CALL.search(check.source):
            problems.append(
                f"{_where(path, i)}: a solution must be followed by a code cell calling check_*"
            )
            continue
        stored = _stdout(check)
        if not stored.startswith("Correct:") or "Not yet:" in stored:
            problems.append(
                f"{_where(path, i + 1)}: the check's stored output should start with "
                f"'Correct:', got {stored[:80]!r}"
            )
    _report(problems)


def test_widget_source_pattern_finds_the_explorer_call():
    """The pattern matches notebook 09's explorer cell, and nothing that only uses the explorer."""
    sources = [c.source for c in _read(NOTEBOOKS / "09_explorer.ipynb").cells
               if c.cell_type == "code"]
    makers = [s for s in sources if WIDGET_SOURCE.search(s)]
    assert makers and all("explore(" in s for s in makers), makers
    for source in ("explorer = explore()", "e = widgets.explore(SCHEME)", "Explorer(SCHEME)",
                   "interact(f, x=1)"):
        assert WIDGET_SOURCE.search(source), source
    for source in ("explorer.apply_preset('x')", "print(explorer.readout)", "explored(1)"):
        assert not WIDGET_SOURCE.search(source), source


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_live_widget_cells_are_ignored_by_nbval(path):
    _report(_live_widget_problems(_read(path), path))


def _live_widget_problems(nb, path):
    problems = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        shows_widget = any(WIDGET_MIME in o.get("data", {}) for o in cell.outputs)
        if (shows_widget or WIDGET_SOURCE.search(cell.source)) and not cell.source.startswith(
            IGNORE_OUTPUT
        ):
            problems.append(
                f"{_where(path, i)}: a live widget cell must start with '{IGNORE_OUTPUT}'"
            )
    return problems


def test_an_unmarked_explorer_cell_is_caught():
    path = NOTEBOOKS / "09_explorer.ipynb"
    nb = _read(path)
    assert _live_widget_problems(nb, path) == []
    for cell in nb.cells:
        if cell.cell_type == "code":     # unmarked, and no stored widget output to give it away
            cell.outputs = []
            cell.source = cell.source.replace(IGNORE_OUTPUT + "\n", "")
    assert any("live widget cell" in p for p in _live_widget_problems(nb, path))


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_outputs_are_small_and_images_png(path):
    nb = _read(path)
    problems = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        for out in cell.outputs:
            size = len(json.dumps(out))
            if size > MAX_OUTPUT_BYTES:
                problems.append(
                    f"{_where(path, i)}: an output of {size / 1000:.0f} kB "
                    f"(limit {MAX_OUTPUT_BYTES / 1000:.0f} kB: lower the dpi or the figure size)"
                )
            for mime in out.get("data", {}):
                if mime.startswith("image/") and mime != "image/png":
                    problems.append(f"{_where(path, i)}: image as {mime}, expected image/png")
    _report(problems)
