"""How a calibration fit ends: every solve says whether it converged (as scipy's
``OptimizeResult``), the model is not changed by a solve, and a fit that did not converge says
so on stderr and in the JSON.

The campaigns are measured with the independent numpy model of tests/conftest.py, and the
converged fit is checked against scipy's ``least_squares`` on that same independent model.
"""

import csv
import json

import numpy as np
import pytest
from scipy.optimize import least_squares

from course_kin.analysis.calibration import Measurements, identify, solver
from course_kin.analysis.calibration.model import Model, State
from course_kin.cli.main import main
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

L = np.array(SCHEME.nominal_lengths)
TRUE_DQ = np.deg2rad([0.3, -0.45, 0.2, 0.5, -0.35])
TRUE_DL = np.array([0.6, -0.8, 0.4, -0.2, 0.75])


def _campaign(fanuc_reference, poses=40, noise=0.01, seed=5):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (poses, 5))
    p = fanuc_reference(q, L, TRUE_DQ, TRUE_DL)[-1][:, :3, 3]
    return Measurements(q, p + rng.normal(0, noise, p.shape))


def _scipy_fit(fanuc_reference, m):
    """The positions-only least-squares fit of dq1-dq4 and dl0-dl4 (dq5 is invisible from
    positions) by scipy on the independent model: deg and mm."""
    def residuals(x):
        dq = np.deg2rad(np.r_[x[:4], 0.0])
        return (fanuc_reference(m.q, L, dq, x[4:])[-1][:, :3, 3] - m.position).ravel()

    return least_squares(residuals, np.zeros(9), xtol=1e-14, ftol=1e-14, gtol=1e-14).x


def test_a_converged_fit_says_so_and_is_scipys_fit(fanuc_reference):
    m = _campaign(fanuc_reference)
    result = identify(SCHEME, m)
    report = result.solver
    assert result.success and report.success and report.status in (1, 2)
    assert result.message.startswith("converged") and result.message == report.message
    assert report.passes >= report.solves >= 1 and report.iterations >= 1
    assert np.isfinite(report.cost) and report.step < 1e-2      # in standard deviations
    assert not any("converge" in w for w in result.warnings)
    expected = _scipy_fit(fanuc_reference, m)
    ok = result.identifiable
    assert list(ok) == [True] * 4 + [False] + [True] * 5
    np.testing.assert_allclose(result.estimate_deg[ok], expected, atol=1e-6)
    record = result.as_dict()
    assert record["success"] is True and record["message"] == result.message
    assert record["solver"]["passes"] == report.passes
    assert "solver: converged" in result.table()


def test_an_iteration_cap_of_one_is_not_converged(fanuc_reference, monkeypatch):
    monkeypatch.setattr(solver, "ITERATIONS", 1)
    result = identify(SCHEME, _campaign(fanuc_reference))
    assert not result.success and result.status == 0
    assert result.message.startswith("not converged") and "iteration cap" in result.message
    assert result.warnings[0].startswith("the fit did not converge in ")
    record = json.loads(json.dumps(result.as_dict(), allow_nan=False))
    assert record["success"] is False and record["solver"]["status"] == 0
    assert record["warnings"][0] == result.warnings[0]


def test_a_solve_leaves_the_model_as_it_was(fanuc_reference):
    m = _campaign(fanuc_reference, poses=12)
    model = Model(SCHEME, m, L, False, False, False, 0.01, 1.0)
    before = dict(vars(model))
    start = State.zero(model.k)
    active = np.array([True] * 4 + [False] + [True] * 5)
    out = solver.solve(model, start, active)
    assert vars(model).keys() == before.keys()
    assert all(vars(model)[k] is v for k, v in before.items())
    assert not hasattr(model, "last") and not hasattr(model, "version")
    assert np.all(start.e == 0) and out.state is not start and out.last.state is out.state
    assert out.success and out.nfev >= out.nit >= 1


def _write(path, m):
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["q1", "q2", "q3", "q4", "q5", "x", "y", "z"])
        for q, p in zip(np.rad2deg(m.q), m.position, strict=True):
            writer.writerow([repr(float(v)) for v in (*q, *p)])
    return path


@pytest.mark.parametrize("cap", [None, 1])
def test_calibrate_json_says_whether_the_fit_converged(fanuc_reference, tmp_path, capsys,
                                                        monkeypatch, cap):
    if cap is not None:
        monkeypatch.setattr(solver, "ITERATIONS", cap)
    path = _write(tmp_path / "c.csv", _campaign(fanuc_reference))
    code = main(["calibrate", str(path), "--json"])
    out, err = capsys.readouterr()
    record = json.loads(out)
    assert code == 0
    assert record["success"] is (cap is None) and record["solver"]["success"] is (cap is None)
    if cap is None:
        assert err == "" and record["message"].startswith("converged")
    else:
        lines = err.splitlines()
        assert sum(line.startswith("warning: the fit did not converge") for line in lines) == 1
        assert record["message"].startswith("not converged")


@pytest.mark.parametrize("seed", [7, 8, 9])
def test_frames_turned_180_degrees_are_never_a_clean_fit(fanuc_reference, seed):
    """Every measured tool frame turned 180 degrees about its x axis: no model of the errors
    explains it. The fit used to read 'passes 123, chi2/dof 1.03' and nothing else; now the
    residual reads 180 degrees (not 0), and whether or not the solver stops, the result says
    the model misses a rotation of the measured frame."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (40, 5))
    T = fanuc_reference(q, L, TRUE_DQ, TRUE_DL)[-1]
    flip = np.diag([1.0, -1.0, -1.0])
    m = Measurements(q, T[:, :3, 3] + rng.normal(0, 0.01, (40, 3)), T[:, :3, :3] @ flip)
    result = identify(SCHEME, m)
    assert result.rms_deg_before > 179.0            # 180 degrees reads as 180, not as 0
    said = " ".join(result.warnings)
    assert "in orientation" in said and "a rotation of the measured frame" in said
    assert result.success or result.warnings[0].startswith("the fit did not converge")


def _angles_near_pi():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(3)
    axes = rng.normal(size=(60, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.pi - np.r_[0.0, 1e-12, 1e-9, 1e-6, 1e-3, 0.02, 0.05, rng.uniform(0, np.pi, 53)]
    return Rotation.from_rotvec(axes * angles[:, None]), axes * angles[:, None]


def test_the_calibration_rotation_error_is_right_up_to_180_degrees():
    """Against scipy's rotation vectors: the residual's rotation log at and near pi."""
    from scipy.spatial.transform import Rotation

    from course_kin.analysis.calibration.model import rotvec_planes

    turn, w = _angles_near_pi()
    base = Rotation.random(len(w), random_state=4)
    A = np.moveaxis((turn * base).as_matrix(), 0, -1)
    B = np.moveaxis(base.as_matrix(), 0, -1)
    got = rotvec_planes(A, B).T
    angle = np.linalg.norm(w, axis=1)
    np.testing.assert_allclose(np.linalg.norm(got, axis=1), angle, atol=1e-9)
    same = np.abs(angle - np.pi) > 1e-6                  # at pi the sign of the axis is free
    np.testing.assert_allclose(got[same], w[same], atol=1e-8)
    axis_dot = np.abs(np.einsum("ij,ij->i", got, w)) / angle**2
    np.testing.assert_allclose(axis_dot, 1.0, atol=1e-9)


def _tracker_model(state_errors_deg, fanuc_reference, exact):
    """A model with base, tool and orientations on 8 poses; the measurements made by the
    model itself at a known state (``exact``: zero residual) or far from it."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(11)
    q = rng.uniform(-np.pi, np.pi, (8, 5))
    probe = Model(SCHEME, Measurements(q, np.zeros((8, 3)), np.broadcast_to(np.eye(3),
                                                                          (8, 3, 3))),
                  L, True, True, True, 0.01, 0.01)
    state = State(np.array(state_errors_deg, dtype=float),
                  Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix(),
                  np.array([800.0, -300.0, 200.0]), np.array([20.0, -10.0, 60.0]))
    p, R = probe.predict(q, state)
    if not exact:
        p = p + rng.normal(0, 5.0, p.shape)
        R = Rotation.from_rotvec(rng.normal(0, 0.3, (8, 3))).as_matrix() @ R
    model = Model(SCHEME, Measurements(q, p, R), L, True, True, True, 0.01, 0.02)
    return model, state


def _stacked(model, state):
    rp, rw = model.residuals(slice(None), state)
    return np.concatenate([rp.ravel() / model.noise_mm, rw.ravel() / model.noise_deg])


def _fd_jacobian(model, state, h=1e-6):
    cols = []
    for j in range(model.p):
        d = np.zeros(model.p)
        d[j] = h
        cols.append((_stacked(model, model.step(state, d))
                     - _stacked(model, model.step(state, -d))) / (2 * h))
    return np.array(cols).T


def _analytic(model, state):
    T = model.frames(slice(None), state)
    pos, rot = model.jacobian(slice(None), state, T)
    return np.concatenate([pos.reshape(model.p, -1) / model.noise_mm,
                           rot.reshape(model.p, -1) / model.noise_deg], axis=1).T


def test_the_jacobian_is_exact_at_zero_residual(fanuc_reference):
    errors = [0.3, -0.2, 0.1, 0.4, -0.3, 0.5, -0.4, 0.2, 0.1, -0.6]
    model, state = _tracker_model(errors, fanuc_reference, exact=True)
    assert np.abs(_stacked(model, state)).max() < 1e-6
    np.testing.assert_allclose(_analytic(model, state), _fd_jacobian(model, state),
                               atol=2e-4, rtol=1e-6)


def test_away_from_a_fit_the_gradient_is_exact(fanuc_reference):
    """Far from a fit (5 mm, 17 degrees of residual) the position columns of the errors, the
    tool and the base translation are still the derivatives, and J^T r is the gradient."""
    errors = [0.3, -0.2, 0.1, 0.4, -0.3, 0.5, -0.4, 0.2, 0.1, -0.6]
    model, state = _tracker_model(errors, fanuc_reference, exact=False)
    J, F = _analytic(model, state), _fd_jacobian(model, state)
    r = _stacked(model, state)
    rows = 3 * len(model.m)
    exact_cols = [*range(model.k), model.k, model.k + 1, model.k + 2, *range(model.p - 3,
                                                                              model.p)]
    np.testing.assert_allclose(J[:rows, exact_cols], F[:rows, exact_cols], atol=2e-4, rtol=1e-6)
    g, g_fd = J.T @ r, F.T @ r
    np.testing.assert_allclose(g, g_fd, rtol=1e-6, atol=1e-6 * np.abs(g_fd).max())
    assert np.abs(J - F).max() > 1.0                    # the other columns are not exact here
