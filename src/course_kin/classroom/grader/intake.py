"""A submission's folder copied with limits: no submission can stop the batch by its files.

:func:`copy_submission` walks the folder without following links, copies regular files and
folders (symbolic links as links), skips everything else (named pipes, sockets, devices: opening
one could block forever), and stops at :data:`MAX_DEPTH` levels, :data:`MAX_FILES` entries and
:data:`MAX_BYTES` in all, so a folder another process keeps filling still ends.

>>> import tempfile, os
>>> src, dst = tempfile.mkdtemp(), tempfile.mkdtemp()
>>> _ = open(os.path.join(src, "a.ipynb"), "w").write("{}")
>>> os.mkfifo(os.path.join(src, "pipe"))
>>> copy_submission(src, os.path.join(dst, "w"))
['skipped pipe: not a regular file']
>>> sorted(os.listdir(os.path.join(dst, "w")))
['a.ipynb']
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

MAX_DEPTH = 12
MAX_FILES = 2_000
MAX_BYTES = 200 * 2**20
MAX_FILE_BYTES = 50 * 2**20


def copy_submission(src, dst) -> list[str]:
    """Copy folder ``src`` to the new folder ``dst`` within the limits; returns what was
    skipped, one short line each (an empty list when everything was copied)."""
    notes: list[str] = []
    budget = {"files": MAX_FILES, "bytes": MAX_BYTES}
    os.mkdir(dst)
    _copy_dir(Path(src), Path(dst), 0, budget, notes, Path(src))
    return notes


def _copy_dir(src: Path, dst: Path, depth: int, budget: dict, notes: list, top: Path) -> None:
    try:
        entries = sorted(os.scandir(src), key=lambda e: e.name)
    except OSError as exc:
        notes.append(f"skipped {src.relative_to(top)}: {exc.strerror}")
        return
    for entry in entries:
        rel = Path(entry.path).relative_to(top)
        if budget["files"] <= 0:
            notes.append(f"stopped at {MAX_FILES} files")
            return
        budget["files"] -= 1
        try:
            info = entry.stat(follow_symlinks=False)
        except OSError:
            continue
        target = dst / entry.name
        if stat.S_ISLNK(info.st_mode):
            os.symlink(os.readlink(entry.path), target)
        elif stat.S_ISDIR(info.st_mode):
            if depth + 1 >= MAX_DEPTH:
                notes.append(f"skipped {rel}: folders nested deeper than {MAX_DEPTH}")
                continue
            os.mkdir(target)
            _copy_dir(Path(entry.path), target, depth + 1, budget, notes, top)
        elif stat.S_ISREG(info.st_mode):
            _copy_file(entry.path, target, budget, notes, rel)
        else:
            notes.append(f"skipped {rel}: not a regular file")


def _copy_file(src: str, dst: Path, budget: dict, notes: list, rel: Path) -> None:
    room = min(budget["bytes"], MAX_FILE_BYTES)
    try:
        fd = os.open(src, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except OSError:
        notes.append(f"skipped {rel}: cannot be read")
        return
    with os.fdopen(fd, "rb") as f, open(dst, "wb") as out:
        copied = 0
        while copied <= room:
            block = f.read(min(1 << 20, room + 1 - copied))
            if not block:
                break
            out.write(block[: max(0, room - copied)])
            copied += len(block)
    budget["bytes"] -= min(copied, room)
    if copied > room:
        notes.append(f"cut {rel}: larger than the limit")
