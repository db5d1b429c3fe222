"""The ``course-kin`` command: paper, pose, derive, and every kind of bad input.

Most cases run ``main()`` in-process (fast); a few run the real thing as a subprocess, both as
``python -m course_kin`` and as the installed ``course-kin`` script.
"""

import contextlib
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from course_kin.cli.main import main
from course_kin.model.perturbation import derive
from course_kin.model.symbols import symbol
from course_kin.robots import fanuc_lr_mate_100ib as fanuc
from paper_numbers import (
    PAPER_DL_MM,
    PAPER_DQ_DEG,
    PAPER_POSE_DEG,
    PAPER_T60_DELTA,
    PAPER_T60_NOMINAL,
    PAPER_T60_REAL,
)

SCHEME = fanuc.SCHEME

# The paper's printed tables (section 7: T60nn, T60nr, dT60n) and its input: tests/paper_numbers.py.
NAMES = [f"q{i}" for i in range(1, 6)] + [f"l{i}" for i in range(5)]
NAMES += [f"d{n}" for n in NAMES]


def _script():
    found = shutil.which("course-kin")
    beside = Path(sys.executable).with_name("course-kin")
    if beside.exists():
        return str(beside)
    return found


def run_module(*args):
    return subprocess.run([sys.executable, "-m", "course_kin", *args],
                          capture_output=True, text=True, timeout=120)


def run_main(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def _strict_json(text):
    def refuse(name):
        raise ValueError(f"not strict JSON: {name}")

    return json.loads(text, parse_constant=refuse)


# --- paper -----------------------------------------------------------------------------------

def test_paper_json_equals_the_papers_table(capsys):
    code, out, err = run_main(capsys, "paper", "--json")
    assert code == 0, err
    assert err == ""
    data = _strict_json(out)
    for key, table in (("nominal", PAPER_T60_NOMINAL), ("real", PAPER_T60_REAL),
                       ("delta", PAPER_T60_DELTA)):
        A = np.array(data[key], dtype=float)
        assert A.shape == (4, 4)
        np.testing.assert_allclose(A, table, rtol=0, atol=6e-5, err_msg=key)
    # the sign: delta = nominal - real
    np.testing.assert_allclose(np.subtract(data["nominal"], data["real"]), data["delta"],
                               atol=1e-12)
    err = data["position_error_mm"]
    np.testing.assert_allclose(err["vector"], -np.array(data["delta"])[:3, 3], atol=1e-12)
    assert err["norm"] == pytest.approx(4.5847, abs=1e-4)
    assert data["orientation_error_deg"]["angle"] > 0


def _matrices_in(text):
    rows = [[float(x) for x in line.strip("[]").split()]
            for line in text.splitlines() if re.fullmatch(r"\[[-0-9. ]+\]", line.strip())]
    assert len(rows) == 12
    return [np.array(rows[k:k + 4]) for k in (0, 4, 8)]


def test_paper_plain_shows_four_decimals(capsys):
    code, out, err = run_main(capsys, "paper")
    assert code == 0 and err == ""
    assert "T60nn" in out and "T60nr" in out and "nominal - real" in out
    tables = (PAPER_T60_NOMINAL, PAPER_T60_REAL, PAPER_T60_DELTA)
    for shown, table in zip(_matrices_in(out), tables, strict=True):
        np.testing.assert_array_equal(shown, np.array(table))
    for value in ("-347.4894", "794.2528", "-348.2283", "343.9996", "3.4897", "-2.8801"):
        assert value in out
    assert not re.search(r"-0\.0000\b", out)
    assert "4.5847 mm" in out


def test_paper_json_in_process_matches_independent_model(capsys, fanuc_reference):
    code, out, _ = run_main(capsys, "paper", "--json")
    assert code == 0
    data = _strict_json(out)
    q = np.deg2rad(data["input"]["q_deg"])
    ref = fanuc_reference(q, data["input"]["l_mm"], np.deg2rad(data["input"]["dq_deg"]),
                       data["input"]["dl_mm"])
    np.testing.assert_allclose(data["real"], ref[5], rtol=0, atol=1e-9)


# --- pose ------------------------------------------------------------------------------------

def _random_case(rng):
    """Command-line strings (fixed-point, so argparse never mistakes them for options)."""
    def fmt(values):
        return [f"{v:.12f}" for v in values]

    return {
        "q": fmt(rng.uniform(-180, 180, 5)),
        "l": fmt(rng.uniform(20, 600, 5)),
        "dq": fmt(rng.normal(0, 0.5, 5)),
        "dl": fmt(rng.normal(0, 1.0, 5)),
    }


def _argv(case, with_l=True, with_errors=True):
    argv = ["pose", "--q", *case["q"]]
    if with_l:
        argv += ["--l", *case["l"]]
    if with_errors:
        argv += ["--dq", *case["dq"], "--dl", *case["dl"]]
    return argv + ["--json"]


def _skew(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _check_against_reference(data, case, frames, angle_deg, with_l=True, with_errors=True):
    q = np.deg2rad([float(v) for v in case["q"]])
    lengths = [float(v) for v in case["l"]] if with_l else SCHEME.nominal_lengths
    dq = np.deg2rad([float(v) for v in case["dq"]]) if with_errors else np.zeros(5)
    dl = [float(v) for v in case["dl"]] if with_errors else np.zeros(5)
    nominal = frames(q, lengths)[5]
    real = frames(q, lengths, dq, dl)[5]
    np.testing.assert_allclose(data["nominal"], nominal, rtol=0, atol=1e-9)
    np.testing.assert_allclose(data["real"], real, rtol=0, atol=1e-9)
    np.testing.assert_allclose(data["delta"], nominal - real, rtol=0, atol=1e-9)
    p_err = real[:3, 3] - nominal[:3, 3]
    np.testing.assert_allclose(data["position_error_mm"]["vector"], p_err, atol=1e-9)
    assert data["position_error_mm"]["norm"] == pytest.approx(np.linalg.norm(p_err), abs=1e-9)
    angle = angle_deg(nominal[:3, :3], real[:3, :3])
    assert data["orientation_error_deg"]["angle"] == pytest.approx(angle, abs=1e-9)
    # R_real = exp([w]x) R_nominal, with w the reported rotation vector (Rodrigues, here)
    w = np.deg2rad(data["orientation_error_deg"]["vector"])
    t = np.linalg.norm(w)
    K = _skew(w / t) if t > 0 else np.zeros((3, 3))
    exp_w = np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K
    np.testing.assert_allclose(exp_w @ nominal[:3, :3], real[:3, :3], atol=1e-9)


def test_pose_json_agrees_with_independent_model_in_process(
    capsys, rng, fanuc_reference, rotation_angle
):
    for k in range(30):
        case = _random_case(rng)
        with_l, with_errors = k % 3 != 1, k % 5 != 2
        code, out, err = run_main(capsys, *_argv(case, with_l, with_errors))
        assert code == 0 and err == ""
        _check_against_reference(_strict_json(out), case, fanuc_reference, rotation_angle,
                                 with_l, with_errors)


@pytest.mark.slow
def test_pose_json_agrees_with_independent_model_subprocess(rng, fanuc_reference, rotation_angle):
    case = _random_case(rng)
    done = run_module(*_argv(case))
    assert done.returncode == 0 and done.stderr == ""
    _check_against_reference(_strict_json(done.stdout), case, fanuc_reference, rotation_angle)


def test_pose_zero_errors_gives_zero_delta(capsys):
    code, out, _ = run_main(capsys, "pose", "--q", "45", "12", "22.5", "-15", "90", "--json")
    data = _strict_json(out)
    assert code == 0
    np.testing.assert_array_equal(data["delta"], np.zeros((4, 4)))
    np.testing.assert_allclose(data["nominal"], PAPER_T60_NOMINAL, atol=6e-5)
    assert data["position_error_mm"]["norm"] == 0.0
    assert data["orientation_error_deg"]["angle"] == 0.0


def test_pose_paper_values_equal_paper_command(capsys):
    argv = ["pose", "--q", *map(str, PAPER_POSE_DEG), "--dq", *map(str, PAPER_DQ_DEG),
            "--dl", *map(str, PAPER_DL_MM), "--json"]
    _, pose_out, _ = run_main(capsys, *argv)
    _, paper_out, _ = run_main(capsys, "paper", "--json")
    pose, paper = _strict_json(pose_out), _strict_json(paper_out)
    for key in ("nominal", "real", "delta"):
        np.testing.assert_allclose(pose[key], paper[key], atol=1e-12)


def test_pose_plain(capsys):
    code, out, err = run_main(capsys, "pose", "--q", "0", "0", "0", "0", "0")
    assert code == 0 and err == ""
    nominal = _matrices_in(out)[0]
    np.testing.assert_array_equal(nominal[:3, 3], [0, 595, 600])


# --- derive ----------------------------------------------------------------------------------

def _read_back(text):
    return sp.sympify(text.strip(), locals={n: symbol(n) for n in NAMES})


@pytest.mark.parametrize("errors", [True, False])
def test_derive_sympy_reads_back_every_frame(capsys, errors):
    for frame in range(1, 7):
        argv = ["derive", "--frame", str(frame), "--format", "sympy"] + (["--errors"] * errors)
        code, out, err = run_main(capsys, *argv)
        assert code == 0 and err == ""
        assert out.count("\n") == 1 and out.startswith("Matrix([")
        M = _read_back(out)
        assert isinstance(M, sp.MatrixBase) and M.shape == (4, 4)
        difference = M - sp.Matrix(derive(SCHEME, errors=errors)[frame - 1])
        assert difference.applyfunc(sp.expand) == sp.zeros(4, 4)
        assert {s.name for s in M.free_symbols} <= set(NAMES)


def test_derive_errors_default_frame_is_six(capsys):
    code, out, err = run_main(capsys, "derive", "--errors", "--format", "sympy")
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Matrix([")
    M = _read_back(lines[0])
    assert (M - sp.Matrix(derive(SCHEME, errors=True)[5])).applyfunc(sp.expand) == sp.zeros(4, 4)
    assert {s.name for s in M.free_symbols} == set(NAMES)
    assert sp.count_ops(M[:3, 3]) <= 80


def test_derive_paper_format(capsys):
    code, out, _ = run_main(capsys, "derive", "--errors")
    assert code == 0
    assert "c(dq1 + q1)" in out and "s(dq2 + dq3 + dq4 + q2 + q3 + q4)" in out
    assert "cos(" not in out and "sin(" not in out
    assert len([line for line in out.splitlines() if line.startswith("[")]) == 4
    code, out, _ = run_main(capsys, "derive", "--frame", "1")
    assert "c(q1)" in out and "dq1" not in out


def test_derive_latex_format(capsys):
    code, out, _ = run_main(capsys, "derive", "--errors", "--format", "latex", "--frame", "2")
    assert code == 0
    assert r"\Delta q_{1}" in out and r"\Delta l_{0}" in out and "dq1" not in out
    assert out.count("\n") == 1


# --- help ------------------------------------------------------------------------------------

@pytest.mark.parametrize("argv", [["--help"], ["pose", "--help"], ["derive", "-h"]])
def test_help_exits_zero(capsys, argv):
    with pytest.raises(SystemExit, match="0") as info:
        main(argv)
    assert info.value.code == 0
    assert "usage: course-kin" in capsys.readouterr().out


# --- bad input -------------------------------------------------------------------------------

Q5 = ["--q", "45", "12", "22.5", "-15", "90"]
BAD = {
    "no subcommand": [],
    "unknown subcommand": ["bogus"],
    "q missing": ["pose"],
    "too few q": ["pose", "--q", "1", "2", "3", "4"],
    "too many q": ["pose", "--q", "1", "2", "3", "4", "5", "6"],
    "too few dq": [*["pose"], *Q5, "--dq", "1", "2"],
    "too few l": [*["pose"], *Q5, "--l", "350", "150"],
    "text for q": ["pose", "--q", "1", "2", "a", "4", "5"],
    "text for dl": [*["pose"], *Q5, "--dl", "0", "0", "zero", "0", "0"],
    "empty text": ["pose", "--q", "1", "2", "", "4", "5"],
    "nan q": ["pose", "--q", "1", "2", "nan", "4", "5"],
    "NaN dq": [*["pose"], *Q5, "--dq", "0", "NaN", "0", "0", "0"],
    "inf q": ["pose", "--q", "inf", "2", "3", "4", "5"],
    "-inf dl": [*["pose"], *Q5, "--dl", "0", "0", "0", "0", "-inf"],
    "infinity l": [*["pose"], *Q5, "--l", "350", "150", "Infinity", "220", "225"],
    "zero length": [*["pose"], *Q5, "--l", "350", "150", "250", "220", "0"],
    "negative length": [*["pose"], *Q5, "--l", "350", "-150", "250", "220", "225"],
    "frame 0": ["derive", "--frame", "0"],
    "frame 7": ["derive", "--frame", "7"],
    "frame -1": ["derive", "--frame", "-1"],
    "frame text": ["derive", "--frame", "six"],
    "frame float": ["derive", "--frame", "2.5"],
    "unknown format": ["derive", "--format", "matlab"],
    "paper takes no q": ["paper", *Q5],
    "paper takes no errors": ["paper", "--errors"],
    "derive takes no json": ["derive", "--json"],
    "derive takes no q": ["derive", *Q5],
    "pose takes no frame": [*["pose"], *Q5, "--frame", "2"],
    "pose takes no errors flag": [*["pose"], *Q5, "--errors"],
    "unknown option": ["--verbose", "paper"],
    "stray positional": ["paper", "extra"],
    "huge dl overflows": [*["pose"], *Q5, "--dl", "1e308", "0", "0", "0", "0"],
    "huge q loses every digit": ["pose", "--q", "1e300", "2", "3", "4", "5", "--json"],
}


def _assert_one_line_error(code, out, err):
    assert code == 2
    assert out == ""
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("course-kin: error:")
    assert len(lines[0]) > len("course-kin: error: ")


@pytest.mark.parametrize("argv", list(BAD.values()), ids=list(BAD))
def test_bad_input_in_process(capsys, argv):
    _assert_one_line_error(*run_main(capsys, *argv))


def _every_help(parser):
    subparsers = next(a for a in parser._actions if a.dest == "command")
    return [parser.format_help()] + [p.format_help() for p in subparsers.choices.values()]


def test_the_shared_parser_is_the_built_one_after_any_parsing(capsys):
    """main() parses with one parser per process: parsing (good input, bad input, a value
    given twice, --help) leaves it exactly as a fresh build, and no value leaks into the next
    parse."""
    from course_kin.cli.main import build_parser, shared_parser

    for argv in [*BAD.values(), ["pose", *Q5, "--dq", "1", "0", "0", "0", "0", "--json"],
                 ["pose", *Q5, *Q5], ["pose", "--help"]]:
        with contextlib.suppress(SystemExit):
            main(argv)
    capsys.readouterr()
    assert shared_parser() is shared_parser()
    assert _every_help(shared_parser()) == _every_help(build_parser())
    first = shared_parser().parse_args(["pose", *Q5, "--dq", "1", "0", "0", "0", "0"])
    again = shared_parser().parse_args(["pose", *Q5])
    assert first.dq == [1.0, 0.0, 0.0, 0.0, 0.0] and again.dq is None
    assert vars(again) == vars(build_parser().parse_args(["pose", *Q5]))


def test_bad_input_messages_say_what(capsys):
    _, _, err = run_main(capsys, "pose", "--q", "1", "2", "a", "4", "5")
    assert "--q" in err and "'a'" in err
    _, _, err = run_main(capsys, *BAD["zero length"])
    assert "--l" in err and "positive" in err
    _, _, err = run_main(capsys, *BAD["frame 7"])
    assert "--frame" in err and "1..6" in err
    _, _, err = run_main(capsys, *BAD["nan q"])
    assert "finite" in err
    _, _, err = run_main(capsys)
    assert "paper, pose, derive" in err


@pytest.mark.slow
@pytest.mark.parametrize("name", ["text for q", "no subcommand"])
def test_bad_input_python_m(name):
    done = run_module(*BAD[name])
    _assert_one_line_error(done.returncode, done.stdout, done.stderr)


@pytest.mark.slow
def test_bad_and_good_input_installed_script():
    script = _script()
    if script is None:
        pytest.skip("the course-kin script is not installed")
    done = subprocess.run([script, "derive", "--frame", "0"], capture_output=True, text=True,
                          timeout=120)
    _assert_one_line_error(done.returncode, done.stdout, done.stderr)
    done = subprocess.run([script, "paper", "--json"], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0 and done.stderr == ""
    np.testing.assert_allclose(_strict_json(done.stdout)["delta"], PAPER_T60_DELTA,
                               atol=6e-5)


def test_negative_exponent_numbers_are_values(capsys):
    """argparse alone would take -1e-3 for an option and report 'expected 5 arguments'."""
    code, out, err = run_main(capsys, "pose", *Q5, "--dq", "-1e-3", "0", "0", "0", "0", "--json")
    assert code == 0, err
    assert _strict_json(out)["input"]["dq_deg"][0] == -1e-3


@pytest.mark.parametrize("given, expected", [(None, "1"), ("3", "3")])
def test_the_command_runs_its_linear_algebra_on_one_thread_unless_told(given, expected):
    import os

    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
    if given:
        env["OPENBLAS_NUM_THREADS"] = given
    code = ("import os; from course_kin.cli import main as m; m._one_blas_thread(); "
            "import numpy; print(os.environ['OPENBLAS_NUM_THREADS'])")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == expected


def test_a_process_that_loaded_numpy_keeps_its_threads(monkeypatch):
    import os

    from course_kin.cli import main as m

    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    m._one_blas_thread()                      # numpy is loaded here: too late to matter
    assert "OPENBLAS_NUM_THREADS" not in os.environ
