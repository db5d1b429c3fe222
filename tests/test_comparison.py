"""Nominal against real: the paper's case to its 4 decimals, and any pose."""

import numpy as np
import pytest

from course_kin.analysis.comparison import PoseComparison, compare, paper_case
from course_kin.robots import fanuc_lr_mate_100ib as fanuc
from paper_numbers import PAPER_T60_DELTA, PAPER_T60_NOMINAL, PAPER_T60_REAL

SCHEME = fanuc.SCHEME


def test_paper_case_equals_the_papers_tables():
    case = paper_case()
    assert isinstance(case, PoseComparison)
    np.testing.assert_allclose(case.nominal, PAPER_T60_NOMINAL, rtol=0, atol=6e-5)
    np.testing.assert_allclose(case.real, PAPER_T60_REAL, rtol=0, atol=6e-5)
    np.testing.assert_allclose(case.delta, PAPER_T60_DELTA, rtol=0, atol=6e-5)
    # rounded to 4 decimals it is the printed table, digit for digit
    for ours, table in ((case.nominal, PAPER_T60_NOMINAL), (case.real, PAPER_T60_REAL),
                        (case.delta, PAPER_T60_DELTA)):
        np.testing.assert_array_equal(np.round(ours, 4) + 0.0, np.array(table))


def test_paper_case_signs_and_sizes():
    case = paper_case()
    np.testing.assert_array_equal(case.delta, case.nominal - case.real)
    np.testing.assert_allclose(case.position_error, -case.delta[:3, 3], atol=1e-12)
    assert case.position_error_mm == pytest.approx(np.linalg.norm(case.delta[:3, 3]), abs=1e-12)
    assert case.position_error_mm == pytest.approx(4.5847, abs=1e-4)
    assert case.orientation_error.shape == (3,)
    np.testing.assert_allclose(case.orientation_error_vector_deg,
                               np.degrees(case.orientation_error), rtol=1e-15)
    assert case.orientation_error_deg == pytest.approx(
        np.degrees(np.linalg.norm(case.orientation_error)), rel=1e-14)
    assert 0 < case.orientation_error_deg < 2


def test_orientation_angle_against_the_independent_formula(rotation_angle):
    case = paper_case()
    assert case.orientation_error_deg == pytest.approx(
        rotation_angle(case.nominal[:3, :3], case.real[:3, :3]), abs=1e-9)


def test_compare_against_independent_model(fanuc_reference, rng):
    for _ in range(10):
        q = rng.uniform(-np.pi, np.pi, 5)
        lengths = rng.uniform(50, 500, 5)
        dq, dl = rng.normal(0, 0.01, 5), rng.normal(0, 0.5, 5)
        case = compare(SCHEME, q, lengths, dq, dl)
        np.testing.assert_allclose(case.nominal, fanuc_reference(q, lengths)[5], atol=1e-9)
        np.testing.assert_allclose(case.real, fanuc_reference(q, lengths, dq, dl)[5], atol=1e-9)


def test_compare_defaults_no_errors():
    case = compare(SCHEME, np.zeros(5))
    np.testing.assert_array_equal(case.delta, np.zeros((4, 4)))
    assert case.position_error_mm == 0.0
    assert case.orientation_error_deg == 0.0


def test_compare_batch(rng):
    q = rng.uniform(-1, 1, (8, 5))
    case = compare(SCHEME, q, None, np.full(5, 0.01), np.zeros(5))
    assert case.nominal.shape == (8, 4, 4) and case.position_error.shape == (8, 3)


def test_compare_bad_scheme():
    with pytest.raises(TypeError, match="scheme: expected a KinematicScheme, got str"):
        compare("fanuc", np.zeros(5))


def test_compare_bad_input():
    with pytest.raises(ValueError, match=r"q: expected shape \(\.\.\., 5\)"):
        compare(SCHEME, [0, 0, 0])
    with pytest.raises(ValueError, match="dq: expected finite numbers"):
        compare(SCHEME, np.zeros(5), None, [np.nan] * 5)


def test_preset_case_is_generic_and_the_paper_lives_beside_the_fanuc():
    from course_kin.analysis.comparison import preset_case

    for case in (preset_case(SCHEME, "paper"), paper_case()):
        np.testing.assert_array_equal(np.round(case.delta, 4) + 0.0,
                                      np.array(PAPER_T60_DELTA))
    home = preset_case(SCHEME, "home")   # no errors: nominal and real agree
    np.testing.assert_array_equal(home.nominal, home.real)
    # the stretched-out arm: tool at (0, l1 + l3 + l4, l0 + l2) = (0, 595, 600)
    np.testing.assert_allclose(home.nominal[:3, 3], [0, 595, 600], rtol=0, atol=1e-9)
    with pytest.raises(ValueError, match="preset: expected one of 'paper', 'home' for FANUC"):
        preset_case(SCHEME, "ready")


def test_comparison_does_not_import_the_fanuc():
    import subprocess
    import sys

    code = ("import sys, course_kin.analysis.comparison; "
            "print('course_kin.robots.fanuc_lr_mate_100ib' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.stdout.strip() == "False", done.stderr
