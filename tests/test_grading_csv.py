"""Every CSV the grader writes is safe to open in a spreadsheet (OWASP CSV injection), reads
back exactly, and feedback files name one student and no answer."""

import csv
import unicodedata

import pytest

from course_kin.classroom import key
from course_kin.classroom.grader import batch, csv_files, feedback, gradebook, roster

HOSTILE = ['=HYPERLINK("http://evil.example","ana")', "+SUM(1,1)", "@cmd", "-2+3",
           "\tlead", "\rcr", "\uff1dcmd|' /C calc'!A0", "\uff0b1", "'quoted", "ok name",
           "ne\nwline", "rtl\u202eexe.txt"]


def _rows(names):
    return [{"student": csv_files.safe_name(n), "notebook": "00_start_here",
             "exercise": ex, "status": status, "seed": "7"}
            for n in names for ex, status in (("00-deg", "correct"), ("00-delta-sign",
                                                                        "undecided"))]


def _runnable_cells(path) -> list[str]:
    with open(path, newline="", encoding="utf-8") as f:
        return [cell for row in csv.reader(f) for cell in row
                if unicodedata.normalize("NFKC", cell[:1]) in ("=", "+", "-", "@", "\t", "\r")
                or any(unicodedata.category(c).startswith("C") for c in cell)]


def test_grades_and_gradebook_cells_are_never_formulas(tmp_path):
    rows = _rows(HOSTILE)
    batch.write_rows(tmp_path / "grades.csv", rows)
    gradebook.write(tmp_path / "book.csv", rows)
    assert _runnable_cells(tmp_path / "grades.csv") == []
    assert _runnable_cells(tmp_path / "book.csv") == []
    assert batch.read_rows(tmp_path / "grades.csv") == rows      # read back exactly
    book = list(csv.DictReader(open(tmp_path / "book.csv", newline="", encoding="utf-8")))
    assert [csv_files.read_cell(r["student"]) for r in book] == \
        [csv_files.safe_name(n) for n in HOSTILE]
    assert {r["undecided"] for r in book} == {"1"} and {r["total"] for r in book} == {"1"}


def test_merging_shards_keeps_hostile_names_and_stays_safe(tmp_path):
    rows = _rows(HOSTILE)
    batch.write_rows(tmp_path / "a.csv", rows[: len(rows) // 2])
    batch.write_rows(tmp_path / "b.csv", rows[len(rows) // 2:])
    merged = gradebook.merge([tmp_path / "a.csv", tmp_path / "b.csv"], tmp_path / "all.csv")
    assert sorted(r["student"] for r in merged) == sorted(r["student"] for r in rows)
    assert _runnable_cells(tmp_path / "all.csv") == []


def test_control_characters_in_names_are_escaped():
    assert csv_files.safe_name("ne\nwline") == "ne\\u000awline"
    assert csv_files.safe_name("rtl\u202eexe") == "rtl\\u202eexe"
    assert csv_files.safe_name("ana") == "ana"


def test_the_roster_file_is_written_the_same_way(tmp_path):
    seeds = roster.make(["ana", "bob"], b"0123456789abcdef")
    roster.write(seeds, tmp_path / "roster.csv")
    assert roster.read(tmp_path / "roster.csv") == seeds


def test_a_folder_name_with_a_newline_is_graded_under_its_escaped_name(tmp_path):
    folder = tmp_path / "ne\nwline"
    folder.mkdir()
    assert batch.student_folders([folder]) == [("ne\\u000awline", folder)]


def test_feedback_names_one_student_and_no_expected_answer():
    rows = _rows(["ana", "bob"])
    text = feedback.text("ana", rows)
    assert "bob" not in text
    assert "| correct | 1 |" in text and "| undecided | 0 |" in text
    for ex in ("00-deg", "00-delta-sign"):
        shown = str(key.expected(ex, seed=None))
        assert shown not in text, shown
    assert key.EXERCISES["00-delta-sign"].hint.split()[0] in text     # the hint, not correct
    assert key.EXERCISES["00-deg"].hint not in text                   # correct: no hint


@pytest.mark.parametrize("name", ['<script>alert(1)</script>', "[x](http://evil)", "a|b"])
def test_feedback_escapes_what_came_from_a_folder_name(name):
    text = feedback.text(name, _rows([name]))
    assert "<script>" not in text and "](http" not in text
    table = [line for line in text.splitlines() if line.startswith("|")]
    assert all(line.count("|") - line.count("\\|") == 6 for line in table)   # 5 columns
    assert feedback.file_name(name).endswith(".md") and "/" not in feedback.file_name(name)
