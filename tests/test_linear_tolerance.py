"""The first-order tolerance prediction (rad, mm) against the Monte Carlo and cases by hand."""

import re

import numpy as np
import pytest

from course_kin.analysis import linear_tolerance as lt
from course_kin.analysis import tolerance as tl
from course_kin.robots import fanuc_lr_mate_100ib as fanuc

SCHEME = fanuc.SCHEME
Q = np.deg2rad([45.0, 12.0, 22.5, -15.0, 90.0])     # the paper's pose


def test_one_joint_on_a_known_lever():
    """Stretched out (q = 0), only q1 errs: |J_p e| = 595 mm |dq1|, |J_w e| = |dq1|."""
    tol = tl.tolerances(SCHEME, [0.002, 0, 0, 0, 0], 0.0)
    for dist, sigma in (("uniform", 0.002 / np.sqrt(3)), ("normal", 0.002 / 3)):
        p = lt.linear_prediction(SCHEME, np.zeros(5), tol, dist)
        assert p.position_rms == pytest.approx(595.0 * sigma, rel=1e-12)
        assert p.orientation_rms == pytest.approx(sigma, rel=1e-12)
        assert p.position_worst == pytest.approx(595.0 * 0.002, rel=1e-12)
        assert p.orientation_worst == pytest.approx(0.002, rel=1e-12)
        assert p.valid and p.note == ""


def test_lengths_alone_add_in_quadrature():
    """Every length column of J_p is a unit vector: rms^2 = 5 sigma^2 at any pose."""
    p = lt.linear_prediction(SCHEME, Q, tl.tolerances(SCHEME, 0.0, 0.1))
    assert p.position_rms == pytest.approx(np.sqrt(5) * 0.1 / np.sqrt(3), rel=1e-12)
    assert p.orientation_rms == 0.0


def test_linear_prediction_matches_small_tolerances():
    tol = tl.tolerances(SCHEME, np.deg2rad(0.01), 0.01)
    mc = tl.monte_carlo(SCHEME, Q, tol[:5], tol[5:], samples=50_000, seed=2)
    lin = lt.linear_prediction(SCHEME, Q, tol)
    assert lin.position_rms == pytest.approx(mc.position.rms, rel=0.01)
    assert lin.orientation_rms == pytest.approx(mc.orientation.rms, rel=0.01)
    assert mc.position.max <= lin.position_worst * 1.001
    assert np.all(np.linalg.eigvalsh(lin.position_covariance) >= -1e-12)


def test_analyse_gives_both_and_the_cli_json():
    a = lt.analyse(SCHEME, Q, np.deg2rad(0.05), 0.1, samples=2000, seed=0)
    alone = lt.linear_prediction(SCHEME, Q, a.monte_carlo.tolerances)
    assert a.linear.as_dict() == alone.as_dict()
    d = a.as_dict()
    assert {"position_error_mm", "orientation_error_deg", "linear_prediction"} <= set(d)
    lin = d["linear_prediction"]
    assert lin["orientation_rms_deg"] == pytest.approx(np.degrees(a.linear.orientation_rms))
    assert lin["position_rms_mm"] == a.linear.position_rms
    assert lin["valid"] is True and lin["note"] == ""


@pytest.mark.parametrize("tol_dq, tol_dl, what", [
    (np.deg2rad(11.0), 0.1, "joint tolerance up to 11 deg exceeds 10 deg"),
    (0.0, 1000.0, "exceeds the arm's reach 1195 mm"),
    (1e9, 1e9, "joint tolerance up to 5.73e\\+10 deg"),
])
def test_beyond_the_first_order_range_is_flagged(tol_dq, tol_dl, what):
    p = lt.linear_prediction(SCHEME, Q, tl.tolerances(SCHEME, tol_dq, tol_dl))
    assert not p.valid
    assert p.note.startswith("beyond the first-order model's range")
    assert re.search(what, p.note), p.note


def test_ten_degrees_is_still_valid():
    p = lt.linear_prediction(SCHEME, Q, tl.tolerances(SCHEME, np.deg2rad(10.0), 0.1))
    assert p.valid


def test_overflow_is_refused():
    with pytest.raises(ValueError, match="linear_prediction: expected finite results"):
        lt.linear_prediction(SCHEME, Q, tl.tolerances(SCHEME, 0.0, 1e300))


def test_tightening_ranks_every_parameter():
    rows = lt.tightening_gains(SCHEME, Q, tl.tolerances(SCHEME, np.deg2rad(0.05), 0.1))
    assert len(rows) == 10
    values = [round(r["position_rms"], 12) for r in rows]   # ties within rounding: either order
    assert values == sorted(values)
    # dq5 turns the tool about its own point: halving its band changes no position error
    full = lt.linear_prediction(SCHEME, Q, tl.tolerances(SCHEME, np.deg2rad(0.05), 0.1))
    dq5 = next(r for r in rows if r["name"] == "dq5")
    assert dq5["position_rms"] == pytest.approx(full.position_rms, rel=1e-12)


@pytest.mark.parametrize("tol, error, match", [
    ([0.1] * 3, ValueError, r"tol: expected shape \(\.\.\., 10\)"),
    ([-0.1] + [0.1] * 9, ValueError, "tol: expected 10 non-negative tolerances"),
    (["a"] * 10, TypeError, "tol: expected real numbers"),
])
def test_bad_tolerances(tol, error, match):
    with pytest.raises(error, match=match):
        lt.linear_prediction(SCHEME, Q, tol)


def test_bad_scheme():
    with pytest.raises(TypeError, match="scheme: expected a KinematicScheme, got str"):
        lt.linear_prediction("fanuc", Q, [0.1] * 10)


def test_one_analysis_checks_the_scheme_and_the_arrays_once(monkeypatch):
    """Validate once: the public call checks its scheme and its arrays; below it, functions
    trust them (counted on every module of the package that holds the checks)."""
    import sys

    import numpy as np

    from course_kin import _validate
    from course_kin.analysis.linear_tolerance import analyse
    from course_kin.model import scheme as scheme_module
    from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

    analyse(SCHEME, np.zeros(5), 0.001, 0.1, samples=100)   # every module loaded first
    calls = {"scheme": 0, "array": 0}

    def counted(kind, function):
        def wrapper(*args, **kwargs):
            calls[kind] += 1
            return function(*args, **kwargs)
        return wrapper

    check, array = scheme_module.check_scheme, _validate.real_array
    for module in [m for name, m in sys.modules.items() if name.startswith("course_kin")]:
        if getattr(module, "check_scheme", None) is check:
            monkeypatch.setattr(module, "check_scheme", counted("scheme", check))
        if getattr(module, "real_array", None) is array:
            monkeypatch.setattr(module, "real_array", counted("array", array))
    analyse(SCHEME, np.zeros(5), 0.001, 0.1, samples=100_000, chunk_size=1000)
    assert calls["scheme"] == 1
    assert calls["array"] <= 6   # q, l, two bands, the nominal pose and its rotation: not per chunk
