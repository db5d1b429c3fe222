"""The roster: each student's seed, derived from a secret the instructor keeps.

``seed = int(HMAC-SHA256(secret, name)[:8 hex])``: the same name and secret give the same seed
on any machine, a student cannot work out anyone's seed (nor their own other than from the
roster), and the instructor can remake the roster from the list of names and the secret.

>>> seed_of(b"secret", "ana")
3594101392
>>> parse_names("ana\\n# a comment\\n\\nbob\\n")
['ana', 'bob']
"""

from __future__ import annotations

import csv
import hashlib
import hmac
import os
import re
import secrets
from pathlib import Path

NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")


def seed_of(secret: bytes, name: str) -> int:
    """The seed of ``name`` for ``secret`` (0 <= seed < 2**32)."""
    return int(hmac.new(secret, name.encode("utf-8"), hashlib.sha256).hexdigest()[:8], 16)


def parse_names(text: str) -> list[str]:
    """The names of a list, one a line (blank lines and ``#`` comments skipped); each a folder
    name (letters, digits, ``.``, ``_``, ``-``), none twice; ``ValueError`` otherwise."""
    names = []
    for number, line in enumerate(text.splitlines(), start=1):
        name = line.strip()
        if not name or name.startswith("#"):
            continue
        if not NAME.fullmatch(name):
            raise ValueError(f"line {number}: expected a folder name (letters, digits, '.', "
                             f"'_', '-'), got {name[:40]!r}")
        if name in names:
            raise ValueError(f"line {number}: expected each name once, got {name!r} again")
        names.append(name)
    if not names:
        raise ValueError("expected at least one name, got none")
    return names


def read_secret(path, create: bool = True) -> bytes:
    """The secret in ``path``; a new random one written there (mode 0600) if it does not
    exist and ``create``."""
    path = Path(path)
    if not path.exists() and create:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "w") as f:
            f.write(secrets.token_hex(32) + "\n")
    secret = path.read_bytes().strip()
    if len(secret) < 16:
        raise ValueError(f"{path}: expected a secret of at least 16 characters")
    return secret


def make(names, secret: bytes) -> dict[str, int]:
    """Name -> seed for each name."""
    return {name: seed_of(secret, name) for name in names}


def write(roster: dict[str, int], out) -> None:
    """Write the roster to the CSV ``out`` (``student,seed``)."""
    from course_kin.classroom.grader import csv_files

    csv_files.write(out, ("student", "seed"),
                    [{"student": name, "seed": seed} for name, seed in roster.items()])


def student_files(roster: dict[str, int], students_dir) -> dict[Path, str]:
    """The ``student.toml`` of each student's folder in ``students_dir``, path -> text."""
    return {Path(students_dir) / name / "student.toml": f"seed = {seed}\n"
            for name, seed in roster.items()}


def read(path) -> dict[str, int]:
    """The roster of a ``roster.csv`` (``ValueError`` naming the file and line if malformed)."""
    roster = {}
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        if next(reader, None) != ["student", "seed"]:
            raise ValueError(f"{path}: expected the header student,seed")
        for number, row in enumerate(reader, start=2):
            if len(row) != 2 or not NAME.fullmatch(row[0]) or not row[1].isdigit():
                raise ValueError(f"{path}: line {number}: expected a name and a seed")
            roster[row[0]] = int(row[1])
    return roster
