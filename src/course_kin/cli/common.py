"""What every subcommand shares: the robot chosen once, the option builders, the counts and
units of joint and length values, and the boundary between a user's mistake and a bug.
"""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path

from course_kin.cli.parsing import (
    Once,
    OnceFlag,
    UsageError,
    finite_float,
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


def new_file(option: str, value, force: bool) -> Path:
    """The path of a file ``option`` is to write, refused in one line if it exists (unless
    ``force``)."""
    path = Path(value)
    if path.exists() and not force:
        raise UsageError(f"{option}: expected a new file (or --force to overwrite), got "
                         f"{str(path)!r}, which exists")
    return path


def new_file_in(option: str, value, force: bool) -> Path:
    """:func:`new_file`, its folder refused at once if it does not exist (for a command that
    works a long time before it writes: a class graded, a roster made)."""
    path = new_file(option, value, force)
    if not path.parent.is_dir():
        raise UsageError(f"{option}: expected a file in an existing folder, got {str(path)!r}")
    return path


def chosen_robot(args=None):
    """The kinematic scheme of ``--robot`` (a file or a shipped name; default the FANUC): the one
    place choosing the robot. A URDF takes ``--tip LINK`` (and maybe ``--root LINK``). A bad
    file is one line (a UsageError)."""
    from course_kin.model.robot_files import load_robot, robot_file, shipped_robots

    value = getattr(args, "robot", None) or DEFAULT_ROBOT
    tip, root = getattr(args, "tip", None), getattr(args, "root", None)
    path = Path(value)
    if path.suffix.lower() not in (".urdf", ".xacro"):
        for option, given in (("--tip", tip), ("--root", root)):
            if given is not None:
                raise UsageError(f"{option}: only for a URDF robot (--robot FILE.urdf), got "
                                 f"--robot {value!r}")
    with user_input():
        if value in shipped_robots():
            return load_robot(robot_file(value))
        if not path.exists() and path.suffix == ".urdf" and len(path.parts) == 1:
            with contextlib.suppress(ValueError):   # a URDF shipped with the package
                path = robot_file(value)
        if (not path.exists() and path.suffix not in (".toml", ".urdf")
                and len(path.parts) == 1):
            raise UsageError(f"--robot: expected a robot file (.toml or .urdf) or one of "
                             f"{shipped_names()}, got {value!r}")
        return load_telling(load_robot, path, tip, root)


def load_telling(load_robot, path, tip, root):
    """``load_robot(path, tip=tip, root=root)``, each of its warnings (a locked joint of a
    URDF) printed as one line on stderr."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scheme = load_robot(path, tip=tip, root=root)
    for warning in caught:
        print(f"{PROG}: warning: {warning.message}", file=sys.stderr)
    return scheme


# --- options, shared by the subcommands --------------------------------------------------------

def shipped_names() -> str:
    from course_kin.model.shipped_robots import shipped_robots, shipped_urdfs

    return ", ".join(shipped_robots() + shipped_urdfs())


def robot_option(p):
    p.add_argument("--robot", metavar="FILE", action=Once,
                   help=f"the robot: a robot file (TOML or URDF) or a shipped robot, one of "
                        f"{shipped_names()} (default {DEFAULT_ROBOT}, the paper's FANUC LR Mate "
                        "100iB)")
    p.add_argument("--tip", metavar="LINK", action=Once,
                   help="for a URDF: the chain's last link (may be left out when the tree has "
                        "one leaf)")
    p.add_argument("--root", metavar="LINK", action=Once,
                   help="for a URDF: the chain's first link (default: the top of the tree)")


def numbers_option(p, flag, metavar, help, required=False):  # noqa: A002
    p.add_argument(flag, nargs="+", type=finite_float, metavar=metavar, required=required,
                   action=Once, help=help)


def json_option(p, help="print JSON (full precision)"):  # noqa: A002
    p.add_argument("--json", action=OnceFlag, help=help)


JOINTS_HELP = "one per joint of the robot, degrees (revolute) or mm (prismatic)"
LENGTHS_HELP = "one per length of the robot file, in its order, mm"


def pose_options(p, errors: bool = True):
    robot_option(p)
    numbers_option(p, "--q", "Q", f"joint values q1..qn, {JOINTS_HELP}", required=True)
    numbers_option(p, "--l", "MM", f"nominal lengths, {LENGTHS_HELP} (default: the file's)")
    if errors:
        numbers_option(p, "--dq", "DQ", f"joint errors dq1..dqn, {JOINTS_HELP} (default 0)")
        numbers_option(p, "--dl", "MM", f"length errors, {LENGTHS_HELP} (default 0)")


def counted_values(option: str, values, scheme, what: str):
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


def joint_values(option: str, values, scheme):
    """Joint values (edge units) checked for their count; for ``--q``, a warning line on stderr
    for each value outside the robot's joint limits (``scheme.joint_limits``)."""
    values = counted_values(option, values, scheme, "joints")
    if option == "--q":
        for line in limit_warnings(scheme, values):
            print(f"{PROG}: warning: {line}", file=sys.stderr)
    return values


def limit_warnings(scheme, values) -> list[str]:
    """One line per joint value (edge units: deg or mm) outside ``scheme.joint_limits``."""
    import math

    if scheme.joint_limits is None:
        return []
    out = []
    for i, (value, (low, high), unit) in enumerate(
            zip(values, scheme.joint_limits, scheme.joint_units, strict=True), start=1):
        if unit == "deg":
            low, high = math.degrees(low), math.degrees(high)
        if not low <= value <= high:
            joint = f", joint {scheme.joint_labels[i - 1]}" if scheme.joint_labels else ""
            out.append(f"--q: q{i} = {value:g} {unit} is outside its limits "
                       f"[{low:.6g}, {high:.6g}] {unit} ({scheme.name}{joint})")
    return out


def length_values(args, scheme) -> list[float]:
    if args.l is None:
        return list(scheme.nominal_lengths)
    from course_kin.model.file_limits import MAX_LENGTH_MM

    lengths = counted_values("--l", args.l, scheme, "lengths")
    pairs = list(zip(scheme.lengths, scheme.nominal_lengths, lengths, strict=True))
    bad = [f"{name}={v:g}" for name, nominal, v in pairs if v * nominal <= 0]
    if bad:
        signs = "; ".join(f"{sign}: {', '.join(n for n, nominal, _ in pairs if test(nominal))}"
                          for sign, test in (("positive", lambda x: x > 0),
                                             ("negative", lambda x: x < 0))
                          if any(test(nominal) for _, nominal, _ in pairs))
        raise UsageError(f"--l: expected non-zero lengths of their nominal's sign ({signs}), "
                         f"got {', '.join(bad)}")
    bad = [f"{name}={v:g}" for name, _, v in pairs if abs(v) > MAX_LENGTH_MM]
    if bad:
        raise UsageError(f"--l: expected |length| <= {MAX_LENGTH_MM:g} mm, got {', '.join(bad)}")
    return lengths


def joint_key(scheme, name: str) -> str:
    """The JSON key of joint values: ``q_deg`` when every joint turns (as for the FANUC), else
    plain ``q`` beside a ``joint_units`` list."""
    return name + ("_deg" if all(u == "deg" for u in scheme.joint_units) else "")


def joint_inputs(scheme, **values) -> dict:
    out = {joint_key(scheme, k): v for k, v in values.items()}
    if not all(u == "deg" for u in scheme.joint_units):
        out["joint_units"] = list(scheme.joint_units)
    if scheme.joint_labels is not None:
        out["joints"] = list(scheme.joint_labels)
    return out


def joint_legend(scheme) -> str:
    """One line naming the joint of each q_i (a URDF's joint names), or "" when the robot file
    names none: ``joints: q1 = shoulder_pan_joint, q2 = ...``."""
    if scheme.joint_labels is None:
        return ""
    return "joints: " + ", ".join(f"{q} = {name}" for q, name in
                                  zip(scheme.joint_names, scheme.joint_labels, strict=True))


def with_legend(text: str, scheme) -> str:
    """A text table with the :func:`joint_legend` line after it, when there is one."""
    legend = joint_legend(scheme)
    return text.rstrip("\n") + ("\n" + legend if legend else "")


# --- the calls into the package: edge units -> radians and mm here, once -----------------------
