"""Saving a comparison: JSON reads back the numbers, the text table shows the paper's."""

import json

import numpy as np
import pytest

from course_kin import reports
from course_kin.comparison import paper_case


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
