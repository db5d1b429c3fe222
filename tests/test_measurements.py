"""Measurement files: the round trip, and a one-line refusal for every malformed file."""

import numpy as np
import pytest

from course_kin.analysis.calibration.campaigns import (
    MeasurementFileError,
    Measurements,
    read_measurements,
    write_measurements,
)
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

HEADER = "q1,q2,q3,q4,q5,x,y,z"
ROW = "45,12,22.5,-15,90,-347.4894,347.4894,794.2528"
R_HEADER = ",r11,r12,r13,r21,r22,r23,r31,r32,r33"
R_IDENTITY = ",1,0,0,0,1,0,0,0,1"


def _file(tmp_path, text, name="m.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _refused(path, match, min_poses=1):
    with pytest.raises(MeasurementFileError, match=match) as info:
        read_measurements(path, SCHEME, min_poses=min_poses)
    assert "\n" not in str(info.value)
    assert isinstance(info.value, ValueError)
    return str(info.value)


def test_round_trip_with_and_without_rotations(tmp_path, rng):
    from scipy.spatial.transform import Rotation

    q = rng.uniform(-np.pi, np.pi, (7, 5))
    p = rng.normal(0, 300, (7, 3))
    R = Rotation.random(7, random_state=1).as_matrix()
    for rot in (None, R):
        path = tmp_path / "round.csv"
        write_measurements(path, SCHEME, Measurements(q, p, rot))
        back = read_measurements(path, SCHEME)
        np.testing.assert_allclose(back.q, q, rtol=0, atol=1e-15)
        assert np.array_equal(back.position, p)
        if rot is None:
            assert back.rotation is None
        else:
            assert np.array_equal(back.rotation, R)


def test_columns_in_any_order_and_degrees_become_radians(tmp_path):
    path = _file(tmp_path, "z,y,x,q5,q4,q3,q2,q1\n3,2,1,90,0,0,0,45\n")
    m = read_measurements(path, SCHEME)
    assert m.q.tolist() == [[np.pi / 4, 0.0, 0.0, 0.0, np.pi / 2]]
    assert m.position.tolist() == [[1.0, 2.0, 3.0]]


def test_missing_file(tmp_path):
    _refused(tmp_path / "nope.csv", r"nope\.csv: no such file")


def test_empty_file(tmp_path):
    _refused(_file(tmp_path, ""), r"empty file, expected a header line q1,q2")


def test_header_only_is_too_few_poses(tmp_path):
    _refused(_file(tmp_path, HEADER + "\n"), r"expected at least 1 poses, got 0")


def test_fewer_poses_than_needed(tmp_path):
    _refused(_file(tmp_path, f"{HEADER}\n{ROW}\n{ROW}\n"), r"expected at least 4 poses, got 2",
             min_poses=4)


def test_missing_column(tmp_path):
    _refused(_file(tmp_path, "q1,q2,q3,q4,q5,x,y\n1,2,3,4,5,6,7\n"), r"missing column 'z'")


def test_unknown_column(tmp_path):
    _refused(_file(tmp_path, HEADER + ",temperature\n" + ROW + ",20\n"),
             r"unknown column 'temperature'")


def test_repeated_column(tmp_path):
    _refused(_file(tmp_path, HEADER + ",x\n" + ROW + ",1\n"), r"column 'x' appears more than once")


def test_only_some_rotation_columns(tmp_path):
    _refused(_file(tmp_path, HEADER + ",r11,r12\n" + ROW + ",1,0\n"),
             r"only some rotation columns, missing r13, r21")


@pytest.mark.parametrize("cell", ["abc", "nan", "inf", "-Infinity", ""])
def test_text_nan_inf_or_blank_cell_names_line_and_column(tmp_path, cell):
    row = ROW.replace("-347.4894", cell)
    _refused(_file(tmp_path, f"{HEADER}\n{ROW}\n{row}\n"), r"line 3, column 'x': expected a")


def test_row_with_too_few_cells(tmp_path):
    _refused(_file(tmp_path, f"{HEADER}\n{ROW}\n1,2,3\n"), r"line 3: expected 8 cells, got 3")


def test_rotation_with_wrong_determinant(tmp_path):
    text = HEADER + R_HEADER + "\n" + ROW + ",1,0,0,0,1,0,0,0,-1\n"
    _refused(_file(tmp_path, text), r"line 2: r11\.\.r33 not a rotation: det\(R\) = -1")


def test_rotation_not_orthogonal(tmp_path):
    text = HEADER + R_HEADER + "\n" + ROW + R_IDENTITY + "\n" + ROW + ",1,0.01,0,0,1,0,0,0,1\n"
    _refused(_file(tmp_path, text), r"line 3: r11\.\.r33 not a rotation: R\^T R differs")


def test_a_proper_rotation_is_accepted(tmp_path):
    m = read_measurements(_file(tmp_path, HEADER + R_HEADER + "\n" + ROW + R_IDENTITY + "\n"),
                          SCHEME)
    assert np.array_equal(m.rotation, np.eye(3)[None])


def test_measurements_arrays_checked():
    with pytest.raises(MeasurementFileError, match=r"expected q \(N, n\) and position \(N, 3\)"):
        Measurements(np.zeros((2, 5)), np.zeros((3, 3)))
    with pytest.raises(MeasurementFileError, match=r"pose 1: not a rotation"):
        Measurements(np.zeros((1, 5)), np.zeros((1, 3)), 2 * np.eye(3)[None])


def test_re_orthonormalised_rotations_are_the_nearest_ones():
    """Rounded exports are made exact: each one equals the polar factor U V^T of its SVD (an
    independent computation) and is a proper rotation to rounding."""
    from scipy.spatial.transform import Rotation

    from course_kin.analysis.calibration.campaigns import orthonormalised

    exact = Rotation.random(500, random_state=3).as_matrix()
    for decimals in (3, 5, 6):
        R = exact.round(decimals)
        X, deviation = orthonormalised(R)
        U, _, Vt = np.linalg.svd(R)
        np.testing.assert_allclose(X, U @ Vt, atol=1e-14)
        np.testing.assert_allclose(np.swapaxes(X, 1, 2) @ X, np.broadcast_to(np.eye(3), X.shape),
                                   atol=1e-14)
        assert np.all(np.linalg.det(X) > 0) and 0 < deviation < 10.0 ** (1 - decimals)
