"""The calibration commands: ``simulate`` (a measurement campaign), ``calibrate`` (identify the
errors) and ``compensate`` (the corrected joint command).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from course_kin.cli.common import (
    _JOINTS,
    _LENGTHS,
    _count,
    _joints,
    _numbers,
    _robot,
    _robot_option,
    user_input,
)
from course_kin.cli.parsing import (
    UsageError,
    _integer_in,
    _Once,
    _OnceFlag,
    finite_float,
    non_negative_int,
)


def _positive(flag):
    def parse(text):
        value = finite_float(text)
        if not value > 0:
            raise UsageError(f"{flag}: expected a number > 0, got {text}")
        return value
    return parse


def _calibrate_options(p):
    _robot_option(p)
    p.add_argument("file", metavar="FILE.csv",
                   help="measurements: columns q1..qn (one per joint of the robot, deg for a "
                        "revolute joint, mm for a prismatic one), x, y, z (mm), optionally all "
                        "nine r11..r33 (the measured rotation, row-major), in any order")
    p.add_argument("--positions-only", action=_OnceFlag,
                   help="ignore measured orientations (identify from positions alone)")
    p.add_argument("--base", action=_OnceFlag,
                   help="also identify the measuring frame (6 parameters: where the robot's "
                        "base is in the tracker's frame), started from a point-set registration")
    p.add_argument("--tool", action=_OnceFlag,
                   help="also identify the measured point's offset from the tool frame "
                        "(3 parameters, mm: a reflector that is not the tool point)")
    p.add_argument("--robust", action=_OnceFlag,
                   help="a robust (soft-L1) loss scaled by the noise: gross outliers are named "
                        "and left out of the final fit")
    p.add_argument("--validate", metavar="FILE.csv", action=_Once,
                   help="fresh poses (same columns) to predict with the identified model: "
                        "RMS and largest distance, mm")
    p.add_argument("--noise-mm", type=_positive("--noise-mm"), metavar="MM", action=_Once,
                   help="position noise per coordinate, mm (default: estimated from the "
                        "residuals); weights the residuals and fixes the standard errors")
    p.add_argument("--noise-deg", type=_positive("--noise-deg"), metavar="DEG", action=_Once,
                   help="orientation noise per axis, deg (default: estimated from the "
                        "residuals)")


def cmd_calibrate(args) -> str:

    from course_kin.analysis.calibration import (
        check_campaign,
        identify,
        minimum_poses,
        validate,
    )
    from course_kin.analysis.calibration.campaigns import Measurements, read_measurements

    scheme = _robot(args)
    with user_input():   # the fewest poses of all (with orientations); checked again below
        measured = read_measurements(args.file, scheme, min_poses=minimum_poses(scheme, True))
        orientation = measured.rotation is not None and not args.positions_only
        if not orientation and measured.rotation is not None:
            measured = Measurements(measured.q, measured.position)
        if args.noise_deg is not None and not orientation:
            raise UsageError("--noise-deg: expected measured rotations (r11..r33) in "
                             f"{args.file}, got positions only")
        try:
            check_campaign(scheme, measured, orientation, args.base, args.tool)
        except ValueError as exc:
            raise UsageError(f"{args.file}: {exc}") from None
        fresh = (read_measurements(args.validate, scheme, min_poses=1)
                 if args.validate else None)
    result = identify(scheme, measured, orientation=orientation, base=args.base,
                      tool=args.tool, robust=args.robust, noise_mm=args.noise_mm,
                      noise_deg=args.noise_deg)
    record = result.as_dict()
    text = result.table()
    if fresh is not None:
        record["validation"] = validate(scheme, result, fresh)
        v = record["validation"]
        text += (f"\nvalidation on {v['poses']} fresh poses: RMS {v['rms_mm']:.4f} mm, "
                 f"largest {v['max_mm']:.4f} mm")
    for warning in result.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if args.json:
        return json.dumps(record, allow_nan=False)
    return text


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
    from course_kin.analysis.calibration.campaigns import write_measurements
    from course_kin.analysis.calibration.design import simulate
    from course_kin.model.scheme import joints_from_edge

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
    _numbers(p, "--q", "Q", f"the program pose q1..qn, {_JOINTS} (or --program)")
    p.add_argument("--program", metavar="PROG.csv", action=_Once,
                   help="a whole program: columns q1..qn, one pose a row (deg for a revolute "
                        "joint, mm for a prismatic one); written corrected to -o")
    p.add_argument("-o", "--output", metavar="FILE.csv", action=_Once,
                   help="with --program: the corrected program (q1..qn, position_error_mm, "
                        "orientation_error_deg, exact, within_limits), refused if it exists "
                        "unless --force")
    p.add_argument("--force", action=_OnceFlag, help="overwrite FILE.csv if it exists")
    _numbers(p, "--dq", "DQ", f"the robot's joint errors dq1..dqn, {_JOINTS}", required=True)
    _numbers(p, "--dl", "MM", f"the robot's length errors, {_LENGTHS}", required=True)


def _compensate_program(args, scheme, dq, dl) -> str:
    from course_kin.analysis.compensation import compensate
    from course_kin.analysis.program import read_program, write_program
    from course_kin.model.scheme import joints_from_edge

    if not args.output:
        raise UsageError("-o: expected the file to write the corrected program to, got none")
    path = Path(args.output)
    if path.exists() and not args.force:
        raise UsageError(f"-o: expected a new file (or --force to overwrite), got {str(path)!r}, "
                         "which exists")
    with user_input():
        q = read_program(args.program, scheme)
    result = compensate(scheme, q, joints_from_edge(scheme, dq), dl)
    try:
        write_program(path, scheme, result)
    except OSError as exc:
        raise UsageError(f"-o: expected a writable file, got {str(path)!r} "
                         f"({exc.strerror or exc})") from None
    exact, inside = int(result.exact.sum()), int(result.within_limits.sum())
    summary = {"poses": len(q), "exact": exact, "within_limits": inside,
               "position_error_mm_max": float(result.position_error_after.max()),
               "orientation_error_deg_max": float(result.orientation_error_after_deg.max()),
               "output": str(path)}
    if args.json:
        return json.dumps(summary, allow_nan=False)
    return (f"wrote {len(q)} poses to {path}: {exact} exact, {len(q) - exact} without an exact "
            f"solution, {len(q) - inside} outside the joint limits; largest errors left "
            f"{summary['position_error_mm_max']:.3g} mm, "
            f"{summary['orientation_error_deg_max']:.3g} deg")


def cmd_compensate(args) -> str:
    from course_kin.analysis.compensation import compensate
    from course_kin.model.scheme import joints_from_edge

    scheme = _robot(args)
    dq = _joints("--dq", args.dq, scheme)
    dl = _count("--dl", args.dl, scheme, "lengths")
    if args.q is not None and args.program:
        raise UsageError("--q, --program: expected --q or --program, not both")
    if args.program:
        return _compensate_program(args, scheme, dq, dl)
    if args.q is None:
        raise UsageError("--q: expected a pose (or --program FILE.csv), got none")
    if args.output:
        raise UsageError("-o: expected --program with it, got a single pose (--q)")
    q = _joints("--q", args.q, scheme)
    result = compensate(scheme, joints_from_edge(scheme, q), joints_from_edge(scheme, dq), dl)
    if args.json:
        return json.dumps(result.as_dict(), allow_nan=False)
    return result.table()


# --- grading --------------------------------------------------------------------------------------
