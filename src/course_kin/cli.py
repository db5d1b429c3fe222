"""The ``course-kin`` command: the paper's case, any pose, and the symbolic model, from a shell.

Angles are in degrees and lengths in mm on the command line; everything is converted to radians
once, here. Bad input gets one line on stderr and exit status 2.

Run ``course-kin --help`` or ``course-kin SUBCOMMAND --help``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

PROG = "course-kin"


class UsageError(Exception):
    """A user mistake: reported as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (no usage block) and exit status 2."""

    def error(self, message):
        raise UsageError(message)


def finite_float(text: str) -> float:
    """An argparse type: a finite real number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _robot():
    from course_kin.robots import fanuc_lr_mate_100ib

    return fanuc_lr_mate_100ib


def _add_pose_options(p: argparse.ArgumentParser, q_required: bool, errors: bool = True):
    n = 5
    p.add_argument("--q", nargs=n, type=finite_float, metavar="DEG", required=q_required,
                   help="joint angles q1..q5, degrees")
    p.add_argument("--l", nargs=n, type=finite_float, metavar="MM",
                   help="nominal lengths l0..l4, mm (default: the FANUC's 350 150 250 220 225)")
    if errors:
        p.add_argument("--dq", nargs=n, type=finite_float, metavar="DEG",
                       help="joint errors dq1..dq5, degrees (default 0)")
        p.add_argument("--dl", nargs=n, type=finite_float, metavar="MM",
                       help="length errors dl0..dl4, mm (default 0)")


def _lengths(args) -> list[float]:
    robot = _robot()
    lengths = list(robot.SCHEME.nominal_lengths) if args.l is None else args.l
    bad = [f"l{i}={v:g}" for i, v in enumerate(lengths) if v <= 0]
    if bad:
        raise UsageError(f"--l: nominal lengths must be positive, got {', '.join(bad)}")
    return lengths


def _comparison_report(case, inputs: dict, as_json: bool) -> str:
    import numpy as np

    from course_kin.printing import format_matrix

    if as_json:
        return json.dumps(
            {
                "nominal": case.nominal.tolist(),
                "real": case.real.tolist(),
                "delta": case.delta.tolist(),
                "position_error_mm": {
                    "vector": case.position_error.tolist(),
                    "norm": case.position_error_mm,
                },
                "orientation_error_deg": {
                    "vector": case.orientation_error.tolist(),
                    "angle": case.orientation_error_deg,
                },
                "sign": "delta = nominal - real; error vectors = real - nominal",
                "input": inputs,
            }
        )
    vec = np.array2string(case.position_error, precision=4, suppress_small=True)
    rot = np.array2string(case.orientation_error, precision=4, suppress_small=True)
    return "\n".join(
        [
            "Nominal situation matrix 0_6T (T60nn):",
            format_matrix(case.nominal),
            "",
            "Real situation matrix 0_6T with errors (T60nr):",
            format_matrix(case.real),
            "",
            "Difference dT60n = nominal - real:",
            format_matrix(case.delta),
            "",
            f"Position error |p_real - p_nominal| = {case.position_error_mm:.4f} mm"
            f"   (p_real - p_nominal = {vec} mm)",
            f"Orientation error = {case.orientation_error_deg:.4f} deg"
            f"   (rotation vector in {{0}}: {rot} deg)",
        ]
    )


def cmd_paper(args) -> str:
    from course_kin.comparison import paper_case

    robot = _robot()
    inputs = {
        "q_deg": list(robot.PAPER_POSE_DEG),
        "l_mm": list(robot.SCHEME.nominal_lengths),
        "dq_deg": list(robot.PAPER_DQ_DEG),
        "dl_mm": list(robot.PAPER_DL_MM),
    }
    return _comparison_report(paper_case(), inputs, args.json)


def cmd_pose(args) -> str:
    import numpy as np

    from course_kin.comparison import compare

    lengths = _lengths(args)
    dq = args.dq if args.dq is not None else [0.0] * 5
    dl = args.dl if args.dl is not None else [0.0] * 5
    case = compare(_robot().SCHEME, np.deg2rad(args.q), lengths, np.deg2rad(dq), dl)
    inputs = {"q_deg": args.q, "l_mm": lengths, "dq_deg": dq, "dl_mm": dl}
    return _comparison_report(case, inputs, args.json)


def cmd_derive(args) -> str:
    import sympy

    from course_kin.perturbation import derive
    from course_kin.printing import latex, paper_str

    scheme = _robot().SCHEME
    if not 1 <= args.frame <= scheme.n_frames:
        raise UsageError(f"--frame: expected 1..{scheme.n_frames}, got {args.frame}")
    T = derive(scheme, errors=args.errors)[args.frame - 1]
    if args.format == "sympy":
        return "Matrix(" + sympy.sstr(sympy.Matrix(T).tolist()) + ")"
    if args.format == "latex":
        return latex(sympy.Matrix(T))
    kind = "with errors" if args.errors else "nominal"
    return f"T{args.frame}0 = 0_{args.frame}T ({kind}):\n" + paper_str(sympy.Matrix(T))


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``course-kin`` and its subcommands."""
    parser = _Parser(prog=PROG, description="The FANUC LR Mate 100iB geometric model and its errors.")
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND", parser_class=_Parser)

    p = sub.add_parser("paper", help="the paper's case: nominal, real and their difference")
    p.add_argument("--json", action="store_true", help="print JSON (full precision)")
    p.set_defaults(run=cmd_paper)

    p = sub.add_parser("pose", help="nominal vs real end-effector pose for any joint values")
    _add_pose_options(p, q_required=True)
    p.add_argument("--json", action="store_true", help="print JSON (full precision)")
    p.set_defaults(run=cmd_pose)

    p = sub.add_parser("derive", help="the symbolic situation matrix 0_NT")
    p.add_argument("--errors", action="store_true", help="with the error symbols dq, dl")
    p.add_argument("--frame", type=int, default=6, metavar="N", help="frame N (1..6, default 6)")
    p.add_argument("--format", choices=("paper", "latex", "sympy"), default="paper",
                   help="paper: c()/s() notation; latex; sympy: one line sympify reads back")
    p.set_defaults(run=cmd_derive)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``course-kin``; returns the exit status."""
    try:
        args = build_parser().parse_args(argv)
        if args.command is None:
            raise UsageError("a subcommand is required: " + ", ".join(("paper", "pose", "derive")))
        print(args.run(args))
    except UsageError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, TypeError) as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
