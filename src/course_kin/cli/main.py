"""The ``course-kin`` command: its subcommands, its parser and the boundary that turns errors into
one line and an exit status.

The subcommands live one family a module: :mod:`course_kin.cli.model_commands` (``paper``,
``pose``, ``derive``), :mod:`course_kin.cli.inverse_command` (``ik``),
:mod:`course_kin.cli.analysis_commands` (``sensitivity``, ``tolerance``),
:mod:`course_kin.cli.calibration_commands` (``simulate``, ``calibrate``),
:mod:`course_kin.cli.compensate_command` (``compensate``) and
:mod:`course_kin.cli.grade_command` (``grade``); what they share (the robot chosen once with
``--robot``, the option builders, joint values in degrees or mm converted once) is
:mod:`course_kin.cli.common`, and the strict argparse underneath (one-line errors, options given
once, negative numbers as values) is :mod:`course_kin.cli.parsing`. The text tables and JSON
records are built in :mod:`course_kin.teaching.tables`.

Errors:

- a user mistake (a bad option, a number out of range, a file that cannot be written) is one line
  on stderr, ``course-kin: error: <what>: expected X, got Y``, and exit status 2 (1 when the
  output cannot be written);
- every other exception is a bug: one line ``course-kin: internal error (a bug, please report
  it): <ExcType: message>`` and exit status 1 (set ``COURSE_KIN_TRACEBACK=1`` to see the
  traceback instead). Only the calls wrapped in :func:`course_kin.cli.common.user_input` (pure
  validation of what the user gave) turn the package's ValueError/TypeError into a user error.

A subcommand is one function ``cmd_x(args) -> str`` and one entry of :data:`SUBCOMMANDS` (its
name, help and option builders). Run ``course-kin --help`` or ``course-kin SUBCOMMAND --help``.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

from course_kin.cli.analysis_commands import cmd_sensitivity, cmd_tolerance, tolerance_options
from course_kin.cli.calibration_commands import (
    calibrate_options,
    cmd_calibrate,
    cmd_simulate,
    simulate_options,
)
from course_kin.cli.common import PROG, OutputError, json_option, pose_options, shipped_names
from course_kin.cli.compensate_command import cmd_compensate, compensate_options
from course_kin.cli.grade_command import (
    cmd_grade,
    cmd_grade_merge,
    grade_options,
    merge_options,
)
from course_kin.cli.inverse_command import cmd_ik, ik_options
from course_kin.cli.model_commands import cmd_derive, cmd_paper, cmd_pose, derive_options
from course_kin.cli.parsing import (
    Parser,
    UsageError,
)
from course_kin.cli.robot_commands import cmd_robot, robot_options
from course_kin.cli.roster_command import cmd_roster, roster_options


@dataclass(frozen=True)
class Subcommand:
    """One subcommand: its name, one line of help, what runs it, the functions that add its
    options (in order; shared ones such as :func:`pose_options` and :func:`json_option`), and
    an example for the main help."""

    name: str
    help: str
    run: Callable[[argparse.Namespace], str]
    options: tuple[Callable[[argparse.ArgumentParser], None], ...] = ()
    example: str = ""


_NO_ERRORS = partial(pose_options, errors=False)

#: Every subcommand, in the order of the help; the help and the error listing come from here.
SUBCOMMANDS = (
    Subcommand("paper", "the paper's case: nominal, real and their difference", cmd_paper,
               (json_option,), "paper"),
    Subcommand("pose", "nominal vs real end-effector pose for any joint values", cmd_pose,
               (pose_options, json_option),
               "pose --q 45 12 22.5 -15 90 --dq 0.35 0 0 0 0 --json\n"
               f"  {PROG} pose --robot puma560 --q 0 90 -90 0 0 0"),
    Subcommand("derive", "the symbolic situation matrix 0_NT", cmd_derive, (derive_options,),
               "derive --errors --frame 3 --format latex"),
    Subcommand("ik", "every joint solution for a tool pose (the inverse geometric model)", cmd_ik,
               (ik_options, partial(json_option, help="print JSON: method, success, status, "
                "message, solutions [{q_deg, residual_mm, residual_deg, within_limits, label, "
                "iterations}] (with --program: one record per pose)")),
               "ik --x -347.4894 --y 347.4894 --z 794.2528 --rz 45 --rx 19.5 --ry 90"),
    Subcommand("sensitivity", "first-order effect of each error on the tool (Jacobians, ranked)",
               cmd_sensitivity,
               (_NO_ERRORS, partial(json_option, help="print JSON: parameters, 3 x k "
                                    "position_jacobian (mm/deg, mm/mm) and orientation_jacobian "
                                    "(deg/deg, deg/mm), k errors (10 for the FANUC)"))),
    Subcommand("tolerance", "Monte Carlo of the tool error for tolerance bands", cmd_tolerance,
               (_NO_ERRORS, tolerance_options,
                partial(json_option, help="print JSON: position_error_mm and "
                        "orientation_error_deg, each {mean, std, p95, max, rms} of the norms, "
                        "samples, and the linear prediction")),
               "tolerance --q 45 12 22.5 -15 90 --tol-dq 0.05 --tol-dl 0.1"),
    Subcommand("calibrate", "identify the errors dq, dl from measured tool poses (CSV)",
               cmd_calibrate,
               (calibrate_options, partial(json_option, help="print JSON: parameters, units, "
                "identifiable, estimate and std_error (null where unidentifiable), "
                "null_space, singular_values, condition_number, rms_residual_mm {before, "
                "after}, poses, base, tool, outliers, residuals_mm, validation, warnings"))),
    Subcommand("simulate", "a simulated measurement campaign with hidden errors, to CSV",
               cmd_simulate, (simulate_options,),
               "simulate --dq 0.3 -0.2 0.1 0.2 0.4 --dl 0.5 -0.3 0.2 0.1 -0.4 --noise 0.005 "
               "-o campaign.csv"),
    Subcommand("compensate", "the corrected joint command that cancels known errors",
               cmd_compensate,
               (compensate_options, partial(json_option, help="print JSON: command_deg, "
                "position_error_mm and orientation_error_deg, each {before, after}, exact, "
                "within_limits (with --program: a summary)")),
               "compensate --q 45 12 22.5 -15 90 --dq 0.35 0.151 0.255 0.009 0.425 "
               "--dl 0.5 0.3 0.4 0.2 0.1"),
    Subcommand("robot", "robot files: show a chain (joints, limits, frames, errors), or convert "
               "a URDF's chain to a robot file (TOML)", cmd_robot, (robot_options,),
               "robot show arm.urdf --tip tool0\n"
               f"  {PROG} robot convert arm.urdf --tip tool0 -o arm.toml"),
    Subcommand("grade", "grade students' notebook folders with the course's own checks (CSV)",
               cmd_grade, (grade_options,), "grade submissions/* --out grades.csv"),
    Subcommand("grade-merge", "join the grades files of grade --shard", cmd_grade_merge,
               (merge_options,)),
    Subcommand("roster", "each student's seed from a list of names and a secret", cmd_roster,
               (roster_options,), "roster names.txt --secret-file secret.txt -o roster.csv"),
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``course-kin`` and its subcommands (from :data:`SUBCOMMANDS`)."""
    examples = "".join(f"  {PROG} {s.example}\n" for s in SUBCOMMANDS if s.example)
    parser = Parser(
        prog=PROG,
        description="The geometric model of a serial robot and its errors: the paper's FANUC LR "
                    "Mate 100iB by default, any robot file with --robot.",
        epilog="Joint values are in degrees (revolute) or mm (prismatic), lengths in mm, one "
               "value per\njoint or length of the robot.\nShipped robots (--robot NAME): "
               f"{shipped_names()}.\nExamples:\n" + examples
        + f"Run '{PROG} SUBCOMMAND --help' for the options of each.\n"
        f"Bad input: '{PROG}: error: ...' and exit status 2. An internal error is a bug:\n"
        "exit status 1; set COURSE_KIN_TRACEBACK=1 to see its traceback.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND", parser_class=Parser)
    for s in SUBCOMMANDS:
        p = sub.add_parser(s.name, help=s.help, description=s.help)
        for add_options in s.options:
            add_options(p)
        p.set_defaults(run=s.run)
    return parser


#: The registry and the parser built from it (:func:`shared_parser`).
_SHARED: tuple | None = None


def shared_parser() -> argparse.ArgumentParser:
    """:func:`build_parser`'s parser, built once per process (about 15 ms a build) and again
    only if :data:`SUBCOMMANDS` is replaced: parsing never changes a parser (the values go to
    a new namespace each time), so every call of :func:`main` in one process may share it."""
    global _SHARED
    if _SHARED is None or _SHARED[0] is not SUBCOMMANDS:
        _SHARED = (SUBCOMMANDS, build_parser())
    return _SHARED[1]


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


def _one_blas_thread() -> None:
    """A command's linear algebra runs on one thread unless the user says otherwise
    (``OPENBLAS_NUM_THREADS``, ``OMP_NUM_THREADS``): its matrices are narrow (a few dozen
    columns), so more threads only spin, and on a shared classroom server they take the other
    users' cores (``calibrate`` of a million poses: 28 s of CPU on two threads, 17 s on one, and
    sooner done). Only before numpy is loaded, so a caller's own process is left as it is."""
    if "numpy" not in sys.modules:
        for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            if not os.environ.get(name):
                os.environ[name] = "1"


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``course-kin``; returns the exit status (0 ok, 2 bad input, 1 otherwise)."""
    _one_blas_thread()
    try:
        args = shared_parser().parse_args(argv)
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
