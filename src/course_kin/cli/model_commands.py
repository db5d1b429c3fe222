"""The model's commands: ``paper`` (the paper's case), ``pose`` (nominal against real for any
pose) and ``derive`` (the symbolic model, printed).
"""

from __future__ import annotations

import json

from course_kin.cli.common import (
    chosen_robot,
    counted_values,
    joint_inputs,
    joint_key,
    joint_values,
    length_values,
    robot_option,
)
from course_kin.cli.parsing import (
    Once,
    OnceFlag,
    UsageError,
    integer_in,
    one_of,
)


def _compare(scheme, q_edge, l_mm, dq_edge, dl_mm):
    from course_kin.analysis.comparison import compare
    from course_kin.model.coupling import readings_to_joints
    from course_kin.model.scheme import joints_from_edge

    q = readings_to_joints(scheme, joints_from_edge(scheme, q_edge))   # coupled joints
    return compare(scheme, q, l_mm,
                   joints_from_edge(scheme, dq_edge), dl_mm)


def _comparison_report(case, inputs: dict, as_json: bool) -> str:
    import numpy as np

    from course_kin.teaching.tables import comparison_record, comparison_table

    if not (np.all(np.isfinite(case.nominal)) and np.all(np.isfinite(case.real))):
        raise UsageError("the pose: expected finite numbers, got an overflow to infinity "
                         "(the values given are far too large)")
    if as_json:
        return json.dumps(comparison_record(case, inputs), allow_nan=False)
    return comparison_table(case, inputs).rstrip("\n")  # labelled with the case's frame


def cmd_paper(args) -> str:
    from course_kin.analysis.comparison import preset_case
    from course_kin.model.scheme import preset

    scheme = chosen_robot()
    paper = preset(scheme, "paper")
    inputs = {
        "q_deg": list(paper.q),
        "l_mm": list(scheme.nominal_lengths),
        "dq_deg": list(paper.dq),
        "dl_mm": list(paper.dl),
    }
    return _comparison_report(preset_case(scheme, "paper"), inputs, args.json)


def cmd_pose(args) -> str:
    scheme = chosen_robot(args)
    q = joint_values("--q", args.q, scheme)
    lengths = length_values(args, scheme)
    dq = joint_values("--dq", args.dq, scheme)
    dl = counted_values("--dl", args.dl, scheme, "lengths")
    case = _compare(scheme, q, lengths, dq, dl)
    inputs = {**joint_inputs(scheme, q=q), "l_mm": lengths}
    inputs.update({joint_key(scheme, "dq"): dq, "dl_mm": dl})
    return _comparison_report(case, inputs, args.json)


def derive_options(p):
    robot_option(p)
    p.add_argument("--errors", action=OnceFlag, help="with the error symbols dq, dl")
    p.add_argument("--frame", type=integer_in(1, None, "a frame number 1..n"), default=None,
                   action=Once, metavar="N",
                   help="frame N, 1..n, n the robot's number of links (default n, the last; "
                        "6 for the FANUC)")
    p.add_argument("--format", type=one_of("paper", "latex", "sympy"), default="paper",
                   action=Once, metavar="{paper,latex,sympy}",
                   help="paper: c()/s() notation; latex; sympy: one line sympify reads back")


def cmd_derive(args) -> str:
    scheme = chosen_robot(args)
    n = scheme.n_frames
    frame = n if args.frame is None else args.frame
    if frame > n:
        raise UsageError(f"--frame: expected 1..{n} (the frames of {scheme.name}), got {frame}")

    import sympy

    from course_kin.model.perturbation import derive
    from course_kin.teaching.notation import latex, paper_str

    T = derive(scheme, errors=args.errors)[frame - 1]
    if args.format == "sympy":
        return "Matrix(" + sympy.sstr(sympy.Matrix(T).tolist()) + ")"
    if args.format == "latex":
        return latex(sympy.Matrix(T))
    kind = "with errors" if args.errors else "nominal"
    return f"T{frame}0 = 0_{frame}T ({kind}):\n" + paper_str(sympy.Matrix(T))
