"""The faults of the ``course-kin`` command, each answered: write errors, a closed stdout, a
repeated option, ``-inf`` taken for an option, tolerances beyond the first-order model, a broken
pipe, and internal errors shown as bugs (not as bad input); plus the one message style."""

import argparse
import errno
import io
import math
import os
import re
import subprocess
import sys

import pytest
from hypothesis import given
from hypothesis import strategies as st

from course_kin.cli import analysis_commands as cli_analysis
from course_kin.cli import common as cli_common
from course_kin.cli import main as cli
from course_kin.cli import model_commands as cli_model
from course_kin.cli import parsing as cli_parsing
from course_kin.cli.main import main

POSE = ["45", "12", "22.5", "-15", "90"]
STYLE = re.compile(r"^course-kin: error: \S.*: expected .+, got .+$")


def run_main(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def _one_line(err):
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# --- output that cannot be written --------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full here")
def test_disk_full_is_one_line_and_non_zero():
    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "course_kin", "paper"], stdout=full,
                              stderr=subprocess.PIPE, text=True, timeout=120)
    assert done.returncode == 1
    assert _one_line(done.stderr) == ("course-kin: error: cannot write the output: "
                                      "No space left on device")


@pytest.mark.slow
def test_stdout_closed_at_start_is_one_line_and_non_zero():
    """``course-kin paper >&-``: Python starts with ``sys.stdout = None``."""
    done = subprocess.run(["bash", "-c", f'"{sys.executable}" -m course_kin paper >&-'],
                          stderr=subprocess.PIPE, text=True, timeout=120)
    assert done.returncode == 1
    assert _one_line(done.stderr) == ("course-kin: error: cannot write the output: "
                                      "standard output is closed")


@pytest.mark.slow
def test_stdout_closed_while_running_is_one_line_and_non_zero():
    """The descriptor closed after start: the flush inside ``main`` sees EBADF."""
    code = ("import os, sys; os.close(1); from course_kin.cli.main import main; "
            "sys.exit(main(['paper']))")
    done = subprocess.run([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True,
                          timeout=120)
    assert done.returncode == 1
    assert _one_line(done.stderr) == ("course-kin: error: cannot write the output: "
                                      "Bad file descriptor")


class _Failing(io.StringIO):
    def __init__(self, exc):
        super().__init__()
        self.exc = exc

    def flush(self):
        raise self.exc


@pytest.mark.parametrize("exc, reason", [
    (OSError(errno.ENOSPC, "No space left on device"), "No space left on device"),
    (ValueError("I/O operation on closed file."), "I/O operation on closed file."),
])
def test_write_errors_in_process(monkeypatch, capsys, exc, reason):
    monkeypatch.setattr(sys, "stdout", _Failing(exc))
    assert main(["paper"]) == 1
    expected = f"course-kin: error: cannot write the output: {reason}"
    assert _one_line(capsys.readouterr().err) == expected


def test_stdout_none_in_process(monkeypatch, capsys):
    monkeypatch.setattr(sys, "stdout", None)
    assert main(["paper"]) == 1
    assert "standard output is closed" in _one_line(capsys.readouterr().err)


def test_broken_pipe_in_process_is_quiet(monkeypatch, capsys):
    monkeypatch.setattr(sys, "stdout", _Failing(BrokenPipeError(errno.EPIPE, "Broken pipe")))
    assert main(["paper"]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.slow
def test_broken_pipe_subprocess_is_quiet():
    """The reader goes away before the output is written (like ``| head -1``): its end of the
    pipe is closed before the command starts, so the first write fails, every time (a plain
    ``print`` there ends in a BrokenPipeError traceback and status 1)."""
    reader, writer = os.pipe()
    os.close(reader)
    try:
        done = subprocess.run([sys.executable, "-m", "course_kin", "paper"], stdout=writer,
                              stderr=subprocess.PIPE, text=True, timeout=120)
    finally:
        os.close(writer)
    assert done.returncode == 0
    assert done.stderr == ""


# --- a repeated option ----------------------------------------------------------------------

@pytest.mark.parametrize("argv, option", [
    (["pose", "--q", "1", "2", "3", "4", "5", "--q", "6", "7", "8", "9", "10"], "--q"),
    (["pose", "--q", *POSE, "--dl", *"00000", "--dl", *"00000"], "--dl"),
    (["paper", "--json", "--json"], "--json"),
    (["derive", "--frame", "2", "--frame", "3"], "--frame"),
    (["derive", "--errors", "--errors"], "--errors"),
    (["tolerance", "--q", *POSE, "--tol-dq", "0.1", "--tol-dl", "0.1", "--seed", "1",
      "--seed", "2"], "--seed"),
    (["tolerance", "--q", *POSE, "--tol-dq", "0.1", "--tol-dq", "0.2", "--tol-dl", "0.1"],
     "--tol-dq"),
])
def test_repeated_option_is_refused(capsys, argv, option):
    code, out, err = run_main(capsys, *argv)
    assert code == 2 and out == ""
    assert _one_line(err) == f"course-kin: error: {option}: given twice"


# --- -inf is a value, and not a finite one ----------------------------------------------------

@pytest.mark.parametrize("text", ["-inf", "-INF", "-Infinity", "-nan", "-NaN", "inf", "nan"])
def test_minus_inf_is_refused_as_not_finite(capsys, text):
    code, out, err = run_main(capsys, "pose", "--q", text, "0", "0", "0", "0")
    assert code == 2 and out == ""
    assert _one_line(err) == f"course-kin: error: --q: expected a finite number, got '{text}'"


def test_negative_spellings_are_values(capsys):
    code, out, err = run_main(capsys, "pose", "--q", "-1", "-.5", "-1e-3", "-1E+2", "-1_0",
                              "--json")
    assert code == 0, err
    assert '"q_deg": [-1.0, -0.5, -0.001, -100.0, -10.0]' in out


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-cli_parsing.MAX_MAGNITUDE,
                 max_value=cli_parsing.MAX_MAGNITUDE))
def test_any_float_repr_round_trips(x):
    assert finite_float_equal(cli_parsing.finite_float(repr(x)), x)
    if math.copysign(1.0, x) < 0:
        assert cli_parsing.NEGATIVE_NUMBER.match(repr(x))
    args = cli.shared_parser().parse_args(["pose", "--q", repr(x), "0", "0", "0", "0"])
    assert finite_float_equal(args.q[0], x)


def finite_float_equal(a, b):
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


@given(st.floats(allow_nan=False, allow_infinity=False).filter(
    lambda v: abs(v) > cli_parsing.MAX_MAGNITUDE))
def test_huge_numbers_are_refused(x):
    with pytest.raises(argparse.ArgumentTypeError, match="expected a number between"):
        cli_parsing.finite_float(repr(x))


@given(st.sampled_from(["inf", "infinity", "nan"]), st.sampled_from(["", "-", "+"]),
       st.randoms())
def test_inf_and_nan_in_any_case_are_refused(word, sign, random):
    text = sign + "".join(c.upper() if random.random() < 0.5 else c for c in word)
    if sign == "-":
        assert cli_parsing.NEGATIVE_NUMBER.match(text)
    with pytest.raises(argparse.ArgumentTypeError, match="expected a finite number"):
        cli_parsing.finite_float(text)
    with pytest.raises(cli_parsing.UsageError, match=r"--dq: expected a finite number"):
        cli.shared_parser().parse_args(["pose", "--q", *POSE, "--dq", text, "0", "0", "0", "0"])


@pytest.mark.parametrize("text", ["-x", "-q", "--q", "-1e", "-e5", "-", "-1.2.3"])
def test_options_are_not_numbers(text):
    assert not cli_parsing.NEGATIVE_NUMBER.match(text)


# --- tolerances beyond the first-order model --------------------------------------------------

@pytest.mark.parametrize("tol_dq, tol_dl, message", [
    (["1e9"], ["1e9"], "--tol-dq: expected at most 5 deg (the first-order model's range), "
                       "got 1e+09"),
    (["5.01"], ["0.1"], "--tol-dq: expected at most 5 deg (the first-order model's range), "
                        "got 5.01"),
    (["0.1", "0", "0", "6", "0"], ["0.1"], "--tol-dq: expected at most 5 deg"),
    (["0.1"], ["150"], "--tol-dl: expected each tolerance 0 or below the size |l| of its "
                       "length (the band keeps the length's sign), got 150 for l1=150"),
    (["0.1"], ["0", "0", "0", "0", "225"], "--tol-dl: expected each tolerance 0 or below the "
                                           "size |l| of its length (the band keeps the "
                                           "length's sign), got 225 for l4=225"),
])
def test_tolerances_beyond_the_model_are_refused(capsys, tol_dq, tol_dl, message):
    code, out, err = run_main(capsys, "tolerance", "--q", *POSE, "--tol-dq", *tol_dq,
                              "--tol-dl", *tol_dl, "--samples", "10")
    assert code == 2 and out == ""
    assert _one_line(err).startswith(f"course-kin: error: {message}")


def test_tolerance_at_the_limit_runs(capsys):
    code, out, err = run_main(capsys, "tolerance", "--q", *POSE, "--tol-dq", "5", "--tol-dl",
                              "149", "--samples", "100", "--json")
    assert code == 0, err


def test_limits_are_in_the_help(capsys):
    with pytest.raises(SystemExit, match="0"):
        main(["tolerance", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "0 to 5" in out and "below the size |l| of its nominal length" in out


# --- bugs show as bugs ----------------------------------------------------------------------

def test_internal_value_error_is_a_bug_not_bad_input(monkeypatch, capsys):
    def broken(*args):
        raise ValueError("q: expected shape (..., 5), got shape (4,)")

    monkeypatch.setattr(cli_model, "_compare", broken)
    monkeypatch.delenv("COURSE_KIN_TRACEBACK", raising=False)
    code, out, err = run_main(capsys, "pose", "--q", *POSE)
    assert code == 1 and out == ""
    assert _one_line(err) == ("course-kin: internal error (a bug, please report it): "
                              "ValueError: q: expected shape (..., 5), got shape (4,)")


def test_internal_error_traceback_on_request(monkeypatch):
    monkeypatch.setattr(cli_analysis, "_tolerance", lambda *a: 1 / 0)
    monkeypatch.setenv("COURSE_KIN_TRACEBACK", "1")
    with pytest.raises(ZeroDivisionError, match="division by zero"):
        main(["tolerance", "--q", *POSE, "--tol-dq", "0.1", "--tol-dl", "0.1"])


def test_user_input_boundary_maps_only_what_it_wraps():
    with pytest.raises(cli_parsing.UsageError, match="l: expected shape"):
        with cli_common.user_input():
            raise ValueError("l: expected shape (..., 5), got shape (2,)")
    with pytest.raises(KeyError, match="x"):
        with cli_common.user_input():
            raise KeyError("x")


# --- one style ------------------------------------------------------------------------------

@pytest.mark.parametrize("argv", [
    [], ["bogus"], ["pose"], ["pose", "--q", "1"], ["pose", "--q", *POSE, "6"],
    ["pose", "--q", "1", "2", "a", "4", "5"], ["pose", "--q", *POSE, "--l", *"11110"],
    ["derive", "--frame", "9"], ["derive", "--format", "matlab"], ["--verbose", "paper"],
    ["tolerance", "--q", *POSE, "--tol-dq", "0.1", "--tol-dl"],
    ["tolerance", "--q", *POSE, "--tol-dq", "-1", "--tol-dl", "0"],
    ["tolerance", "--q", *POSE, "--tol-dq", "1", "2", "--tol-dl", "0"],
    ["tolerance", "--q", *POSE, "--tol-dq", "1", "--tol-dl", "0", "--samples", "0"],
    ["tolerance", "--q", *POSE, "--tol-dq", "1", "--tol-dl", "0", "--distribution", "x"],
    ["pose", "--q", "1e300", *POSE[1:]],
])
def test_every_usage_error_says_what_expected_got(capsys, argv):
    code, out, err = run_main(capsys, *argv)
    assert code == 2 and out == ""
    assert STYLE.match(_one_line(err)), err


# --- the registry ---------------------------------------------------------------------------

def test_a_new_subcommand_is_one_function_and_one_entry(monkeypatch, capsys):
    def cmd_echo(args):
        return f"q = {args.q}, json = {args.json}"

    entry = cli.Subcommand("echo", "print the joint values back", cmd_echo,
                           (cli_common.pose_options, cli_common.json_option),
                           "echo --q 1 2 3 4 5")
    before = ", ".join(s.name for s in cli.SUBCOMMANDS)
    monkeypatch.setattr(cli, "SUBCOMMANDS", (*cli.SUBCOMMANDS, entry))
    code, out, err = run_main(capsys, "echo", "--q", "1", "2", "3", "4", "5")
    assert code == 0 and out == "q = [1.0, 2.0, 3.0, 4.0, 5.0], json = False\n"
    _, _, err = run_main(capsys)
    assert err.rstrip().endswith(f"one of {before}, echo, got none")
    with pytest.raises(SystemExit, match="0"):
        main(["--help"])
    out = capsys.readouterr().out
    assert "print the joint values back" in out and "course-kin echo --q 1 2 3 4 5" in out
    code, _, err = run_main(capsys, "echo", "--q", *POSE, "--q", *POSE)
    assert code == 2 and "--q: given twice" in err
