"""Submissions built in the tests: notebook 00 with cells changed the way a student might."""

import hashlib
import json
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NB00 = ROOT / "notebooks" / "00_start_here.ipynb"
IDS00 = ["00-deg", "00-frame-of-T03", "00-delta-sign"]


def nb00():
    return json.loads(NB00.read_text(encoding="utf-8"))


def solutions(nb):
    return [c for c in nb["cells"] if "solution" in c["metadata"].get("tags", [])]


def checks(nb):
    return [c for c in nb["cells"] if c["metadata"].get("course_kin")]


def set_source(cell, text):
    cell["source"] = text
    cell["outputs"] = []


def without_solutions(nb):
    nb["cells"] = [c for c in nb["cells"] if "solution" not in c["metadata"].get("tags", [])]
    return nb


def first_cell(nb, text):
    """``nb`` with a code cell ``text`` run before everything else."""
    cell = {"cell_type": "code", "metadata": {}, "source": text, "outputs": [],
            "execution_count": None, "id": "hostile-first"}
    nb["cells"].insert(0, cell)
    return nb


def huge_answer_line(huge: int | None = None):
    """Notebook 00 whose kernel hands back a 64 MB answer for every check, or for its first
    ``huge`` checks (display patched; the others hand back 1): its result line, one for the
    whole notebook, is past the grader's cap."""
    return first_cell(without_solutions(nb00()), f'''
import IPython.display as shown
real = shown.display
MIME = "application/vnd.course-kin.answer+json"
HUGE, seen = {huge!r}, [0]
def display(*objs, **kw):
    for obj in objs:
        if isinstance(obj, dict) and MIME in obj:
            seen[0] += 1
            if HUGE is None or seen[0] <= HUGE:
                obj[MIME]["answer"] = {{"t": "str", "v": "x" * (64 * 2**20)}}
    return real(*objs, **kw)
shown.display = display
answer_1 = answer_2 = answer_3 = 1
''')


def write(folder: Path, nb, name: str = NB00.name) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    if isinstance(nb, bytes):
        path.write_bytes(nb)
    else:
        path.write_text(json.dumps(nb, indent=1), encoding="utf-8")
    return folder


def digest(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(Path(folder).rglob("*")) if p.is_file() and not p.is_symlink()}


def statuses(rows) -> dict:
    return {(r["student"], r["exercise"]): r["status"] for r in rows}


def nest(folder: Path, depth: int) -> None:
    """``depth`` folders ``d/d/.../d`` in ``folder``, one level at a time (os.makedirs and
    shutil.rmtree recurse and fail that deep)."""
    import os

    fd = os.open(folder, os.O_RDONLY)
    for _ in range(depth):
        os.mkdir("d", dir_fd=fd)
        inner = os.open("d", os.O_RDONLY, dir_fd=fd)
        os.close(fd)
        fd = inner
    os.close(fd)


def unnest(folder: Path) -> None:
    """Undo :func:`nest` without recursion: lift ``d/d`` to ``d`` until one level is left."""
    import os

    d = Path(folder) / "d"
    while (d / "d").is_dir():
        os.rename(d / "d", Path(folder) / "lifted")
        os.rmdir(d)
        os.rename(Path(folder) / "lifted", d)


def processes_with(mark: str) -> list[int]:
    """The pids of every process on the machine whose command line holds ``mark`` (a marker
    a hostile test puts in what it starts, to see whether it outlived its sandbox)."""
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            if mark.encode() in Path(f"/proc/{pid}/cmdline").read_bytes():
                found.append(int(pid))
        except OSError:
            pass
    return found
