"""Numeric CSV tables, read fast and refused precisely: a header of named columns, then numbers.

One reader for the measurement campaigns (:mod:`course_kin.analysis.campaigns`) and the joint
programs (:mod:`course_kin.analysis.program`). A file of a million rows is read in blocks of
lines with numpy's C parser (``np.fromstring`` on a block, the cells of each line counted), so
that neither a Python loop over the cells nor the whole text is held at once; a block that does
not parse cleanly is read again cell by cell, and the first cell at fault is named (file, line,
column). A UTF-8 byte-order mark (what spreadsheet exports write) is skipped.

>>> import pathlib, tempfile
>>> path = pathlib.Path(tempfile.mkdtemp()) / "t.csv"
>>> _ = path.write_text("\\ufeffa, b\\n1, 2\\n3,4\\n")
>>> header, values, lines = read_table(path, known=("a", "b"), needed=("a", "b"))
>>> header, values.tolist(), lines.tolist()
(['a', 'b'], [[1.0, 2.0], [3.0, 4.0]], [2, 3])
"""

from __future__ import annotations

import csv
import math
import warnings
from pathlib import Path

import numpy as np

#: Lines parsed per block (about 30 MB of text for a full-pose campaign).
BLOCK_LINES = 100_000


class TableError(ValueError):
    """A table that cannot be read; the message is one line naming the file and the place."""


def _number(text: str, where: str, error) -> float:
    try:
        value = float(text)
    except ValueError:
        raise error(f"{where}: expected a number, got {text.strip()!r}") from None
    if not math.isfinite(value):
        raise error(f"{where}: expected a finite number, got {text.strip()!r}")
    return value


def _slow_block(lines, first_line, header, name, error) -> np.ndarray:
    """Cell by cell (a block the fast path refused): the first bad cell, named."""
    out = []
    for offset, row in enumerate(csv.reader(lines)):
        line = first_line + offset
        if not any(c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise error(f"{name}: line {line}: expected {len(header)} cells, got {len(row)}")
        out.append([_number(c, f"{name}: line {line}, column {header[j]!r}", error)
                    for j, c in enumerate(row)])
    return np.array(out, dtype=float).reshape(-1, len(header))


def _fast_block(lines, width):
    """The numbers of ``lines`` (an (n, width) array), or None when any line is not exactly
    ``width`` plain numbers (the slow path then names the fault)."""
    text = "".join(lines)
    if '"' in text:
        return None
    counts = [s.count(",") for s in lines]
    if any(c != width - 1 for c in counts):
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            values = np.fromstring(text.replace("\r", "").replace("\n", ","), sep=",")
        except (ValueError, DeprecationWarning):
            return None
    if values.size != len(lines) * width or not np.all(np.isfinite(values)):
        return None
    return values.reshape(len(lines), width)


def read_table(path, known, needed, error=TableError, min_rows: int = 0,
               what: str = "rows"):
    """The header (stripped names), an (N, len(header)) float array of a numeric CSV and the
    line number of each row (as an editor shows it).

    ``known``: the allowed column names (any order); ``needed``: those that must be there.
    ``error``: the exception class raised (one line). Blank lines are skipped; line numbers in
    the messages are those an editor shows.
    """
    path = Path(path)
    name = str(path)
    try:
        f = open(path, encoding="utf-8-sig", newline="")
    except FileNotFoundError:
        raise error(f"{name}: no such file") from None
    except OSError as exc:
        raise error(f"{name}: cannot read the file ({exc})") from None
    with f:
        try:
            head, line_no = "", 0
            for raw in f:
                line_no += 1
                if raw.strip().strip(","):
                    head = raw
                    break
            if not head:
                raise error(f"{name}: empty file, expected a header line {','.join(needed)}")
            header = [c.strip() for c in next(csv.reader([head]))]
            _check_header(header, known, needed, name, error)
            blocks, numbers, rows = [], [], 0
            while True:
                lines = []
                for raw in f:
                    lines.append(raw if raw.endswith("\n") else raw + "\n")
                    if len(lines) >= BLOCK_LINES:
                        break
                if not lines:
                    break
                first = line_no + 1
                line_no += len(lines)
                filled = np.array([bool(s.strip().strip(",")) for s in lines])
                kept = [s for s, ok in zip(lines, filled, strict=True) if ok]
                block = _fast_block(kept, len(header)) if kept else np.empty((0, len(header)))
                if block is None:
                    block = _slow_block(lines, first, header, name, error)
                blocks.append(block)
                numbers.append(first + np.flatnonzero(filled))
                rows += len(block)
        except UnicodeDecodeError as exc:
            raise error(f"{name}: cannot read the file ({exc})") from None
    if rows < min_rows:
        raise error(f"{name}: expected at least {min_rows} {what}, got {rows}")
    values = np.concatenate(blocks) if blocks else np.empty((0, len(header)))
    lines = np.concatenate(numbers) if numbers else np.empty(0, dtype=int)
    return header, values, lines


def _check_header(header, known, needed, name, error) -> None:
    known = set(known)
    for column in header:
        if column not in known:
            raise error(f"{name}: unknown column {column!r}, expected {', '.join(needed)}"
                        + (" and optionally r11..r33" if "r11" in known else ""))
        if header.count(column) > 1:
            raise error(f"{name}: column {column!r} appears more than once")
    for column in needed:
        if column not in header:
            raise error(f"{name}: missing column {column!r}")
