"""The analysis commands: ``sensitivity`` (the error Jacobians) and ``tolerance`` (Monte Carlo and
its first-order prediction).
"""

from __future__ import annotations

import json

from course_kin.cli.common import (
    MAX_TOL_DQ_DEG,
    MAX_TOL_DQ_MM,
    chosen_robot,
    joint_inputs,
    joint_key,
    joint_values,
    length_values,
    with_legend,
)
from course_kin.cli.parsing import (
    Once,
    UsageError,
    finite_float,
    integer_in,
    non_negative_int,
    one_of,
)


def _sensitivity(scheme, q_edge, l_mm):
    """``(names, units, J_p, J_w, ranking)`` in edge units (mm/deg, mm/mm, deg/deg, deg/mm)."""
    from course_kin.analysis.sensitivity import (
        error_jacobians_per_deg,
        parameter_names,
        parameter_units_deg,
        ranking_per_deg,
    )
    from course_kin.model.scheme import joints_from_edge

    q = joints_from_edge(scheme, q_edge)
    Jp, Jw = error_jacobians_per_deg(scheme, q, l_mm)
    return (parameter_names(scheme), parameter_units_deg(scheme), Jp, Jw,
            ranking_per_deg(scheme, q, l_mm))


def _tolerance(scheme, q_edge, l_mm, tol_dq_edge, tol_dl_mm, samples, seed, distribution):
    """The Monte Carlo and the first-order prediction (a ``ToleranceAnalysis``);
    ``tol_dq_edge`` one value per joint (deg or mm)."""
    from course_kin.analysis.linear_tolerance import analyse
    from course_kin.model.scheme import joints_from_edge

    return analyse(scheme, joints_from_edge(scheme, q_edge), joints_from_edge(scheme, tol_dq_edge),
                   tol_dl_mm, l=l_mm, samples=samples, seed=seed, distribution=distribution)


# --- the subcommands ---------------------------------------------------------------------------

def cmd_sensitivity(args) -> str:
    from course_kin.teaching.tables import sensitivity_record, sensitivity_table

    scheme = chosen_robot(args)
    q = joint_values("--q", args.q, scheme)
    lengths = length_values(args, scheme)
    names, units, Jp, Jw, ranked = _sensitivity(scheme, q, lengths)
    if args.json:
        return json.dumps(sensitivity_record(names, units, Jp, Jw, ranked,
                                             {**joint_inputs(scheme, q=q), "l_mm": lengths}))
    return with_legend(sensitivity_table(q, names, Jp, Jw, ranked,
                                         joint_units=scheme.joint_units), scheme)


def tolerance_options(p):
    p.add_argument("--tol-dq", nargs="+", type=finite_float, metavar="DQ", required=True,
                   action=Once,
                   help="tolerance on the joints dq1..dqn, degrees (revolute) or mm (prismatic): "
                        "1 value for all or one per joint; 0 to "
                        f"{MAX_TOL_DQ_DEG:g} deg or {MAX_TOL_DQ_MM:g} mm (beyond, the linear "
                        "columns, the first-order model, can be off by more than 15 %%)")
    p.add_argument("--tol-dl", nargs="+", type=finite_float, metavar="MM", required=True,
                   action=Once,
                   help="tolerance on the lengths, mm: 1 value for all or one per length of the "
                        "robot; each 0, or positive and below the size |l| of its nominal "
                        "length (an offset may be negative: the band must leave it on its "
                        "side of zero)")
    p.add_argument("--samples", type=integer_in(1, 100_000_000, "an integer in 1..1e8"),
                   default=100_000, metavar="N", action=Once,
                   help="number of Monte Carlo samples, at most 1e8 (default 100000)")
    p.add_argument("--seed", type=non_negative_int, default=0, metavar="S", action=Once,
                   help="seed of the random generator (default 0)")
    p.add_argument("--distribution", type=one_of("uniform", "normal"), default="uniform",
                   metavar="{uniform,normal}", action=Once,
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
    """--tol-dl: each 0 (always valid) or below the size of its nominal length, whose sign it
    keeps (a URDF's offsets are signed: l4y = -119.7 mm takes a band up to 119.7 mm)."""
    full = _tolerance_counts("--tol-dl", values, len(scheme.lengths))
    bad = [f"{t:g} for {name}={m:g}"
           for name, t, m in zip(scheme.lengths, full, lengths, strict=True)
           if t != 0 and not t < abs(m)]
    if bad:
        raise UsageError("--tol-dl: expected each tolerance 0 or below the size |l| of its "
                         "length (the band keeps the length's sign), got " + ", ".join(bad))
    return full


def cmd_tolerance(args) -> str:
    from course_kin.teaching.tables import tolerance_record, tolerance_table

    scheme = chosen_robot(args)
    q = joint_values("--q", args.q, scheme)
    lengths = length_values(args, scheme)
    tol_dq = _joint_tolerances(args.tol_dq, scheme)
    tol_dl = _length_tolerances(args.tol_dl, scheme, lengths)
    result = _tolerance(scheme, q, lengths, tol_dq, tol_dl, args.samples, args.seed,
                        args.distribution)
    inputs = {**joint_inputs(scheme, q=q), "l_mm": lengths,
              joint_key(scheme, "tol_dq"): args.tol_dq, "tol_dl_mm": args.tol_dl}
    if args.json:
        return json.dumps(tolerance_record(result, inputs))
    return with_legend(tolerance_table(result, q, args.seed, joint_units=scheme.joint_units),
                       scheme)


# --- calibration: identify, simulate a campaign, compensate -------------------------------------
