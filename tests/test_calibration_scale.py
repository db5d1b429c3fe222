"""The paths a large campaign takes: blocks of poses, and a fit on a seeded sample before the
whole set (in use above 20,000 poses; made small here so a test can afford it). Each must give
the fit of the whole set: the same least-squares solution (it is unique), the same outliers.

The campaigns are measured with the independent numpy model of tests/conftest.py.
"""

import numpy as np
import pytest

from course_kin.analysis.calibration import fit, identify, model
from course_kin.analysis.calibration.campaigns import Measurements
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

L = np.array(SCHEME.nominal_lengths)
TRUE = np.r_[0.3, -0.45, 0.2, 0.5, -0.35, 0.6, -0.8, 0.4, -0.2, 0.75]   # deg, mm
NOISE_MM, NOISE_DEG = 0.01, 0.01
REFLECTOR = np.array([30.0, 20.0, 80.0])


def _campaign(reference, poses, seed, orientation=False, reflector=False, outliers=()):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (poses, 5))
    T = reference(q, L, np.deg2rad(TRUE[:5]), TRUE[5:])[-1]
    p = T[:, :3, 3] + (T[:, :3, :3] @ REFLECTOR if reflector else 0.0)
    p = p + rng.normal(0, NOISE_MM, p.shape)
    p[list(outliers)] += [2.0, -3.0, 1.5]            # the reflector lost its line of sight
    R = None
    if orientation:
        from scipy.spatial.transform import Rotation

        w = np.deg2rad(rng.normal(0, NOISE_DEG, (poses, 3)))
        R = Rotation.from_rotvec(w).as_matrix() @ T[:, :3, :3]
    return Measurements(q, p, R)


def _fit(m, monkeypatch, presolve=None, block=None, **options):
    with monkeypatch.context() as patch:
        if presolve is not None:
            patch.setattr(fit, "PRESOLVE_POSES", presolve)
        if block is not None:
            patch.setattr(model, "BLOCK_POSES", block)
        return identify(SCHEME, m, **options)


def _same_fit(a, b, within_std):
    assert a.null_space == b.null_space
    ok = a.identifiable
    assert np.array_equal(ok, b.identifiable)
    gap = np.abs(a.estimate_deg[ok] - b.estimate_deg[ok]) / a.std_error_deg[ok]
    assert gap.max() < within_std, gap
    np.testing.assert_allclose(b.std_error_deg[ok], a.std_error_deg[ok], rtol=1e-3)


@pytest.mark.parametrize("orientation", [False, True])
def test_a_sample_first_then_the_whole_set_gives_the_whole_sets_fit(
        fanuc_reference, monkeypatch, orientation):
    m = _campaign(fanuc_reference, 2000, seed=1, orientation=orientation)
    noise = {"noise_mm": NOISE_MM, "noise_deg": NOISE_DEG if orientation else None}
    whole = _fit(m, monkeypatch, **noise)                              # 2,000 < 20,000
    sampled = _fit(m, monkeypatch, presolve=250, block=300, **noise)   # a sample, 7 blocks
    _same_fit(whole, sampled, within_std=1e-3)
    ok = whole.identifiable
    assert np.all(np.abs(sampled.estimate_deg[ok] - TRUE[ok]) < 4 * sampled.std_error_deg[ok])


def test_noise_estimated_on_the_sample_still_gives_honest_standard_errors(
        fanuc_reference, monkeypatch):
    m = _campaign(fanuc_reference, 2000, seed=2, orientation=True)
    whole = _fit(m, monkeypatch)
    sampled = _fit(m, monkeypatch, presolve=400)
    assert sampled.noise_mm == pytest.approx(NOISE_MM, rel=0.1)
    assert sampled.noise_deg == pytest.approx(NOISE_DEG, rel=0.1)
    ok = whole.identifiable
    gap = np.abs(whole.estimate_deg[ok] - sampled.estimate_deg[ok]) / whole.std_error_deg[ok]
    assert gap.max() < 0.1, gap                 # weights from the sample: nearly the same fit
    np.testing.assert_allclose(sampled.std_error_deg, whole.std_error_deg, rtol=0.05)


def test_a_large_robust_fit_names_the_outliers_the_whole_set_has(fanuc_reference, monkeypatch):
    planted = [17, 404, 405, 1200, 1999]
    m = _campaign(fanuc_reference, 2000, seed=3, reflector=True, outliers=planted)
    options = {"tool": True, "robust": True, "noise_mm": NOISE_MM}
    whole = _fit(m, monkeypatch, **options)
    sampled = _fit(m, monkeypatch, presolve=300, block=512, **options)
    assert list(whole.outliers) == planted and list(sampled.outliers) == planted
    _same_fit(whole, sampled, within_std=1e-3)
    np.testing.assert_allclose(sampled.tool_offset, whole.tool_offset, atol=1e-6)
    assert sampled.rms_after < 2 * NOISE_MM * np.sqrt(3)


def test_blocks_of_poses_change_nothing_but_rounding(fanuc_reference, monkeypatch):
    m = _campaign(fanuc_reference, 300, seed=4, orientation=True, reflector=True)
    one = _fit(m, monkeypatch, tool=True)
    many = _fit(m, monkeypatch, block=7, tool=True)
    assert one.null_space == many.null_space and one.outliers == many.outliers
    np.testing.assert_allclose(many.estimate_deg, one.estimate_deg, rtol=0, atol=1e-9)
    np.testing.assert_allclose(many.std_error_deg, one.std_error_deg, rtol=1e-9)
    np.testing.assert_allclose(many.residuals_mm, one.residuals_mm, rtol=0, atol=1e-9)
