"""The CSV files the grader writes (grades, gradebook, roster): written whole (a new file renamed
over the old) or appended and flushed, and every cell safe to open in a spreadsheet.

A text cell that a spreadsheet would take for a formula, one starting with ``=``, ``+``, ``-``,
``@``, a tab or a carriage return, or their full-width forms (``＝HYPERLINK(...)``), is written
with a leading apostrophe, as OWASP's advice on CSV injection says; so is a cell that already
starts with one, so that :func:`read` gives back exactly what was written. Student names are
made printable first (:func:`safe_name`): a control or format character (a newline, a
right-to-left override) is written as its ``\\uXXXX`` escape.

>>> safe_cell('=HYPERLINK("http://x","ana")'), safe_cell("ana"), safe_cell(3)
('\\'=HYPERLINK("http://x","ana")', 'ana', 3)
>>> read_cell(safe_cell("'quoted")), read_cell(safe_cell("＋SUM(1,1)"))
("'quoted", '＋SUM(1,1)')
>>> safe_name("ana\\nbob")
'ana\\\\u000abob'
"""

from __future__ import annotations

import csv
import os
import unicodedata
from pathlib import Path

#: First characters a spreadsheet reads as the start of a formula (after NFKC: full width too).
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r", "'")


def safe_name(name: str) -> str:
    """``name`` with each control or format character (Unicode category C*) escaped."""
    return "".join(f"\\u{ord(c):04x}" if unicodedata.category(c).startswith("C") else c
                   for c in name)


def safe_cell(value):
    """A cell as written: text a spreadsheet could run gets a leading apostrophe."""
    if isinstance(value, str) and value and \
            unicodedata.normalize("NFKC", value[0]).startswith(FORMULA_STARTS):
        return "'" + value
    return value


def read_cell(text: str) -> str:
    """The value of a cell written by :func:`safe_cell`."""
    return text[1:] if text.startswith("'") else text


def _rows(fields, rows):
    return [{k: safe_cell(row.get(k, "")) for k in fields} for row in rows]


def write(path, fields, rows) -> None:
    """Write the whole file at once (a new file beside it, then renamed over it)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=list(fields))
        writer.writeheader()
        writer.writerows(_rows(fields, rows))
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def append(path, fields, rows) -> None:
    """Append ``rows`` to the file and flush them to disk."""
    with open(path, "a", newline="", encoding="utf-8") as f:
        csv.DictWriter(f, fieldnames=list(fields)).writerows(_rows(fields, rows))
        f.flush()
        os.fsync(f.fileno())


def read(path, fields, what: str = "a grades file") -> list[dict]:
    """The rows of a file written here with the columns ``fields`` (``ValueError`` naming the
    file if it has others)."""
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        if tuple(reader.fieldnames or ()) != tuple(fields):
            raise ValueError(f"{path}: expected {what} with columns {','.join(fields)}, got "
                             f"{','.join(reader.fieldnames or ())}")
        return [{k: read_cell(v or "") for k, v in row.items()} for row in reader]
