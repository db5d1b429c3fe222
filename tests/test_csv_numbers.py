"""The block reader of numeric CSV files: the same numbers and the same precise refusals
whichever block a line falls in."""

import re

import numpy as np
import pytest

from course_kin.analysis.calibration import csv_numbers
from course_kin.analysis.calibration.csv_numbers import TableError, read_table


@pytest.fixture(autouse=True)
def small_blocks(monkeypatch):
    monkeypatch.setattr(csv_numbers, "BLOCK_CHARS", 37)       # a few lines, cut anywhere


def test_blocks_join_into_the_whole_table(tmp_path):
    rows = np.random.default_rng(0).normal(size=(50, 3))
    text = "a,b,c\n" + "".join(",".join(repr(float(v)) for v in r) + ("\n\n" if i == 20 else "\n")
                               for i, r in enumerate(rows))
    path = tmp_path / "t.csv"
    path.write_text(text)
    header, values, lines = read_table(path, ("a", "b", "c"), ("a", "b", "c"))
    assert header == ["a", "b", "c"]
    np.testing.assert_array_equal(values, rows)                 # every bit, across the blocks
    assert lines[0] == 2 and lines[20] == 22 and lines[21] == 24  # the blank line counted


@pytest.mark.parametrize("cell, words", [("x", "expected a number, got 'x'"),
                                         ("nan", "expected a finite number, got 'nan'"),
                                         ("", "expected a number, got ''")])
def test_a_bad_cell_in_a_late_block_is_named(tmp_path, cell, words):
    lines = ["a,b"] + [f"{i},{i}" for i in range(40)]
    lines[33] = f"1,{cell}"
    path = tmp_path / "t.csv"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(TableError, match=f"line 34, column 'b': {words}"):
        read_table(path, ("a", "b"), ("a", "b"))


def test_a_short_row_and_a_long_row_do_not_cancel(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("a,b\n1,2\n3\n4,5,6\n")
    with pytest.raises(TableError, match="line 3: expected 2 cells, got 1"):
        read_table(path, ("a", "b"), ("a", "b"))


def test_bom_and_windows_line_ends(tmp_path):
    path = tmp_path / "t.csv"
    path.write_bytes("\ufeffa,b\r\n1,2\r\n3,4\r\n".encode())
    header, values, _ = read_table(path, ("a", "b"), ("a", "b"))
    assert header == ["a", "b"] and values.tolist() == [[1.0, 2.0], [3.0, 4.0]]


def test_a_line_of_spaces_and_commas_is_blank(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("a,b\n1,2\n , \n3,4\n")
    _, values, lines = read_table(path, ("a", "b"), ("a", "b"))
    assert values.tolist() == [[1.0, 2.0], [3.0, 4.0]] and lines.tolist() == [2, 4]


def test_old_mac_line_ends_count_as_lines(tmp_path):
    path = tmp_path / "t.csv"
    path.write_bytes(b"a,b\r1,2\r3,x\r")
    with pytest.raises(TableError, match="line 3, column 'b'"):
        read_table(path, ("a", "b"), ("a", "b"))


@pytest.mark.parametrize("end, bom, last", [("\n", False, "\n"), ("\r\n", True, "\r\n"),
                                            ("\r\n", False, ""), ("\r", False, "\r")])
def test_the_whole_file_reader_and_the_block_reader_agree(tmp_path, monkeypatch, end, bom, last):
    """A clean file is read in one call, anything else in blocks: the same numbers and line
    numbers either way, whatever the line ends, a byte-order mark or a last line end."""
    rows = np.random.default_rng(1).normal(size=(30, 4))
    lines = ["\n", "a,b,c,d"] + [",".join(repr(float(v)) for v in r) for r in rows]
    text = ("\ufeff" if bom else "") + end.join(line.strip("\n") for line in lines) + last
    path = tmp_path / "t.csv"
    path.write_bytes(text.encode())
    assert csv_numbers._whole_file(path, 2, 4) is not None       # clean: read in one call
    whole = read_table(path, "abcd", "abcd")
    monkeypatch.setattr(csv_numbers, "_whole_file", lambda *args: None)
    blocks = read_table(path, "abcd", "abcd")
    for got in (whole, blocks):
        np.testing.assert_array_equal(got[1], rows)
        assert got[2].tolist() == list(range(3, 33))


@pytest.mark.parametrize("text, words", [
    ("a;b\n1;2\n", "expected columns separated by commas, got a header of semicolons"),
    ("a\tb\n1\t2\n", "expected columns separated by commas, got a header of tabs"),
    ('a,b\n"1,5",2\n', "line 2, column 'a': expected a number, got '1,5' (a decimal comma?"),
])
def test_a_european_export_is_told_what_to_change(tmp_path, text, words):
    path = tmp_path / "t.csv"
    path.write_text(text)
    with pytest.raises(TableError, match=re.escape(words)):
        read_table(path, ("a", "b"), ("a", "b"))


@pytest.mark.parametrize("cell, hint", [("1_5", "no '_' inside a number"),
                                        ("\uff14", "the digits 0-9 only"),
                                        ("\uff11.5", "the digits 0-9 only"),
                                        ("\u0661", "the digits 0-9 only"),
                                        ("1.5\u00a0", "the digits 0-9 only"),
                                        ("Infinity", None), ("0x10", None)])
@pytest.mark.parametrize("blocks", [37, 16_000_000])
def test_one_grammar_on_every_path(tmp_path, monkeypatch, cell, hint, blocks):
    """What Python's float() or numpy's reader would take but is not a plain number is refused
    the same way whether the file is read whole, in blocks, or cell by cell."""
    monkeypatch.setattr(csv_numbers, "BLOCK_CHARS", blocks)
    lines = ["a,b"] + [f"{i},{i}" for i in range(30)]
    lines[12] = f"1,{cell}"
    path = tmp_path / "t.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(TableError, match="line 13, column 'b': expected a (finite )?number, "
                       f"got {re.escape(repr(cell.strip()))}") as info:
        read_table(path, ("a", "b"), ("a", "b"))
    assert hint is None or hint in str(info.value)


@pytest.mark.parametrize("cell", ["1e5", "-.5", "+2.", " 3 ", "\t4E-2"])
def test_the_grammar_takes_plain_numbers_on_every_path(tmp_path, monkeypatch, cell):
    for blocks in (37, 16_000_000):
        monkeypatch.setattr(csv_numbers, "BLOCK_CHARS", blocks)
        path = tmp_path / "t.csv"
        path.write_text("a,b\n" + "".join(f"{i},{cell}\n" for i in range(30)))
        _, values, _ = read_table(path, ("a", "b"), ("a", "b"))
        assert np.all(values[:, 1] == float(cell))


def test_a_file_without_a_header_is_told_to_add_one(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("-28.1697157,12.5,3\n1,2,3\n")
    with pytest.raises(TableError, match=r"expected a header line naming the columns "
                       r"\(a,b,c\), got a line of 3 numbers: add the header as the first line"):
        read_table(path, ("a", "b", "c"), ("a", "b", "c"))
