"""Calibration: campaigns measured with the independent numpy model (tests/conftest.py) are
identified by the package; the recovered errors are compared with the hidden true ones."""


import numpy as np
import pytest

from course_kin.analysis.calibration import (
    identifiability,
    identify,
    minimum_poses,
)
from course_kin.analysis.calibration.campaigns import Measurements
from course_kin.analysis.calibration.design import random_poses, select_poses, simulate
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

L = np.array(SCHEME.nominal_lengths)
NAMES = ["dq1", "dq2", "dq3", "dq4", "dq5", "dl0", "dl1", "dl2", "dl3", "dl4"]


def _campaign(reference, rng, poses=40, noise_mm=0.005, noise_deg=None):
    """Hidden errors up to 0.5 deg and 0.8 mm; a campaign measured with the reference model."""
    dq_deg = rng.uniform(-0.5, 0.5, 5)
    dl = rng.uniform(-0.8, 0.8, 5)
    q = rng.uniform(-np.pi, np.pi, (poses, 5))
    T = reference(q, L, np.deg2rad(dq_deg), dl)[-1]
    p = T[:, :3, 3] + rng.normal(0, noise_mm, (poses, 3))
    R = None
    if noise_deg is not None:
        from scipy.spatial.transform import Rotation

        turn = Rotation.from_rotvec(np.deg2rad(rng.normal(0, noise_deg, (poses, 3)))).as_matrix()
        R = turn @ T[:, :3, :3]
    return np.concatenate([dq_deg, dl]), Measurements(q, p, R)


@pytest.mark.parametrize("seed", range(5))
def test_positions_recover_every_identifiable_error_and_only_dq5_is_invisible(
        fanuc_reference, seed):
    truth, m = _campaign(fanuc_reference, np.random.default_rng(seed))
    result = identify(SCHEME, m)
    assert list(result.parameters) == NAMES
    assert [n for n, ok in zip(NAMES, result.identifiable, strict=True) if not ok] == ["dq5"]
    assert result.null_space == ["dq5"]
    ok = result.identifiable
    assert np.max(np.abs(result.estimate_deg[ok] - truth[ok])) < 0.02
    assert result.estimate_deg[4] == 0.0 and np.isnan(result.std_error_deg[4])
    record = result.as_dict()
    assert record["estimate"][4] is None and record["std_error"][4] is None
    assert record["identifiable"] == [True] * 4 + [False] + [True] * 5
    assert record["poses"] == 40 and "rms_residual_deg" not in record
    assert record["rms_residual_mm"]["after"] < 0.02 < record["rms_residual_mm"]["before"]


@pytest.mark.parametrize("seed", range(5))
def test_full_poses_recover_all_ten(fanuc_reference, seed):
    truth, m = _campaign(fanuc_reference, np.random.default_rng(100 + seed), noise_deg=0.005)
    result = identify(SCHEME, m)
    assert result.used_orientation and all(result.identifiable) and result.null_space == []
    assert np.max(np.abs(result.estimate_deg - truth)) < 0.02
    record = result.as_dict()
    assert set(record) >= {"parameters", "units", "identifiable", "estimate", "std_error",
                           "singular_values", "condition_number", "rms_residual_mm",
                           "rms_residual_deg", "poses"}
    assert record["units"] == ["deg"] * 5 + ["mm"] * 5
    assert record["rms_residual_deg"]["after"] < record["rms_residual_deg"]["before"]
    assert np.isfinite(record["condition_number"])


def test_standard_errors_are_honest(fanuc_reference):
    """Over many campaigns, the error of each estimate divided by its standard error has a
    spread near 1 (the standard errors are neither optimistic nor pessimistic)."""
    rng = np.random.default_rng(7)
    z = []
    for _ in range(30):
        truth, m = _campaign(fanuc_reference, rng, noise_mm=0.05)
        r = identify(SCHEME, m)
        ok = r.identifiable
        z.append((r.estimate_deg[ok] - truth[ok]) / r.std_error_deg[ok])
    spread = np.std(np.concatenate(z))
    assert 0.75 < spread < 1.3


def test_noise_free_campaign_is_recovered_exactly(fanuc_reference, rng):
    truth, m = _campaign(fanuc_reference, rng, poses=12, noise_mm=0.0)
    r = identify(SCHEME, m)
    ok = r.identifiable
    assert np.max(np.abs(r.estimate_deg[ok] - truth[ok])) < 1e-8
    assert r.rms_after < 1e-8


def test_a_second_identification_gives_the_same_result(fanuc_reference, rng):
    """The Jacobian's code is built once and reused: the second call answers the same (its speed
    is measured in benchmarks/bench_calibration.py, never asserted here)."""
    _, m = _campaign(fanuc_reference, rng, noise_deg=0.005)
    first = identify(SCHEME, m)
    second = identify(SCHEME, m)
    np.testing.assert_array_equal(first.estimate_deg, second.estimate_deg)


def test_a_plain_scipy_fit_with_finite_differences_agrees(fanuc_reference, rng):
    """The same least-squares problem solved by scipy on the independent model, finite
    differences for the Jacobian, dq5 left out (invisible): the same estimate."""
    from scipy.optimize import least_squares

    _, m = _campaign(fanuc_reference, rng, poses=25)
    a = identify(SCHEME, m)

    def residuals(x):
        dq = np.deg2rad(np.r_[x[:4], 0.0])
        return (fanuc_reference(m.q, L, dq, x[4:])[-1][:, :3, 3] - m.position).ravel()

    b = least_squares(residuals, np.zeros(9), method="lm", xtol=1e-12, ftol=1e-12)
    np.testing.assert_allclose(a.estimate_deg[a.identifiable], b.x, atol=1e-6)


def test_a_plain_scipy_fit_of_frame_reflector_and_full_poses_agrees(fanuc_reference):
    """A tracker campaign (a measuring frame 1 m away turned 10 deg, a reflector offset, full
    poses): scipy's least_squares on the independent model, with the measuring frame as a
    rotation vector and a translation and the parameters identify holds left out, reaches the
    same fit."""
    from scipy.optimize import least_squares
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(11)
    dq_deg, dl = rng.uniform(-0.5, 0.5, 5), rng.uniform(-0.8, 0.8, 5)
    turn = Rotation.from_rotvec(np.deg2rad(10) * np.array([1.0, -2.0, 0.5]) / np.sqrt(5.25))
    t, u = np.array([700.0, -600.0, 380.0]), np.array([30.0, 20.0, 80.0])
    q = rng.uniform(-np.pi, np.pi, (30, 5))
    T = fanuc_reference(q, L, np.deg2rad(dq_deg), dl)[-1]
    p = (T[:, :3, 3] + T[:, :3, :3] @ u) @ turn.as_matrix().T + t + rng.normal(0, 0.01, (30, 3))
    R = Rotation.from_rotvec(np.deg2rad(rng.normal(0, 0.01, (30, 3)))).as_matrix() \
        @ turn.as_matrix() @ T[:, :3, :3]
    noise = {"noise_mm": 0.01, "noise_deg": 0.01}
    a = identify(SCHEME, Measurements(q, p, R), base=True, tool=True, **noise)
    fitted = a.identifiability.fitted[:10]                  # the kinematic errors identify fits

    def residuals(x):
        e = np.zeros(10)
        e[fitted] = x[:fitted.sum()]
        w, tb, ub = x[-9:-6], x[-6:-3], x[-3:]
        RB = Rotation.from_rotvec(np.deg2rad(w)).as_matrix()
        F = fanuc_reference(q, L, np.deg2rad(e[:5]), e[5:])[-1]        # every pose at once
        moved = (F[:, :3, 3] + F[:, :3, :3] @ ub) @ RB.T + tb - p
        gap = Rotation.from_matrix(RB @ F[:, :3, :3] @ np.swapaxes(R, 1, 2)).as_rotvec(
            degrees=True)
        return (np.concatenate([moved, gap], axis=1) / 0.01).ravel()   # pose by pose

    start = np.r_[np.zeros(fitted.sum()), turn.as_rotvec(degrees=True) + 0.5, t + 5.0, u - 3.0]
    b = least_squares(residuals, start, method="lm", xtol=1e-14, ftol=1e-14, x_scale="jac")
    assert b.success and np.sqrt(np.mean(b.fun**2)) < 1.5
    np.testing.assert_allclose(a.estimate_deg[fitted], b.x[:fitted.sum()], atol=1e-6)
    RB = Rotation.from_rotvec(np.deg2rad(b.x[-9:-6])).as_matrix()
    np.testing.assert_allclose(a.base_rotation, RB, atol=1e-8)
    np.testing.assert_allclose(a.base_translation, b.x[-6:-3], atol=1e-5)
    np.testing.assert_allclose(a.tool_offset, b.x[-3:], atol=1e-5)


def test_simulate_matches_the_reference_model(fanuc_reference):
    dq, dl = np.deg2rad([0.3, -0.2, 0.1, 0.4, -0.5]), np.array([0.5, -0.8, 0.2, 0.1, -0.3])
    m = simulate(SCHEME, dq, dl, poses=6, orientation=True, seed=3)
    for qi, pi, Ri in zip(m.q, m.position, m.rotation, strict=True):
        T = fanuc_reference(qi, L, dq, dl)[-1]
        np.testing.assert_allclose(pi, T[:3, 3], atol=1e-9)
        np.testing.assert_allclose(Ri, T[:3, :3], atol=1e-12)
    again = simulate(SCHEME, dq, dl, poses=6, noise_mm=0.1, seed=3)
    assert np.array_equal(again.q, m.q)                        # seeded
    assert 0.01 < np.std(again.position - m.position) < 0.3     # noise of the size asked


def test_identifiability_of_random_poses():
    q = random_poses(SCHEME, 25, seed=2)
    pos = identifiability(SCHEME, q)
    full = identifiability(SCHEME, q, orientation=True)
    assert pos.rank == 9 and pos.null_space == ["dq5"]
    assert pos.singular_values[-1] < 1e-8 * pos.singular_values[0]
    assert full.rank == 10 and full.null_space == []
    assert full.observability_index > 0 and full.smallest_singular_value > 0


def test_a_combination_in_the_null_space_is_named():
    """At q2 = q3 = q4 = 0 and q5 = 0 everywhere, dq2, dq3, dq4 turn the same way: their
    orientation columns coincide, so combinations of them fall into the null space."""
    q = np.zeros((10, 5))
    q[:, 0] = np.linspace(-1, 1, 10)
    ident = identifiability(SCHEME, q, orientation=True)
    assert ident.rank < 10
    assert any(" " in name for name in ident.null_space)       # a combination, not one name
    assert int(np.sum(~ident.fitted)) == 10 - ident.rank
    assert int(np.sum(~ident.identifiable)) >= 10 - ident.rank


def test_selected_poses_identify_as_well_as_many_random_ones(fanuc_reference):
    """In a workspace of +-30 deg per joint, 12 poses chosen out of 500 candidates identify the
    errors about as well as 25 random ones, and clearly better than 12 random ones."""
    limit = np.pi / 6
    candidates = random_poses(SCHEME, 500, seed=5, limit=limit)
    chosen = select_poses(SCHEME, candidates, 12)
    assert len(set(chosen.tolist())) == 12
    o_chosen = identifiability(SCHEME, candidates[chosen]).observability_index
    o_random = identifiability(SCHEME, random_poses(SCHEME, 12, seed=6, limit=limit))
    assert o_chosen > 1.1 * o_random.observability_index
    rng = np.random.default_rng(11)
    dq_deg, dl = rng.uniform(-0.5, 0.5, 5), rng.uniform(-0.8, 0.8, 5)
    truth = np.concatenate([dq_deg, dl])

    def error(q, seed):
        noise = np.random.default_rng(seed)
        T = fanuc_reference(q, L, np.deg2rad(dq_deg), dl)[-1]
        r = identify(SCHEME, Measurements(q, T[:, :3, 3] + noise.normal(0, 0.05, (len(q), 3))))
        return np.sqrt(np.mean((r.estimate_deg - truth)[r.identifiable] ** 2))

    seeds = range(20)
    chosen_err = np.median([error(candidates[chosen], s) for s in seeds])
    random25 = np.median([error(random_poses(SCHEME, 25, seed=50 + s, limit=limit), s)
                          for s in seeds])
    random12 = np.median([error(random_poses(SCHEME, 12, seed=80 + s, limit=limit), s)
                          for s in seeds])
    assert chosen_err < 1.2 * random25
    assert random12 > 1.3 * chosen_err


def test_refusals():
    m = simulate(SCHEME, np.zeros(5), np.zeros(5), poses=3, seed=0)
    assert minimum_poses(SCHEME, False) == 4
    with pytest.raises(ValueError, match=r"at least 4 poses to identify 10 unknowns, got 3"):
        identify(SCHEME, m)
    with pytest.raises(ValueError, match=r"orientation: expected measured rotations"):
        identify(SCHEME, simulate(SCHEME, np.zeros(5), np.zeros(5), poses=5), orientation=True)
    with pytest.raises(TypeError, match=r"measurements: expected Measurements"):
        identify(SCHEME, np.zeros((5, 8)))
    with pytest.raises(TypeError, match=r"scheme: expected a KinematicScheme"):
        identify("fanuc", m)
    with pytest.raises(ValueError, match=r"count: expected an integer 1\.\.5"):
        select_poses(SCHEME, random_poses(SCHEME, 5, seed=0), 6)
    with pytest.raises(ValueError, match=r"noise_mm: expected a finite number >= 0"):
        simulate(SCHEME, np.zeros(5), np.zeros(5), noise_mm=-1)
    with pytest.raises(ValueError, match=r"poses: expected a positive integer"):
        simulate(SCHEME, np.zeros(5), np.zeros(5), poses=0)


def test_report_table_names_the_unidentifiable():
    m = simulate(SCHEME, np.deg2rad([0.1] * 5), [0.1] * 5, poses=10, noise_mm=0.001, seed=4)
    text = identify(SCHEME, m).table()
    assert "dq5" in text and "unidentifiable, held at 0" in text and "null space: dq5" in text


def test_csv_campaign_end_to_end_and_json_is_strict(tmp_path, fanuc_reference):
    """simulate -> CSV -> read -> identify -> JSON: what `course-kin calibrate` will do."""
    import json

    from course_kin.analysis.calibration.campaigns import read_measurements, write_measurements

    dq, dl = np.deg2rad([0.2, -0.3, 0.1, 0.4, -0.25]), np.array([0.5, -0.6, 0.2, 0.1, -0.3])
    path = tmp_path / "campaign.csv"
    write_measurements(path, SCHEME, simulate(SCHEME, dq, dl, poses=20, noise_mm=0.001,
                                              noise_deg=0.001, orientation=True, seed=9))
    m = read_measurements(path, SCHEME)
    T = fanuc_reference(m.q[0], L, dq, dl)[-1]
    assert np.max(np.abs(m.position[0] - T[:3, 3])) < 0.01
    record = json.loads(json.dumps(identify(SCHEME, m).as_dict(), allow_nan=False))
    truth = np.concatenate([np.rad2deg(dq), dl])
    assert np.max(np.abs(np.array(record["estimate"]) - truth)) < 0.01
    assert len(record["singular_values"]) == 10 and record["poses"] == 20
    positions = json.dumps(identify(SCHEME, Measurements(m.q, m.position)).as_dict(),
                           allow_nan=False)
    assert json.loads(positions)["estimate"][4] is None
