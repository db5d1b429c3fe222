"""Saving a nominal-against-real comparison to files a student can open.

The paper's MATLAB script kept a record of its session (``diary``) and saved its workspace
(``save``). Here one comparison (:class:`course_kin.comparison.PoseComparison`) is written twice:
as JSON, full precision, for a program to read back, and as a plain text table, four decimals,
for a person to read.

>>> import json, tempfile, pathlib
>>> from course_kin.comparison import paper_case
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> json_path, text_path = save_comparison(paper_case(), folder / "paper_case")
>>> json_path.name, text_path.name
('paper_case.json', 'paper_case.txt')
>>> record = json.loads(json_path.read_text())
>>> [round(x, 4) for x in record["delta"][0]]
[0.0115, 0.0023, 0.0061, 0.7389]
>>> print(text_path.read_text().splitlines()[0])
Nominal situation matrix 0_6T (T60nn):
"""

from __future__ import annotations

import json
from pathlib import Path

from course_kin.printing import format_matrix

SIGN_NOTE = "delta = nominal - real (the paper's dT60n); error vectors = real - nominal"


def _check_case(case):
    needed = ("nominal", "real", "delta", "position_error", "orientation_error")
    if not all(hasattr(case, a) for a in needed):
        raise TypeError(f"case: expected a PoseComparison, got {type(case).__name__}")


def _check_inputs(inputs):
    if inputs is not None and not isinstance(inputs, dict):
        raise TypeError(f"inputs: expected a dict or None, got {type(inputs).__name__}")


def comparison_record(case, inputs: dict | None = None) -> dict:
    """The comparison as plain lists and floats (JSON-ready); ``inputs`` are stored as given.

    >>> from course_kin.comparison import paper_case
    >>> record = comparison_record(paper_case(), {"q_deg": [45, 12, 22.5, -15, 90]})
    >>> sorted(record)
    ['delta', 'input', 'nominal', 'orientation_error_deg', 'position_error_mm', 'real', 'sign']
    >>> round(record["position_error_mm"]["norm"], 4)
    4.5847
    """
    _check_case(case)
    _check_inputs(inputs)
    return {
        "nominal": case.nominal.tolist(),
        "real": case.real.tolist(),
        "delta": case.delta.tolist(),
        "position_error_mm": {
            "vector": case.position_error.tolist(),
            "norm": case.position_error_mm,
        },
        "orientation_error_deg": {
            "vector": case.orientation_error_vector_deg.tolist(),
            "angle": case.orientation_error_deg,
        },
        "sign": SIGN_NOTE,
        "input": {} if inputs is None else dict(inputs),
    }


def comparison_table(case, inputs: dict | None = None, decimals: int = 4) -> str:
    """The comparison as a text table: the three matrices, then the two error measures."""
    _check_case(case)
    _check_inputs(inputs)
    fmt = f".{decimals}f"

    def vector(v):
        return "(" + ", ".join(f"{x + 0.0:{fmt}}" for x in v) + ")"

    lines = [
        "Nominal situation matrix 0_6T (T60nn):",
        format_matrix(case.nominal, decimals),
        "",
        "Real situation matrix 0_6T with errors (T60nr):",
        format_matrix(case.real, decimals),
        "",
        "Difference dT60n = nominal - real:",
        format_matrix(case.delta, decimals),
        "",
        f"Position error p_real - p_nominal = {vector(case.position_error)} mm,"
        f" length {case.position_error_mm:{fmt}} mm",
        "Orientation error (rotation vector in frame 0) = "
        f"{vector(case.orientation_error_vector_deg)} deg,"
        f" angle {case.orientation_error_deg:{fmt}} deg",
        f"Sign: {SIGN_NOTE}",
    ]
    if inputs:
        lines += ["", "Input:"] + [f"  {k} = {v}" for k, v in inputs.items()]
    return "\n".join(lines) + "\n"


def save_comparison(case, path, inputs: dict | None = None) -> tuple[Path, Path]:
    """Write ``<path>.json`` and ``<path>.txt`` (creating the folder); return both paths.

    ``path`` is the file name without extension, e.g. ``"results/paper_case"``.
    """
    if not isinstance(path, str | Path) or not str(path):
        raise TypeError(f"path: expected a file path (str or Path), got {type(path).__name__}")
    base = Path(path)
    if base.suffix in (".json", ".txt"):
        base = base.with_suffix("")
    json_path, text_path = base.with_suffix(".json"), base.with_suffix(".txt")
    record = comparison_record(case, inputs)
    text = comparison_table(case, inputs)
    base.parent.mkdir(parents=True, exist_ok=True)
    json_path.write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    text_path.write_text(text, encoding="utf-8")
    return json_path, text_path
