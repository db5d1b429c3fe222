"""Compensation checked against the independent numpy model of tests/conftest.py."""

import numpy as np
import pytest

from course_kin.analysis.compensation import compensate
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
from paper_numbers import PAPER_DL_MM, PAPER_DQ_DEG, PAPER_POSE_DEG

L = np.array(SCHEME.nominal_lengths)


def _errors(reference, angle, q, command, dq, dl):
    nominal = reference(q, L)[-1]
    real = reference(command, L, dq, dl)[-1]
    return (np.linalg.norm(real[:3, 3] - nominal[:3, 3]),
            angle(nominal[:3, :3], real[:3, :3]))


@pytest.mark.parametrize("seed", range(4))
def test_random_poses_exact_in_position_and_orientation_never_worse(
        fanuc_reference, rotation_angle, seed):
    rng = np.random.default_rng(seed)
    dq = np.deg2rad(rng.uniform(-0.5, 0.5, 5))
    dl = rng.uniform(-0.8, 0.8, 5)
    q = rng.uniform(-np.pi, np.pi, (10, 5))
    result = compensate(SCHEME, q, dq, dl)
    assert result.command.shape == (10, 5)
    for i in range(10):
        pos_before, ori_before = _errors(fanuc_reference, rotation_angle, q[i], q[i], dq, dl)
        pos_after, ori_after = _errors(fanuc_reference, rotation_angle, q[i],
                                       result.command[i], dq, dl)
        assert pos_before > 1e-3
        assert pos_after < 1e-6
        assert ori_after <= ori_before
        if abs(np.cos(q[i, 2])) > 0.2:
            # Away from the stretched elbow (q3 = +-90 deg) the FANUC is exact in both
            # (DESIGN.md); near it the corrected arm may lack the reach to keep both exact.
            assert ori_after < 1e-6
        assert result.position_error_before[i] == pytest.approx(pos_before, rel=1e-9)
        assert result.orientation_error_before_deg[i] == pytest.approx(ori_before, rel=1e-6)


def test_paper_pose_and_json_record(fanuc_reference, rotation_angle):
    q = np.deg2rad(PAPER_POSE_DEG)
    dq, dl = np.deg2rad(PAPER_DQ_DEG), np.array(PAPER_DL_MM)
    result = compensate(SCHEME, q, dq, dl)
    pos_after, ori_after = _errors(fanuc_reference, rotation_angle, q, result.command, dq, dl)
    assert pos_after < 1e-6 and ori_after < 1e-6
    record = result.as_dict()
    assert set(record) >= {"command_deg", "position_error_mm", "orientation_error_deg"}
    assert len(record["command_deg"]) == 5
    assert record["position_error_mm"]["before"] > 1.0 > 1e-6 > record["position_error_mm"]["after"]
    assert set(record["orientation_error_deg"]) == {"before", "after"}
    assert "pos before" in result.table()


def test_no_errors_no_correction():
    q = np.deg2rad(PAPER_POSE_DEG)
    result = compensate(SCHEME, q, np.zeros(5), np.zeros(5))
    np.testing.assert_allclose(result.command, q, atol=1e-12)
    assert result.position_error_before == 0.0


def test_refusals():
    with pytest.raises(ValueError, match=r"dq"):
        compensate(SCHEME, np.zeros(5), np.zeros(4), np.zeros(5))
    with pytest.raises(TypeError, match=r"scheme: expected a KinematicScheme"):
        compensate(None, np.zeros(5), np.zeros(5), np.zeros(5))


def test_batch_json_record_is_strict():
    import json

    q = np.deg2rad([[45.0, 12.0, 22.5, -15.0, 90.0], [0.0, 30.0, 45.0, -30.0, 0.0]])
    record = json.loads(json.dumps(
        compensate(SCHEME, q, np.deg2rad(PAPER_DQ_DEG), PAPER_DL_MM).as_dict(), allow_nan=False))
    assert np.array(record["command_deg"]).shape == (2, 5)
    assert len(record["position_error_mm"]["after"]) == 2
    assert max(record["orientation_error_deg"]["after"]) < 1e-6
