"""The ``course-kin`` command: the paper's case, any pose, and the symbolic model, from a shell.

Every subcommand but ``paper`` takes ``--robot FILE`` (a robot file, :mod:`course_kin.robot_files`,
or the name of a shipped one such as ``puma560``; default the FANUC LR Mate 100iB), chosen in one
place, :func:`_robot`. Joint values are in degrees (revolute joints) or mm (prismatic joints) and
lengths in mm on the command line, one value per joint or length in the robot file's order; each
subcommand converts them to radians and mm once (:func:`course_kin.chain.joints_from_edge`), in one
small function that calls the package (``_compare``, ``_sensitivity``, ``_tolerance``). The text
tables and JSON records are built in :mod:`course_kin.reports`.

Errors:

- a user mistake (a bad option, a number out of range, a file that cannot be written) is one line
  on stderr, ``course-kin: error: <what>: expected X, got Y``, and exit status 2 (1 when the
  output cannot be written);
- every other exception is a bug: one line ``course-kin: internal error (a bug, please report
  it): <ExcType: message>`` and exit status 1 (set ``COURSE_KIN_TRACEBACK=1`` to see the
  traceback instead). The CLI validates all its input itself before calling the package, so a
  ValueError from deep inside is reported as the bug it is, never as "bad input";
  only the calls wrapped in :func:`user_input` (pure validation of what the user gave) turn the
  package's ValueError/TypeError into a user error.

A subcommand is one function ``cmd_x(args) -> str`` and one entry of :data:`SUBCOMMANDS` (its
name, help and option builders). The strict argparse underneath (one-line errors, options given
once, negative numbers as values) is :mod:`course_kin.cli_parsing`.

Run ``course-kin --help`` or ``course-kin SUBCOMMAND --help``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from course_kin.cli_parsing import (
    UsageError,
    _integer_in,
    _Once,
    _OnceFlag,
    _Parser,
    finite_float,
    non_negative_int,
    one_of,
)

PROG = "course-kin"


class OutputError(Exception):
    """The result cannot be written (disk full, stdout closed): one line, exit status 1."""


@contextlib.contextmanager
def user_input():
    """Inside, the package's ValueError/TypeError is the user's mistake (a UsageError).

    Wrap only calls that validate what the user gave (never a computation), so that a bug deep
    inside the package still shows as a bug.
    """
    try:
        yield
    except (ValueError, TypeError) as exc:
        raise UsageError(str(exc)) from exc


#: The largest joint tolerance (deg) accepted: the first-order model (the "linear" columns) is
#: off by about the tolerance in radians for the orientation and, measured over 40 random poses
#: at the corners of the tolerance box, by up to 14 % for the position at 5 deg (50 % at 10 deg).
MAX_TOL_DQ_DEG = 5.0
#: The largest tolerance (mm) of a prismatic joint accepted. Its error alone moves the tool
#: linearly (exactly first order); what the linear columns miss is its product with the turning
#: errors, a lever change of t mm against the arm's lever of some hundred mm: at 10 mm about
#: 10 / 300, some 3 % of the rotational part, well inside the 14 % allowed for the joint angles.
MAX_TOL_DQ_MM = 10.0


#: The robot when ``--robot`` is not given (a shipped robot file's name).
DEFAULT_ROBOT = "fanuc_lr_mate_100ib"


def _robot(args=None):
    """The kinematic scheme of ``--robot`` (a file or a shipped name; default the FANUC): the one
    place choosing the robot. A bad file is one line (a UsageError)."""
    from course_kin.robot_files import load_robot, robot_file, shipped_robots

    value = getattr(args, "robot", None) or DEFAULT_ROBOT
    with user_input():
        if value in shipped_robots():
            return load_robot(robot_file(value))
        path = Path(value)
        if not path.exists() and path.suffix != ".toml" and len(path.parts) == 1:
            raise UsageError(f"--robot: expected a robot file (.toml) or one of "
                             f"{', '.join(shipped_robots())}, got {value!r}")
        return load_robot(path)


# --- options, shared by the subcommands --------------------------------------------------------

def _shipped() -> str:
    from course_kin.robot_files import shipped_robots

    return ", ".join(shipped_robots())


def _robot_option(p):
    p.add_argument("--robot", metavar="FILE", action=_Once,
                   help=f"the robot: a robot file (TOML) or a shipped robot, one of {_shipped()} "
                        f"(default {DEFAULT_ROBOT}, the paper's FANUC LR Mate 100iB)")


def _numbers(p, flag, metavar, help, required=False):  # noqa: A002
    p.add_argument(flag, nargs="+", type=finite_float, metavar=metavar, required=required,
                   action=_Once, help=help)


def _json_option(p, help="print JSON (full precision)"):  # noqa: A002
    p.add_argument("--json", action=_OnceFlag, help=help)


_JOINTS = "one per joint of the robot, degrees (revolute) or mm (prismatic)"
_LENGTHS = "one per length of the robot file, in its order, mm"


def _pose_options(p, errors: bool = True):
    _robot_option(p)
    _numbers(p, "--q", "Q", f"joint values q1..qn, {_JOINTS}", required=True)
    _numbers(p, "--l", "MM", f"nominal lengths, {_LENGTHS} (default: the file's)")
    if errors:
        _numbers(p, "--dq", "DQ", f"joint errors dq1..dqn, {_JOINTS} (default 0)")
        _numbers(p, "--dl", "MM", f"length errors, {_LENGTHS} (default 0)")


def _count(option: str, values, scheme, what: str):
    """``values`` (a list, or None for zeros) checked to be one per joint or per length."""
    if what == "joints":
        n = scheme.n_joints
        names = f"q1..q{n}" if option == "--q" else f"dq1..dq{n}"
    else:
        n = len(scheme.lengths)
        prefix = "d" if option == "--dl" else ""
        names = ", ".join(prefix + name for name in scheme.lengths)
    if values is None:
        return [0.0] * n
    if len(values) != n:
        raise UsageError(f"{option}: expected {n} values ({names}) for {scheme.name}, "
                         f"got {len(values)}")
    return list(values)


def _joints(option: str, values, scheme):
    return _count(option, values, scheme, "joints")


def _lengths(args, scheme) -> list[float]:
    if args.l is None:
        return list(scheme.nominal_lengths)
    lengths = _count("--l", args.l, scheme, "lengths")
    bad = [f"{name}={v:g}" for name, v in zip(scheme.lengths, lengths, strict=True) if v <= 0]
    if bad:
        raise UsageError(f"--l: expected positive lengths, got {', '.join(bad)}")
    return lengths


def _joint_key(scheme, name: str) -> str:
    """The JSON key of joint values: ``q_deg`` when every joint turns (as for the FANUC), else
    plain ``q`` beside a ``joint_units`` list."""
    return name + ("_deg" if all(u == "deg" for u in scheme.joint_units) else "")


def _joint_inputs(scheme, **values) -> dict:
    out = {_joint_key(scheme, k): v for k, v in values.items()}
    if not all(u == "deg" for u in scheme.joint_units):
        out["joint_units"] = list(scheme.joint_units)
    return out


# --- the calls into the package: edge units -> radians and mm here, once -----------------------

def _compare(scheme, q_edge, l_mm, dq_edge, dl_mm):
    from course_kin.chain import joints_from_edge
    from course_kin.comparison import compare

    return compare(scheme, joints_from_edge(scheme, q_edge), l_mm,
                   joints_from_edge(scheme, dq_edge), dl_mm)


def _sensitivity(scheme, q_edge, l_mm):
    """``(names, units, J_p, J_w, ranking)`` in edge units (mm/deg, mm/mm, deg/deg, deg/mm)."""
    from course_kin.chain import joints_from_edge
    from course_kin.sensitivity import (
        error_jacobians_deg,
        parameter_names,
        parameter_units_deg,
        ranking_deg,
    )

    q = joints_from_edge(scheme, q_edge)
    Jp, Jw = error_jacobians_deg(scheme, q, l_mm)
    return (parameter_names(scheme), parameter_units_deg(scheme), Jp, Jw,
            ranking_deg(scheme, q, l_mm))


def _tolerance(scheme, q_edge, l_mm, tol_dq_edge, tol_dl_mm, samples, seed, distribution):
    """The Monte Carlo and the first-order prediction (a ``ToleranceAnalysis``);
    ``tol_dq_edge`` one value per joint (deg or mm)."""
    from course_kin.chain import joints_from_edge
    from course_kin.linear_tolerance import analyse

    return analyse(scheme, joints_from_edge(scheme, q_edge), joints_from_edge(scheme, tol_dq_edge),
                   tol_dl_mm, l=l_mm, samples=samples, seed=seed, distribution=distribution)


# --- the subcommands ---------------------------------------------------------------------------

def _comparison_report(case, inputs: dict, as_json: bool, n_frames: int = 6) -> str:
    import numpy as np

    from course_kin.reports import comparison_record, comparison_table

    if not (np.all(np.isfinite(case.nominal)) and np.all(np.isfinite(case.real))):
        raise UsageError("the pose: expected finite numbers, got an overflow to infinity "
                         "(the values given are far too large)")
    if as_json:
        return json.dumps(comparison_record(case, inputs), allow_nan=False)
    return comparison_table(case, inputs, frame=n_frames).rstrip("\n")


def cmd_paper(args) -> str:
    from course_kin.chain import preset
    from course_kin.comparison import preset_case

    scheme = _robot()
    paper = preset(scheme, "paper")
    inputs = {
        "q_deg": list(paper.q),
        "l_mm": list(scheme.nominal_lengths),
        "dq_deg": list(paper.dq),
        "dl_mm": list(paper.dl),
    }
    return _comparison_report(preset_case(scheme, "paper"), inputs, args.json)


def cmd_pose(args) -> str:
    scheme = _robot(args)
    q = _joints("--q", args.q, scheme)
    lengths = _lengths(args, scheme)
    dq = _joints("--dq", args.dq, scheme)
    dl = _count("--dl", args.dl, scheme, "lengths")
    case = _compare(scheme, q, lengths, dq, dl)
    inputs = {**_joint_inputs(scheme, q=q), "l_mm": lengths}
    inputs.update({_joint_key(scheme, "dq"): dq, "dl_mm": dl})
    return _comparison_report(case, inputs, args.json, scheme.n_frames)


def _derive_options(p):
    _robot_option(p)
    p.add_argument("--errors", action=_OnceFlag, help="with the error symbols dq, dl")
    p.add_argument("--frame", type=_integer_in(1, None, "a frame number 1..n"), default=None,
                   action=_Once, metavar="N",
                   help="frame N, 1..n, n the robot's number of links (default n, the last; "
                        "6 for the FANUC)")
    p.add_argument("--format", type=one_of("paper", "latex", "sympy"), default="paper",
                   action=_Once, metavar="{paper,latex,sympy}",
                   help="paper: c()/s() notation; latex; sympy: one line sympify reads back")


def cmd_derive(args) -> str:
    scheme = _robot(args)
    n = scheme.n_frames
    frame = n if args.frame is None else args.frame
    if frame > n:
        raise UsageError(f"--frame: expected 1..{n} (the frames of {scheme.name}), got {frame}")

    import sympy

    from course_kin.perturbation import derive
    from course_kin.printing import latex, paper_str

    T = derive(scheme, errors=args.errors)[frame - 1]
    if args.format == "sympy":
        return "Matrix(" + sympy.sstr(sympy.Matrix(T).tolist()) + ")"
    if args.format == "latex":
        return latex(sympy.Matrix(T))
    kind = "with errors" if args.errors else "nominal"
    return f"T{frame}0 = 0_{frame}T ({kind}):\n" + paper_str(sympy.Matrix(T))


def cmd_sensitivity(args) -> str:
    from course_kin.reports import sensitivity_record, sensitivity_table

    scheme = _robot(args)
    q = _joints("--q", args.q, scheme)
    lengths = _lengths(args, scheme)
    names, units, Jp, Jw, ranked = _sensitivity(scheme, q, lengths)
    if args.json:
        return json.dumps(sensitivity_record(names, units, Jp, Jw, ranked,
                                             {**_joint_inputs(scheme, q=q), "l_mm": lengths}))
    return sensitivity_table(q, names, Jp, Jw, ranked, joint_units=scheme.joint_units)


def _tolerance_options(p):
    p.add_argument("--tol-dq", nargs="+", type=finite_float, metavar="DQ", required=True,
                   action=_Once,
                   help="tolerance on the joints dq1..dqn, degrees (revolute) or mm (prismatic): "
                        "1 value for all or one per joint; 0 to "
                        f"{MAX_TOL_DQ_DEG:g} deg or {MAX_TOL_DQ_MM:g} mm (beyond, the linear "
                        "columns, the first-order model, can be off by more than 15 %%)")
    p.add_argument("--tol-dl", nargs="+", type=finite_float, metavar="MM", required=True,
                   action=_Once,
                   help="tolerance on the lengths, mm: 1 value for all or one per length of the "
                        "robot; each at least 0 and below its nominal length (the band must "
                        "leave every length positive)")
    p.add_argument("--samples", type=_integer_in(1, 100_000_000, "an integer in 1..1e8"),
                   default=100_000, metavar="N", action=_Once,
                   help="number of Monte Carlo samples, at most 1e8 (default 100000)")
    p.add_argument("--seed", type=non_negative_int, default=0, metavar="S", action=_Once,
                   help="seed of the random generator (default 0)")
    p.add_argument("--distribution", type=one_of("uniform", "normal"), default="uniform",
                   metavar="{uniform,normal}", action=_Once,
                   help="uniform: each error uniform in [-tol, +tol] (default); normal: centred "
                        "normal with sigma = tol/3 (the band is the 3-sigma band)")


def _tolerance_counts(option: str, values: list[float], count: int) -> list[float]:
    """1 value (for all) or ``count``, none negative; returned as ``count`` values."""
    if len(values) not in (1, count):
        raise UsageError(f"{option}: expected 1 value (for all) or {count}, got {len(values)}")
    if any(v < 0 for v in values):
        bad = ", ".join(f"{v:g}" for v in values if v < 0)
        raise UsageError(f"{option}: expected non-negative tolerances, got {bad}")
    return list(values) * count if len(values) == 1 else list(values)


def _joint_tolerances(values: list[float], scheme) -> list[float]:
    """--tol-dq: each within the first-order model's range for its kind (deg or mm)."""
    full = _tolerance_counts("--tol-dq", values, scheme.n_joints)
    for unit, maximum in (("deg", MAX_TOL_DQ_DEG), ("mm", MAX_TOL_DQ_MM)):
        mine = [t for t, u in zip(full, scheme.joint_units, strict=True) if u == unit]
        if mine and max(mine) > maximum:
            where = " on a prismatic joint" if unit == "mm" else ""
            raise UsageError(f"--tol-dq: expected at most {maximum:g} {unit}{where} (the "
                             f"first-order model's range), got {max(mine):g}")
    return full


def _length_tolerances(values: list[float], scheme, lengths) -> list[float]:
    """--tol-dl: each below its nominal length."""
    full = _tolerance_counts("--tol-dl", values, len(scheme.lengths))
    bad = [f"{t:g} for {name}={m:g}"
           for name, t, m in zip(scheme.lengths, full, lengths, strict=True) if t >= m]
    if bad:
        raise UsageError("--tol-dl: expected tolerances below the nominal lengths, got "
                         + ", ".join(bad))
    return full


def cmd_tolerance(args) -> str:
    from course_kin.reports import tolerance_record, tolerance_table

    scheme = _robot(args)
    q = _joints("--q", args.q, scheme)
    lengths = _lengths(args, scheme)
    tol_dq = _joint_tolerances(args.tol_dq, scheme)
    tol_dl = _length_tolerances(args.tol_dl, scheme, lengths)
    result = _tolerance(scheme, q, lengths, tol_dq, tol_dl, args.samples, args.seed,
                        args.distribution)
    inputs = {**_joint_inputs(scheme, q=q), "l_mm": lengths,
              _joint_key(scheme, "tol_dq"): args.tol_dq, "tol_dl_mm": args.tol_dl}
    if args.json:
        return json.dumps(tolerance_record(result, inputs))
    return tolerance_table(result, q, args.seed, joint_units=scheme.joint_units)


# --- calibration: identify, simulate a campaign, compensate -------------------------------------

def _calibrate_options(p):
    _robot_option(p)
    p.add_argument("file", metavar="FILE.csv",
                   help="measurements: columns q1..qn (one per joint of the robot, deg for a "
                        "revolute joint, mm for a prismatic one), x, y, z (mm), optionally all "
                        "nine r11..r33 (the measured rotation, row-major), in any order")
    p.add_argument("--positions-only", action=_OnceFlag,
                   help="ignore measured orientations (identify from positions alone)")


def cmd_calibrate(args) -> str:
    from course_kin.calibration import identify, minimum_poses
    from course_kin.measurements import read_measurements

    scheme = _robot(args)
    with user_input():   # the fewest poses of all (with orientations); checked again below
        measured = read_measurements(args.file, scheme, min_poses=minimum_poses(scheme, True))
    orientation = measured.rotation is not None and not args.positions_only
    need = minimum_poses(scheme, orientation)
    if len(measured) < need:
        raise UsageError(f"{args.file}: expected at least {need} poses to identify "
                         f"{scheme.n_errors} errors, got {len(measured)}")
    result = identify(scheme, measured, orientation=orientation)
    if args.json:
        return json.dumps(result.as_dict(), allow_nan=False)
    return result.table()


def _simulate_options(p):
    _robot_option(p)
    _numbers(p, "--dq", "DQ", f"the hidden joint errors dq1..dqn, {_JOINTS} (default 0)")
    _numbers(p, "--dl", "MM", f"the hidden length errors, {_LENGTHS} (default 0)")
    p.add_argument("--poses", type=_integer_in(1, 1_000_000, "an integer in 1..1000000"),
                   default=40, metavar="N", action=_Once,
                   help="number of random poses, each revolute joint uniform in -180..180 deg, "
                        "each prismatic one in -100..100 mm (default 40)")
    p.add_argument("--noise", type=finite_float, default=0.0, metavar="MM", action=_Once,
                   help="standard deviation of the position noise, mm (default 0)")
    p.add_argument("--noise-deg", type=finite_float, default=0.0, metavar="DEG", action=_Once,
                   help="standard deviation of the orientation noise per axis, deg (default 0; "
                        "with --orientation)")
    p.add_argument("--orientation", action=_OnceFlag,
                   help="also write the measured rotations r11..r33")
    p.add_argument("--seed", type=non_negative_int, default=0, metavar="S", action=_Once,
                   help="seed of the random generator (default 0)")
    p.add_argument("-o", "--output", required=True, metavar="FILE.csv", action=_Once,
                   help="the CSV file to write (refused if it exists, unless --force)")
    p.add_argument("--force", action=_OnceFlag, help="overwrite FILE.csv if it exists")


def cmd_simulate(args) -> str:
    from course_kin.calibration import simulate
    from course_kin.chain import joints_from_edge
    from course_kin.measurements import write_measurements

    for option, value in (("--noise", args.noise), ("--noise-deg", args.noise_deg)):
        if value < 0:
            raise UsageError(f"{option}: expected a non-negative number, got {value:g}")
    if args.noise_deg and not args.orientation:
        raise UsageError("--noise-deg: expected --orientation as well (without it no "
                         "orientation is written), got --noise-deg alone")
    scheme = _robot(args)
    dq = _joints("--dq", args.dq, scheme)
    dl = _count("--dl", args.dl, scheme, "lengths")
    path = Path(args.output)
    if path.exists() and not args.force:
        raise UsageError(f"-o: expected a new file (or --force to overwrite), got {str(path)!r}, "
                         "which exists")
    campaign = simulate(scheme, joints_from_edge(scheme, dq), dl, poses=args.poses,
                        noise_mm=args.noise, noise_deg=args.noise_deg,
                        orientation=args.orientation, seed=args.seed)
    try:
        write_measurements(path, scheme, campaign)
    except OSError as exc:
        raise UsageError(f"-o: expected a writable file, got {str(path)!r} "
                         f"({exc.strerror or exc})") from None
    kind = "positions and orientations" if args.orientation else "positions"
    return f"wrote {len(campaign)} poses ({kind}) to {path}"


def _compensate_options(p):
    _robot_option(p)
    _numbers(p, "--q", "Q", f"the program pose q1..qn, {_JOINTS}", required=True)
    _numbers(p, "--dq", "DQ", f"the robot's joint errors dq1..dqn, {_JOINTS}", required=True)
    _numbers(p, "--dl", "MM", f"the robot's length errors, {_LENGTHS}", required=True)


def cmd_compensate(args) -> str:
    from course_kin.chain import joints_from_edge
    from course_kin.compensation import compensate

    scheme = _robot(args)
    q = _joints("--q", args.q, scheme)
    dq = _joints("--dq", args.dq, scheme)
    dl = _count("--dl", args.dl, scheme, "lengths")
    result = compensate(scheme, joints_from_edge(scheme, q), joints_from_edge(scheme, dq), dl)
    if args.json:
        return json.dumps(result.as_dict(), allow_nan=False)
    return result.table()


# --- grading --------------------------------------------------------------------------------------

def _grade_options(p):
    p.add_argument("dirs", nargs="+", metavar="DIR",
                   help="one folder per student, named after the student, holding their notebooks")
    p.add_argument("--out", required=True, metavar="FILE.csv", action=_Once,
                   help="the grades, one row per student, notebook and exercise "
                        "(refused if it exists, unless --force)")
    p.add_argument("--timeout", type=finite_float, default=30.0, metavar="S", action=_Once,
                   help="seconds a cell may run (default 30; an endless loop is stopped)")
    p.add_argument("--notebook-limit", type=finite_float, default=300.0, metavar="S",
                   action=_Once, help="seconds a notebook may run in all (default 300)")
    p.add_argument("--course", metavar="DIR", action=_Once,
                   help="the course's own notebooks, whose check cells are put back (default: "
                        "the notebooks/ folder of this repository)")
    p.add_argument("--force", action=_OnceFlag, help="overwrite FILE.csv if it exists")


def cmd_grade(args) -> str:
    from course_kin import grading

    for option, value in (("--timeout", args.timeout), ("--notebook-limit", args.notebook_limit)):
        if value <= 0:
            raise UsageError(f"{option}: expected a positive number of seconds, got {value:g}")
    course = Path(args.course) if args.course else grading.COURSE
    if not course.is_dir():
        raise UsageError(f"--course: expected the folder of the course's notebooks, got "
                         f"{str(course)!r}, which is not a folder")
    out = Path(args.out)
    if out.exists() and not args.force:
        raise UsageError(f"--out: expected a new file (or --force to overwrite), got "
                         f"{str(out)!r}, which exists")
    if not out.parent.is_dir():
        raise UsageError(f"--out: expected a file in an existing folder, got {str(out)!r}")
    with user_input():   # only the folders and options are checked before the first kernel
        rows = grading.grade(args.dirs, out, args.timeout, args.notebook_limit, course=course)
    return grading.summary_table(rows) + f"\n{len(rows)} rows in {out}"


@dataclass(frozen=True)
class Subcommand:
    """One subcommand: its name, one line of help, what runs it, the functions that add its
    options (in order; shared ones such as :func:`_pose_options` and :func:`_json_option`), and
    an example for the main help."""

    name: str
    help: str
    run: Callable[[argparse.Namespace], str]
    options: tuple[Callable[[argparse.ArgumentParser], None], ...] = ()
    example: str = ""


_NO_ERRORS = partial(_pose_options, errors=False)

#: Every subcommand, in the order of the help; the help and the error listing come from here.
SUBCOMMANDS = (
    Subcommand("paper", "the paper's case: nominal, real and their difference", cmd_paper,
               (_json_option,), "paper"),
    Subcommand("pose", "nominal vs real end-effector pose for any joint values", cmd_pose,
               (_pose_options, _json_option),
               "pose --q 45 12 22.5 -15 90 --dq 0.35 0 0 0 0 --json\n"
               f"  {PROG} pose --robot puma560 --q 0 90 -90 0 0 0"),
    Subcommand("derive", "the symbolic situation matrix 0_NT", cmd_derive, (_derive_options,),
               "derive --errors --frame 3 --format latex"),
    Subcommand("sensitivity", "first-order effect of each error on the tool (Jacobians, ranked)",
               cmd_sensitivity,
               (_NO_ERRORS, partial(_json_option, help="print JSON: parameters, 3 x k "
                                    "position_jacobian (mm/deg, mm/mm) and orientation_jacobian "
                                    "(deg/deg, deg/mm), k errors (10 for the FANUC)"))),
    Subcommand("tolerance", "Monte Carlo of the tool error for tolerance bands", cmd_tolerance,
               (_NO_ERRORS, _tolerance_options,
                partial(_json_option, help="print JSON: position_error_mm and "
                        "orientation_error_deg, each {mean, std, p95, max, rms} of the norms, "
                        "samples, and the linear prediction")),
               "tolerance --q 45 12 22.5 -15 90 --tol-dq 0.05 --tol-dl 0.1"),
    Subcommand("calibrate", "identify the errors dq, dl from measured tool poses (CSV)",
               cmd_calibrate,
               (_calibrate_options, partial(_json_option, help="print JSON: parameters, units, "
                "identifiable, estimate and std_error (null where unidentifiable), "
                "singular_values, condition_number, rms_residual_mm {before, after}, poses"))),
    Subcommand("simulate", "a simulated measurement campaign with hidden errors, to CSV",
               cmd_simulate, (_simulate_options,),
               "simulate --dq 0.3 -0.2 0.1 0.2 0.4 --dl 0.5 -0.3 0.2 0.1 -0.4 --noise 0.005 "
               "-o campaign.csv"),
    Subcommand("compensate", "the corrected joint command that cancels known errors",
               cmd_compensate,
               (_compensate_options, partial(_json_option, help="print JSON: command_deg, "
                "position_error_mm and orientation_error_deg, each {before, after}")),
               "compensate --q 45 12 22.5 -15 90 --dq 0.35 0.151 0.255 0.009 0.425 "
               "--dl 0.5 0.3 0.4 0.2 0.1"),
    Subcommand("grade", "grade students' notebook folders with the course's own checks (CSV)",
               cmd_grade, (_grade_options,), "grade submissions/* --out grades.csv"),
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``course-kin`` and its subcommands (from :data:`SUBCOMMANDS`)."""
    examples = "".join(f"  {PROG} {s.example}\n" for s in SUBCOMMANDS if s.example)
    parser = _Parser(
        prog=PROG,
        description="The geometric model of a serial robot and its errors: the paper's FANUC LR "
                    "Mate 100iB by default, any robot file with --robot.",
        epilog="Joint values are in degrees (revolute) or mm (prismatic), lengths in mm, one "
               "value per\njoint or length of the robot.\nShipped robots (--robot NAME): "
               f"{_shipped()}.\nExamples:\n" + examples
        + f"Run '{PROG} SUBCOMMAND --help' for the options of each.\n"
        f"Bad input: '{PROG}: error: ...' and exit status 2. An internal error is a bug:\n"
        "exit status 1; set COURSE_KIN_TRACEBACK=1 to see its traceback.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND", parser_class=_Parser)
    for s in SUBCOMMANDS:
        p = sub.add_parser(s.name, help=s.help, description=s.help)
        for add_options in s.options:
            add_options(p)
        p.set_defaults(run=s.run)
    return parser


def _write(text: str) -> None:
    """Print ``text`` and flush, so that a full disk or a closed stdout is seen here."""
    if sys.stdout is None:   # Python sets it to None when started with stdout closed
        raise OutputError("standard output is closed")
    try:
        sys.stdout.write(text + "\n")
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except (OSError, ValueError) as exc:   # ValueError: "I/O operation on closed file"
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise OutputError(reason) from None


def _silence_stdout() -> None:
    """After a failed write, point the real stdout at /dev/null, so that Python's own flush at
    exit does not fail again (a second message, exit status 120). Only for the process's own
    stdout, never for a notebook's or a test's replacement."""
    if sys.stdout is not None and sys.stdout is sys.__stdout__:
        with contextlib.suppress(OSError, ValueError):
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            os.close(devnull)


def _fail(message: str, status: int) -> int:
    print(f"{PROG}: {message}", file=sys.stderr)
    return status


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``course-kin``; returns the exit status (0 ok, 2 bad input, 1 otherwise)."""
    try:
        args = build_parser().parse_args(argv)
        if args.command is None:
            raise UsageError("SUBCOMMAND: expected one of "
                             + ", ".join(s.name for s in SUBCOMMANDS) + ", got none")
        _write(args.run(args))
    except UsageError as exc:
        return _fail(f"error: {exc}", 2)
    except OutputError as exc:
        _silence_stdout()
        return _fail(f"error: cannot write the output: {exc}", 1)
    except BrokenPipeError:   # the reader stopped (`| head -1`): nothing to say
        _silence_stdout()
        return 0
    except MemoryError:
        return _fail("error: not enough memory for this computation", 1)
    except KeyboardInterrupt:
        return _fail("interrupted", 130)
    except Exception as exc:
        if os.environ.get("COURSE_KIN_TRACEBACK"):
            raise
        text = f"{type(exc).__name__}: {exc}".splitlines()[0]
        return _fail(f"internal error (a bug, please report it): {text}", 1)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
