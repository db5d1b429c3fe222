"""Where the grader keeps what it copies of a submission, and which user each sandbox runs as.

**The private folder** ``$TMPDIR/course-kin-UID`` (mode 0700, owned by the grader, refused if
it is anything else: a link, another owner, wider rights) holds one folder per grader run
(``run-PID-N``), locked (``flock``) for as long as that run lives, and each submission's
grading folder inside it. A run removes its folder when it ends; a run killed with ``kill -9``
cannot, so every run first removes the folders whose lock nobody holds. Nothing of a
submission is ever readable by other users of the machine, during its grading or after.

**Slots**: each sandbox graded at the same time takes a slot, the lowest number whose lock file
(``slots/N.lock``) nobody holds, across threads and grader processes alike. Run as root, the
sandbox of slot N runs as user :data:`UID_BASE` + N: a user of its own, so its process limit
counts its own processes only (two sandboxes of the user ``nobody`` would share one). The range
lies in the block that systemd leaves unassigned (1879048192-2147483647), above the containers'
range, so no account or container of the machine has these ids.

>>> with slot() as first, slot() as second:
...     first != second
True
"""

from __future__ import annotations

import contextlib
import fcntl
import functools
import itertools
import os
import shutil
import stat
import tempfile
from pathlib import Path

#: The first user id of the sandboxes' range (see above); slot N runs as UID_BASE + N.
UID_BASE = 1_879_900_000
MAX_SLOTS = 4096
_runs = itertools.count()


def private_folder() -> Path:
    """``$TMPDIR/course-kin-UID``, made 0700 if missing; ``OSError`` saying why if it exists but
    is not a private folder of this user (someone may have made it to read the copies)."""
    folder = Path(tempfile.gettempdir()) / f"course-kin-{os.geteuid()}"
    try:
        folder.mkdir(mode=0o700)
    except FileExistsError:
        pass
    info = os.lstat(folder)
    if not stat.S_ISDIR(info.st_mode) or info.st_uid != os.geteuid() \
            or info.st_mode & 0o077:
        raise OSError(f"{folder}: expected a folder of this user with mode 0700, got mode "
                      f"{stat.filemode(info.st_mode)} owned by uid {info.st_uid}")
    return folder


def _locked(path: Path):
    """An open file of ``path`` locked for us, or None if someone else holds the lock."""
    fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        return None
    return fd


def remove_dead_runs(folder: Path) -> list[str]:
    """Remove the run folders in ``folder`` that no living run holds; their names."""
    removed = []
    for run in sorted(folder.glob("run-*")):
        fd = _locked(run / ".lock") if (run / ".lock").exists() else None
        if fd is None and (run / ".lock").exists():
            continue                     # a living run (this one, or a grader beside it)
        shutil.rmtree(run, ignore_errors=True)
        if fd is not None:
            os.close(fd)
        removed.append(run.name)
    return removed


@functools.cache
def run_folder() -> Path:
    """This grader run's folder (made once, locked while the run lives, removed at exit); the
    folders of dead runs are removed first."""
    import atexit

    top = private_folder()
    remove_dead_runs(top)
    run = top / f"run-{os.getpid()}-{next(_runs)}"
    run.mkdir(mode=0o700)
    lock = _locked(run / ".lock")

    def remove():
        shutil.rmtree(run, ignore_errors=True)
        if lock is not None:
            os.close(lock)
    atexit.register(remove)
    return run


def grading_folder() -> tempfile.TemporaryDirectory:
    """A fresh folder for one submission inside this run's folder (removed when closed)."""
    return tempfile.TemporaryDirectory(prefix="grade-", dir=run_folder())


@contextlib.contextmanager
def slot():
    """The lowest free slot number, held until the block ends."""
    slots = private_folder() / "slots"
    slots.mkdir(mode=0o700, exist_ok=True)
    for n in range(MAX_SLOTS):
        fd = _locked(slots / f"{n}.lock")
        if fd is not None:
            try:
                yield n
            finally:
                os.close(fd)
            return
    raise OSError(f"{slots}: all {MAX_SLOTS} sandbox slots are taken")
