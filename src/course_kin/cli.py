"""The ``course-kin`` command: the paper's case, any pose, and the symbolic model, from a shell.

Angles are in degrees and lengths in mm on the command line; everything is converted to radians
once, here. Bad input gets one line on stderr and exit status 2.

Run ``course-kin --help`` or ``course-kin SUBCOMMAND --help``.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys

PROG = "course-kin"


class UsageError(Exception):
    """A user mistake: reported as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (no usage block) and exit status 2.

    Negative numbers with an exponent (``-1e-3``) are values, not options (argparse's own test
    knows only ``-1`` and ``-.5``).
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")

    def error(self, message):
        raise UsageError(message)


#: No angle (deg) or length (mm) on the command line is meaningful beyond this; larger values
#: would only overflow or lose every digit in the trigonometric functions.
MAX_MAGNITUDE = 1e9


def finite_float(text: str) -> float:
    """An argparse type: a finite real number of plausible size (at most 1e9 in magnitude)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    if abs(value) > MAX_MAGNITUDE:
        raise argparse.ArgumentTypeError(
            f"expected a number between -{MAX_MAGNITUDE:g} and {MAX_MAGNITUDE:g}, got {text!r}"
        )
    return value


def _integer_at_least(minimum: int, words: str):
    """An argparse type: an integer >= ``minimum``, described as ``words`` in its error."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or value < minimum:
            raise argparse.ArgumentTypeError(f"expected {words}, got {text!r}")
        return value

    return parse


positive_int = _integer_at_least(1, "a positive integer")
non_negative_int = _integer_at_least(0, "a non-negative integer")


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

    from course_kin.reports import comparison_record, comparison_table

    if not (np.all(np.isfinite(case.nominal)) and np.all(np.isfinite(case.real))):
        raise UsageError("the pose overflowed to infinity: the values given are far too large")
    if as_json:
        return json.dumps(comparison_record(case, inputs), allow_nan=False)
    return comparison_table(case, inputs).rstrip("\n")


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


def _tidy_zero(value: float) -> float:
    """Rounding noise (|v| < 1e-12) printed as 0, so that tables show no '-0.0000'."""
    return 0.0 if abs(value) < 1e-12 else float(value)


def cmd_sensitivity(args) -> str:
    import numpy as np

    from course_kin.sensitivity import (
        error_jacobians_deg,
        parameter_names,
        parameter_units_deg,
        ranking_deg,
    )

    scheme = _robot().SCHEME
    lengths = _lengths(args)
    q = np.deg2rad(args.q)
    Jp, Jw = error_jacobians_deg(scheme, q, lengths)
    names, units = parameter_names(scheme), parameter_units_deg(scheme)
    ranked = ranking_deg(scheme, q, lengths)
    if args.json:
        return json.dumps(
            {
                "parameters": list(names),
                "parameter_units": list(units),
                "position_jacobian": Jp.tolist(),
                "orientation_jacobian": Jw.tolist(),
                "units": {
                    "position_jacobian": "mm per deg (dq columns), mm per mm (dl columns)",
                    "orientation_jacobian": "deg per deg (dq columns), deg per mm (dl columns); "
                                            "rotation vector in the base frame {0}",
                },
                "ranking": ranked,
                "input": {"q_deg": args.q, "l_mm": lengths},
            }
        )
    column = {name: k for k, name in enumerate(names)}
    q_text = ", ".join(f"{v:g}" for v in args.q)
    lines = [
        f"Sensitivity of the tool pose to each error at q = ({q_text}) deg",
        "Effect of a unit error (1 deg on a joint, 1 mm on a length), ranked by position effect.",
        "dp = change of the tool point (mm), dw = rotation vector in {0} (deg).",
        "",
        f"{'rank':>4}  {'error':<5} {'unit':<4} {'|dp|':>9} {'dp_x':>9} {'dp_y':>9} {'dp_z':>9}"
        f" {'|dw|':>8} {'dw_x':>8} {'dw_y':>8} {'dw_z':>8}",
    ]
    for rank, row in enumerate(ranked, start=1):
        k = column[row["name"]]
        dp = " ".join(f"{_tidy_zero(v):9.4f}" for v in Jp[:, k])
        dw = " ".join(f"{_tidy_zero(v):8.4f}" for v in Jw[:, k])
        lines.append(f"{rank:>4}  {row['name']:<5} {row['unit']:<4} {row['position']:9.4f} {dp}"
                     f" {row['orientation']:8.4f} {dw}")
    return "\n".join(lines)


def cmd_tolerance(args) -> str:
    import numpy as np

    from course_kin.linear_tolerance import analyse

    scheme = _robot().SCHEME
    lengths = _lengths(args)
    for option, values in (("--tol-dq", args.tol_dq), ("--tol-dl", args.tol_dl)):
        if len(values) not in (1, 5):
            raise UsageError(f"{option}: expected 1 value (for all) or 5, got {len(values)}")
        if any(v < 0 for v in values):
            bad = ", ".join(f"{v:g}" for v in values if v < 0)
            raise UsageError(f"{option}: tolerances must be non-negative, got {bad}")
    tol_dq = args.tol_dq[0] if len(args.tol_dq) == 1 else args.tol_dq
    tol_dl = args.tol_dl[0] if len(args.tol_dl) == 1 else args.tol_dl
    analysis = analyse(scheme, np.deg2rad(args.q), np.deg2rad(tol_dq), tol_dl, l=lengths,
                       samples=args.samples, seed=args.seed, distribution=args.distribution)
    result, lin = analysis.monte_carlo, analysis.linear
    if args.json:
        out = analysis.as_dict()
        out["input"] = {"q_deg": args.q, "l_mm": lengths, "tol_dq_deg": args.tol_dq,
                        "tol_dl_mm": args.tol_dl}
        return json.dumps(out)
    band = "uniform in +-tol" if args.distribution == "uniform" else "normal, sigma = tol/3"
    rows = [("position error (mm)", result.position, lin.position_rms, lin.position_worst),
            ("orientation error (deg)", result.orientation_deg, math.degrees(lin.orientation_rms),
             math.degrees(lin.orientation_worst))]
    q_text = ", ".join(f"{v:g}" for v in args.q)
    lines = [
        f"Monte Carlo at q = ({q_text}) deg: {result.samples} samples, errors {band}, "
        f"seed {args.seed}",
        "tol dq (deg): " + " ".join(f"{v:g}" for v in np.rad2deg(result.tolerances[:5]))
        + "   tol dl (mm): " + " ".join(f"{v:g}" for v in result.tolerances[5:]),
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
        lines.append("warning: linear prediction " + lin.note)
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``course-kin`` and its subcommands."""
    parser = _Parser(
        prog=PROG,
        description="The FANUC LR Mate 100iB geometric model and its errors.",
        epilog="Angles are in degrees, lengths in mm. Examples:\n"
        "  course-kin paper\n"
        "  course-kin pose --q 45 12 22.5 -15 90 --dq 0.35 0 0 0 0 --json\n"
        "  course-kin derive --errors --frame 3 --format latex\n"
        "  course-kin tolerance --q 45 12 22.5 -15 90 --tol-dq 0.05 --tol-dl 0.1\n"
        f"Run '{PROG} SUBCOMMAND --help' for the options of each.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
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

    p = sub.add_parser("sensitivity",
                       help="first-order effect of each error on the tool (Jacobians, ranked)")
    _add_pose_options(p, q_required=True, errors=False)
    p.add_argument("--json", action="store_true",
                   help="print JSON: parameters, 3x10 position_jacobian (mm/deg, mm/mm) and "
                        "orientation_jacobian (deg/deg, deg/mm)")
    p.set_defaults(run=cmd_sensitivity)

    p = sub.add_parser("tolerance", help="Monte Carlo of the tool error for tolerance bands")
    _add_pose_options(p, q_required=True, errors=False)
    p.add_argument("--tol-dq", nargs="+", type=finite_float, metavar="DEG", required=True,
                   help="tolerance on the joints dq1..dq5, degrees: 1 value for all or 5")
    p.add_argument("--tol-dl", nargs="+", type=finite_float, metavar="MM", required=True,
                   help="tolerance on the lengths dl0..dl4, mm: 1 value for all or 5")
    p.add_argument("--samples", type=positive_int, default=100_000, metavar="N",
                   help="number of Monte Carlo samples (default 100000)")
    p.add_argument("--seed", type=non_negative_int, default=0, metavar="S",
                   help="seed of the random generator (default 0)")
    p.add_argument("--distribution", choices=("uniform", "normal"), default="uniform",
                   help="uniform: each error uniform in [-tol, +tol] (default); normal: centred "
                        "normal with sigma = tol/3 (the band is the 3-sigma band)")
    p.add_argument("--json", action="store_true",
                   help="print JSON: position_error_mm and orientation_error_deg, each "
                        "{mean, std, p95, max} of the norms, samples, and the linear prediction")
    p.set_defaults(run=cmd_tolerance)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``course-kin``; returns the exit status."""
    try:
        args = build_parser().parse_args(argv)
        if args.command is None:
            raise UsageError("a subcommand is required: " + ", ".join(
                ("paper", "pose", "derive", "sensitivity", "tolerance")))
        print(args.run(args))
    except UsageError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, TypeError) as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except MemoryError:
        print(f"{PROG}: error: not enough memory for this computation", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
