"""The reports of the course: text tables for a person, JSON-ready records for a program.

A nominal-against-real comparison saved to files a student can open, and the tables and records
of ``course-kin sensitivity`` and ``course-kin tolerance`` (degrees and mm: reports are an edge).

The paper's MATLAB script kept a record of its session (``diary``) and saved its workspace
(``save``). Here one comparison (:class:`course_kin.analysis.comparison.PoseComparison`) is written
twice:
as JSON, full precision, for a program to read back, and as a plain text table, four decimals,
for a person to read.

>>> import json, tempfile, pathlib
>>> from course_kin.analysis.comparison import paper_case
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

from course_kin.teaching.notation import format_matrix


def sign_note(frame=None) -> str:
    """The sign convention, named for the frame compared (the FANUC's tool frame is 6: dT60n,
    the paper's name; a PUMA's tool frame too; a 7-frame arm's is dT70n).

    >>> print(sign_note(7))
    delta = nominal - real (dT70n, the paper's sign); error vectors = real - nominal
    """
    if frame is None:
        return "delta = nominal - real (the paper's sign); error vectors = real - nominal"
    return f"delta = nominal - real (dT{frame}0n, the paper's sign); error vectors = real - nominal"


def _check_case(case):
    needed = ("nominal", "real", "delta", "position_error", "orientation_error")
    if not all(hasattr(case, a) for a in needed):
        raise TypeError(f"case: expected a PoseComparison, got {type(case).__name__}")


def _check_inputs(inputs):
    if inputs is not None and not isinstance(inputs, dict):
        raise TypeError(f"inputs: expected a dict or None, got {type(inputs).__name__}")


def comparison_record(case, inputs: dict | None = None) -> dict:
    """The comparison as plain lists and floats (JSON-ready); ``inputs`` are stored as given.

    >>> from course_kin.analysis.comparison import paper_case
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
        "sign": sign_note(getattr(case, "frame", None)),
        "input": {} if inputs is None else dict(inputs),
    }


def comparison_table(case, inputs: dict | None = None, decimals: int = 4,
                     frame: int | None = None) -> str:
    """The comparison as a text table: the three matrices, then the two error measures.

    ``frame`` is the number of the frame compared, for the labels (0_6T, T60nn for the FANUC's
    last); by default the case's own ``frame`` (``n`` when it does not know it).
    """
    _check_case(case)
    _check_inputs(inputs)
    frame = getattr(case, "frame", None) if frame is None else frame
    frame = "n" if frame is None else frame
    fmt = f".{decimals}f"

    def vector(v):
        return "(" + ", ".join(f"{x + 0.0:{fmt}}" for x in v) + ")"

    lines = [
        f"Nominal situation matrix 0_{frame}T (T{frame}0nn):",
        format_matrix(case.nominal, decimals),
        "",
        f"Real situation matrix 0_{frame}T with errors (T{frame}0nr):",
        format_matrix(case.real, decimals),
        "",
        f"Difference dT{frame}0n = nominal - real:",
        format_matrix(case.delta, decimals),
        "",
        f"Position error p_real - p_nominal = {vector(case.position_error)} mm,"
        f" length {case.position_error_mm:{fmt}} mm",
        "Orientation error (rotation vector in frame 0) = "
        f"{vector(case.orientation_error_vector_deg)} deg,"
        f" angle {case.orientation_error_deg:{fmt}} deg",
        f"Sign: {sign_note(None if frame == 'n' else frame)}",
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


# --- sensitivity and tolerance (the ``course-kin`` tables and JSON records) -------------------

def _tidy_zero(value: float) -> float:
    """Rounding noise (|v| < 1e-12) printed as 0, so that tables show no '-0.0000'.

    >>> f"{_tidy_zero(-1e-17):.4f}", f"{_tidy_zero(-0.5):.4f}"
    ('0.0000', '-0.5000')
    """
    return 0.0 if abs(value) < 1e-12 else float(value)


def _pose_text(q, joint_units=None) -> str:
    """``(45, 12) deg``, or with a prismatic joint each value with its unit: ``(45 deg, 10 mm)``.

    >>> _pose_text([45, 12.5]), _pose_text([45, 10], ("deg", "mm"))
    ('(45, 12.5) deg', '(45 deg, 10 mm)')
    """
    if joint_units is None or all(u == "deg" for u in joint_units):
        return "(" + ", ".join(f"{v:g}" for v in q) + ") deg"
    return "(" + ", ".join(f"{v:g} {u}" for v, u in zip(q, joint_units, strict=True)) + ")"


def sensitivity_record(names, units, Jp, Jw, ranked, inputs: dict | None = None) -> dict:
    """The Jacobians and the ranking as plain lists (JSON-ready); all in edge units.

    ``Jp`` (3, k) in mm/deg (joint errors) and mm/mm (length errors), ``Jw`` (3, k) in deg/deg
    and deg/mm, columns named by ``names`` (units ``units``); ``ranked`` as
    :func:`course_kin.analysis.sensitivity.ranking` returns it.

    >>> import numpy as np
    >>> record = sensitivity_record(["dq1"], ["deg"], np.ones((3, 1)), np.zeros((3, 1)), [])
    >>> sorted(record)
    ['input', 'orientation_jacobian', 'parameter_units', 'parameters', 'position_jacobian', \
'ranking', 'units']
    """
    _check_inputs(inputs)
    return {
        "parameters": list(names),
        "parameter_units": list(units),
        "position_jacobian": _as_list(Jp),
        "orientation_jacobian": _as_list(Jw),
        "units": {
            "position_jacobian": "mm per deg (dq columns), mm per mm (dl columns)"
                                 + _prismatic_note(names, units),
            "orientation_jacobian": "deg per deg (dq columns), deg per mm (dl columns); "
                                    "rotation vector in the base frame {0}"
                                    + _prismatic_note(names, units),
        },
        "ranking": list(ranked),
        "input": {} if inputs is None else dict(inputs),
    }


def _prismatic_note(names, units) -> str:
    """For a robot with prismatic joints: their dq columns are per mm, not per deg.

    >>> _prismatic_note(["dq1", "dq2", "dl0"], ["deg", "mm", "mm"])
    '; prismatic joint columns dq2 per mm'
    """
    slides = [n for n, u in zip(names, units, strict=True) if n.startswith("dq") and u == "mm"]
    return f"; prismatic joint columns {', '.join(slides)} per mm" if slides else ""


def _as_list(array):
    return array.tolist() if hasattr(array, "tolist") else [list(row) for row in array]


def sensitivity_table(q_edge, names, Jp, Jw, ranked, joint_units=None) -> str:
    """The ranked sensitivity table: one row per error, its unit effect on position and
    orientation (edge units, as :func:`sensitivity_record`), at joint values ``q_edge`` in the
    edge units (degrees, or mm for the joints ``joint_units`` says are 'mm')."""
    column = {name: k for k, name in enumerate(names)}
    slides = joint_units is not None and "mm" in joint_units
    unit = ("1 deg on a revolute joint, 1 mm on a prismatic joint or a length" if slides
            else "1 deg on a joint, 1 mm on a length")
    lines = [
        f"Sensitivity of the tool pose to each error at q = {_pose_text(q_edge, joint_units)}",
        f"Effect of a unit error ({unit}), ranked by position effect.",
        "dp = change of the tool point (mm), dw = rotation vector in {0} (deg).",
        "",
        f"{'rank':>4}  {'error':<5} {'unit':<4} {'|dp|':>9} {'dp_x':>9} {'dp_y':>9} {'dp_z':>9}"
        f" {'|dw|':>8} {'dw_x':>8} {'dw_y':>8} {'dw_z':>8}",
    ]
    for rank, row in enumerate(ranked, start=1):
        k = column[row["name"]]
        dp = " ".join(f"{_tidy_zero(Jp[i][k]):9.4f}" for i in range(3))
        dw = " ".join(f"{_tidy_zero(Jw[i][k]):8.4f}" for i in range(3))
        lines.append(f"{rank:>4}  {row['name']:<5} {row['unit']:<4} {row['position']:9.4f} {dp}"
                     f" {row['orientation']:8.4f} {dw}")
    return "\n".join(lines)


def tolerance_record(analysis, inputs: dict | None = None) -> dict:
    """A :class:`course_kin.analysis.linear_tolerance.ToleranceAnalysis` as plain lists and floats
    (JSON-ready): samples, distribution, seed, ``position_error_mm`` and
    ``orientation_error_deg`` (each ``{mean, std, p95, max, rms}`` of the norms),
    ``linear_prediction`` and ``input``."""
    _check_inputs(inputs)
    out = analysis.as_dict()
    out["input"] = {} if inputs is None else dict(inputs)
    return out


def tolerance_table(analysis, q_edge, seed, joint_units=None) -> str:
    """The Monte Carlo statistics beside the first-order prediction, as a text table (mm, deg).

    ``q_edge`` in the edge units: degrees, or mm for the joints ``joint_units`` says are 'mm'
    (prismatic).
    """
    import math

    result, lin = analysis.monte_carlo, analysis.linear
    band = "uniform in +-tol" if result.distribution == "uniform" else "normal, sigma = tol/3"
    rows = [("position error (mm)", result.position, lin.position_rms, lin.position_worst),
            ("orientation error (deg)", result.orientation_deg,
             math.degrees(lin.orientation_rms), math.degrees(lin.orientation_worst))]
    n = len(q_edge)
    units = ("deg",) * n if joint_units is None else tuple(joint_units)
    tol_dq = [math.degrees(v) if u == "deg" else v
              for v, u in zip(result.tolerances[:n], units, strict=True)]
    dq_unit = "deg" if all(u == "deg" for u in units) else "/".join(units)
    lines = [
        f"Monte Carlo at q = {_pose_text(q_edge, joint_units)}: {result.samples} samples, "
        f"errors {band}, seed {seed}",
        f"tol dq ({dq_unit}): " + " ".join(f"{v:g}" for v in tol_dq)
        + "   tol dl (mm): " + " ".join(f"{v:g}" for v in result.tolerances[n:]),
        "",
        f"{'':<24} {'mean':>9} {'std':>9} {'p95':>9} {'max':>9} {'rms':>9}"
        f" | {'linear rms':>10} {'lin. worst':>10}",
    ]
    for label, st, rms, worst in rows:
        lines.append(f"{label:<24} {st.mean:9.4f} {st.std:9.4f} {st.p95:9.4f} {st.max:9.4f}"
                     f" {st.rms:9.4f} | {rms:10.4f} {worst:10.4f}")
    lines.append("")
    lines.append("linear: first-order model, rms = sqrt(trace(J S J^T)); worst = largest |J e| "
                 "over the corners of the tolerance box")
    if lin.note:
        lines.append(f"warning: linear prediction {lin.note}")
    return "\n".join(lines)
