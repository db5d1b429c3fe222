"""Saving a comparison: JSON reads back the numbers, the text table shows the paper's."""

import json

import numpy as np
import pytest

from course_kin.analysis.comparison import paper_case
from course_kin.teaching import tables as reports


def test_json_round_trip(tmp_path):
    case = paper_case()
    json_path, text_path = reports.save_comparison(case, tmp_path / "sub" / "case", {"seed": 1})
    assert json_path == tmp_path / "sub" / "case.json"
    assert text_path == tmp_path / "sub" / "case.txt"
    record = json.loads(json_path.read_text())
    np.testing.assert_array_equal(record["nominal"], case.nominal)
    np.testing.assert_array_equal(record["real"], case.real)
    np.testing.assert_array_equal(record["delta"], case.nominal - case.real)
    assert record["position_error_mm"]["norm"] == pytest.approx(case.position_error_mm)
    assert record["orientation_error_deg"]["angle"] == pytest.approx(case.orientation_error_deg)
    assert record["input"] == {"seed": 1}
    assert "nominal - real" in record["sign"]


def test_text_shows_paper_numbers(tmp_path):
    _, text_path = reports.save_comparison(paper_case(), str(tmp_path / "case.txt"))
    text = text_path.read_text()
    for number in ("-347.4894", "794.2528", "-348.2283", "797.1329", "0.7389", "-2.8801"):
        assert number in text
    assert text.endswith("\n")


def test_table_lists_inputs():
    text = reports.comparison_table(paper_case(), {"q_deg": [45, 12]})
    assert "q_deg = [45, 12]" in text


def test_bad_input(tmp_path):
    with pytest.raises(TypeError, match="case: expected a PoseComparison"):
        reports.comparison_record(np.eye(4))
    with pytest.raises(TypeError, match="inputs: expected a dict"):
        reports.comparison_table(paper_case(), [1])
    with pytest.raises(TypeError, match="path: expected a file path"):
        reports.save_comparison(paper_case(), 3)


# --- sensitivity and tolerance tables ----------------------------------------------------------

NAMES2 = ["dq1", "dl0"]
JP = np.array([[2.0, 0.0], [0.0, 0.0], [0.0, 1.0]])       # mm/deg, mm/mm
JW = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, -1e-17]])     # deg/deg, deg/mm (noise in dl0)
RANKED = [{"name": "dq1", "unit": "deg", "position": 2.0, "orientation": 1.0},
          {"name": "dl0", "unit": "mm", "position": 1.0, "orientation": 0.0}]


def test_sensitivity_record_is_plain_json():
    record = reports.sensitivity_record(NAMES2, ["deg", "mm"], JP, JW, RANKED, {"q_deg": [0]})
    again = json.loads(json.dumps(record))
    assert again["parameters"] == NAMES2 and again["parameter_units"] == ["deg", "mm"]
    assert again["position_jacobian"] == JP.tolist()
    assert again["orientation_jacobian"] == JW.tolist()
    assert again["ranking"] == RANKED and again["input"] == {"q_deg": [0]}
    assert "mm per deg" in again["units"]["position_jacobian"]


def test_sensitivity_table_rows():
    text = reports.sensitivity_table([10, -2.5], NAMES2, JP, JW, RANKED)
    lines = text.splitlines()
    assert lines[0] == "Sensitivity of the tool pose to each error at q = (10, -2.5) deg"
    rows = [line.split() for line in lines if line[:4].strip().isdigit()]
    assert rows == [
        ["1", "dq1", "deg", "2.0000", "2.0000", "0.0000", "0.0000", "1.0000", "0.0000",
         "0.0000", "1.0000"],
        ["2", "dl0", "mm", "1.0000", "0.0000", "0.0000", "1.0000", "0.0000", "0.0000",
         "0.0000", "0.0000"],
    ]
    assert "-0.0000" not in text


def _result():
    """A hand-built analysis: position in mm, orientation and joint bands in radians."""
    from math import radians

    from course_kin.analysis.linear_tolerance import LinearPrediction, ToleranceAnalysis
    from course_kin.analysis.tolerance import Statistics, ToleranceResult

    # norms 3 and 4: mean 3.5, std 0.5, rms sqrt(12.5)
    pos = Statistics(mean=3.5, std=0.5, p95=3.95, max=4.0, rms=12.5 ** 0.5)
    r = radians(0.1)
    ori = Statistics(mean=r, std=0.0, p95=r, max=r, rms=r)
    lin = LinearPrediction(np.eye(3), np.eye(3) * 0.01, 3.6, radians(0.11), 4.5, radians(0.2))
    mc = ToleranceResult(samples=2, distribution="normal", seed=7,
                         tolerances=np.array([radians(0.1), radians(0.2), 1.0, 2.0]),
                         position=pos, orientation=ori, position_norms=np.array([3.0, 4.0]),
                         orientation_norms=np.array([r, r]))
    return ToleranceAnalysis(monte_carlo=mc, linear=lin)


def test_tolerance_record_has_the_rms():
    record = json.loads(json.dumps(reports.tolerance_record(_result(), {"seed": 7})))
    assert record["position_error_mm"] == {"mean": 3.5, "std": 0.5, "p95": 3.95, "max": 4.0,
                                           "rms": pytest.approx(12.5 ** 0.5)}
    assert record["orientation_error_deg"]["rms"] == pytest.approx(0.1)
    assert record["linear_prediction"]["position_rms_mm"] == 3.6
    assert (record["samples"], record["distribution"], record["seed"]) == (2, "normal", 7)
    assert record["input"] == {"seed": 7}


def test_tolerance_table_text():
    lines = reports.tolerance_table(_result(), [1, 2], 7).splitlines()
    assert lines[0] == ("Monte Carlo at q = (1, 2) deg: 2 samples, errors normal, sigma = tol/3, "
                        "seed 7")
    assert lines[1] == "tol dq (deg): 0.1 0.2   tol dl (mm): 1 2"
    row = next(line for line in lines if line.startswith("position error (mm)"))
    assert row.split()[3:] == ["3.5000", "0.5000", "3.9500", "4.0000", "3.5355", "|", "3.6000",
                               "4.5000"]
    assert lines[-1].startswith("linear: first-order model")


def test_the_table_names_the_frame_the_case_compares():
    """The labels come from the robot (its number of frames: one per DH row), never a FANUC 6."""
    import numpy as np

    from course_kin.analysis.comparison import PoseComparison, compare
    from course_kin.model.dh import dh_scheme

    arm = dh_scheme("2R", {"a1": 100.0, "a2": 50.0},
                    [("revolute", 0, 0, "a1", 0), ("revolute", 0, 0, "a2", 0)])
    text = reports.comparison_table(compare(arm, [0.1, 0.2], None, [0.01, 0], [0, 0]))
    assert text.startswith("Nominal situation matrix 0_2T (T20nn):")
    assert "Difference dT20n = nominal - real:" in text
    bare = PoseComparison(nominal=np.eye(4), real=np.eye(4))
    assert reports.comparison_table(bare).startswith("Nominal situation matrix 0_nT (Tn0nn):")
    assert reports.comparison_table(bare, frame=3).startswith("Nominal situation matrix 0_3T")


def test_the_sign_names_the_frame_compared():
    """The FANUC's tool is frame 6 (the paper's dT60n); an arm with more frames is named by its
    own, never by the FANUC's."""
    import dataclasses

    case = paper_case()
    assert "dT60n" in reports.comparison_record(case)["sign"]
    seven = dataclasses.replace(case, frame=7)
    assert "dT70n" in reports.comparison_record(seven)["sign"]
    assert "dT60n" not in reports.comparison_table(seven)
    unknown = dataclasses.replace(case, frame=None)
    assert "dT" not in reports.comparison_record(unknown)["sign"]
