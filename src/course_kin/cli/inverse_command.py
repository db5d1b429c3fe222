"""The ``ik`` command: every joint solution for a tool pose (the inverse geometric model), one
pose (``--x --y --z --rz --rx --ry``) or a CSV file of poses (``--program``).

The name ``ik`` because ``inverse`` already names the inverse of a situation matrix in the
package. The FANUC (and every robot file of its shape) gets its closed form, every other robot
the numerical search (:mod:`course_kin.analysis.inverse`). A typed pose's wrist may lie up to
:data:`PLANE_TOL_MM` off the arm's plane (the residual column shows what is left).
"""

from __future__ import annotations

import json

from course_kin.cli.common import (
    chosen_robot,
    length_values,
    numbers_option,
    robot_option,
    user_input,
)
from course_kin.cli.parsing import Once, UsageError, finite_float

_POSE = ("x", "y", "z", "rz", "rx", "ry")
#: How far off the arm's plane (mm) a typed pose's wrist may be: poses printed to 4 decimals.
PLANE_TOL_MM = 1e-3


def ik_options(p):
    robot_option(p)
    for name, words in (("x", "mm"), ("y", "mm"), ("z", "mm")):
        p.add_argument(f"--{name}", type=finite_float, metavar="MM", action=Once,
                       help=f"the tool point's {name}, {words}")
    for name in ("rz", "rx", "ry"):
        p.add_argument(f"--{name}", type=finite_float, metavar="DEG", action=Once,
                       help="the tool's orientation R = Rz(rz) Rx(rx) Ry(ry), degrees (the "
                            "FANUC's own angles: q1, q2 + q3 + q4, q5)")
    p.add_argument("--program", metavar="POSES.csv", action=Once,
                   help="poses instead: columns x, y, z, rz, rx, ry (mm, deg), one a row")
    numbers_option(p, "--l", "MM", "nominal lengths, one per length of the robot file, mm "
                             "(default: the file's)")


def _single(args):
    from course_kin.analysis.inverse import target

    missing = [f"--{k}" for k in _POSE if getattr(args, k) is None]
    if missing:
        raise UsageError(f"{', '.join(missing)}: expected the whole pose --x --y --z --rz --rx "
                         f"--ry (mm, deg) or --program FILE.csv, got no {', '.join(missing)}")
    return target(*(getattr(args, k) for k in _POSE))[None]


def cmd_ik(args) -> str:
    from course_kin.analysis.inverse import (
        every_solution,
        read_targets,
        solutions_record,
        solutions_table,
    )

    scheme = chosen_robot(args)
    lengths = length_values(args, scheme)
    given = [f"--{k}" for k in _POSE if getattr(args, k) is not None]
    if args.program and given:
        raise UsageError(f"--program, {given[0]}: expected a pose or --program, not both")
    if args.program:
        with user_input():
            targets = read_targets(args.program)
    else:
        targets = _single(args)
    results = [every_solution(scheme, T, lengths, plane_tol_mm=PLANE_TOL_MM) for T in targets]
    if scheme.coupling is not None:   # the commands in the controller's readings
        from dataclasses import replace

        from course_kin.model.coupling import joints_to_readings

        results = [replace(r, solutions=joints_to_readings(scheme, r.solutions))
                   if len(r.solutions) else r for r in results]
    if args.json:
        records = [solutions_record(r) for r in results]
        return json.dumps(records if args.program else records[0], allow_nan=False)
    if not args.program:
        return solutions_table(results[0])
    return "\n".join(f"pose {i + 1}: " + solutions_table(r) for i, r in enumerate(results))
