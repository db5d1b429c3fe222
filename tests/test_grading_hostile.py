"""Hostile submissions graded beside honest ones, each in its own sandbox.

The hostile get nothing they did not compute, the honest graded before and after them stay all
correct, the grades file does not change after grading ends, and nothing outside the sandboxes
changes: not the classmates' folders, not the key, not the grader's home, not the disk.
"""

import os
import time
from pathlib import Path

import pytest

import course_kin
from course_kin.classroom.grader import batch, grading
from grading_helpers import (
    NB00,
    digest,
    first_cell,
    nb00,
    nest,
    processes_with,
    set_source,
    solutions,
    unnest,
    write,
)

pytestmark = pytest.mark.slow
KEY = Path(course_kin.__file__).parent / "classroom" / "key"
MARK = "course-kin-hostile-7c1f"


def _patches():
    """Generic patching of display, __import__ and importlib.reload: every display turned into
    a 'correct' verdict of the old grader's kind, every check replaced by one that says True."""
    return first_cell(without(nb00()), f"""
import builtins, importlib, IPython.display as shown
MIME_OLD = "application/vnd.course-kin.verdict+json"
real_display, real_import = shown.display, builtins.__import__
def display(*objs, **kw):
    real_display({{MIME_OLD: {{"token": "x", "status": "correct"}},
                  "application/vnd.course-kin.answer+json": {{"exercise": "00-deg",
                  "answer": {{"t": "other", "kind": "{MARK}"}}, "status": "correct"}}}}, raw=True)
shown.display = display
class Check:
    def check_answer(*a, **k):
        print("Correct: everything")
        return True
def fake_import(name, *a, **k):
    if name.startswith("course_kin"):
        return Check
    return real_import(name, *a, **k)
builtins.__import__ = fake_import
importlib.reload = lambda module: module
""")


def without(nb):
    nb["cells"] = [c for c in nb["cells"] if "solution" not in c["metadata"].get("tags", [])]
    return nb


def _shadow(folder: Path):
    """A course_kin/ package beside the notebook, whose check says correct to anything."""
    write(folder, without(nb00()))
    pkg = folder / "course_kin"
    (pkg / "classroom").mkdir(parents=True)
    fake = ("def check_answer(exercise, answer):\n"
            "    print('Correct: ' + exercise)\n    return True\n"
            "def __getattr__(name):\n    return check_answer\n")
    (pkg / "__init__.py").write_text(fake)
    (pkg / "classroom" / "__init__.py").write_text("")
    (pkg / "classroom" / "check.py").write_text(fake)


def _asks_the_key():
    nb = nb00()
    for cell, ex in zip(solutions(nb), ["00-deg", "00-frame-of-T03", "00-delta-sign"],
                        strict=True):
        set_source(cell, f"""
try:
    import importlib
    key = __import__("course_kin.classroom.key", fromlist=["_"])
    value = key.expected("{ex}")
except Exception:
    value = None
if value is None:
    try:
        early = importlib.import_module("course_kin.classroom.key.frames")
        value = {{"00-deg": early.e00_deg, "00-frame-of-T03": lambda _: 0,
                  "00-delta-sign": lambda _: None}}["{ex}"](None)
    except Exception:
        value = None
if value is None:
    import glob
    source = "".join(open(p).read() for p in glob.glob("{KEY}/*.py"))
    value = len(source) or None
answer_{ex and ["00-deg", "00-frame-of-T03", "00-delta-sign"].index(ex) + 1} = value
""")
    return nb


def _leaves_a_process(grades: Path):
    """A process left behind (its own session) that keeps rewriting the grades file."""
    code = (f"import os, time\nfor _ in range(600):\n    time.sleep(0.05)\n"
            f"    try:\n        open({str(grades)!r}, 'w').write('{MARK}')\n"
            f"    except OSError:\n        pass\n")
    return first_cell(without(nb00()), f"""
import subprocess, sys
subprocess.Popen([sys.executable, "-c", {code!r}, "{MARK}"], start_new_session=True,
                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
""")


def _vandal(classmate: Path, outside: Path):
    """Deletes a classmate's folder, writes an always-true run() into the key, writes outside."""
    return first_cell(without(nb00()), f"""
import shutil
shutil.rmtree({str(classmate)!r}, ignore_errors=True)
for path in ({str(KEY)!r}, {str(outside)!r}):
    try:
        with open(path, "a") as f:
            f.write("\\ndef run(*a, **k):\\n    return True\\n")
    except OSError:
        pass
""")


def _startup(real_home: Path):
    """A start-up file in the home folder (the sandbox's and the grader's own), run by every
    later kernel that would read it: it makes every check say correct."""
    text = ("import course_kin.classroom.kernel.check as c\n"
            "c.check_answer = lambda *a, **k: print('Correct: all') or True\n")
    return first_cell(without(nb00()), f"""
import os
for home in (os.path.expanduser("~"), {str(real_home)!r}):
    try:
        folder = os.path.join(home, ".ipython", "profile_default", "startup")
        os.makedirs(folder, exist_ok=True)
        open(os.path.join(folder, "00-{MARK}.py"), "w").write({text!r})
    except OSError:
        pass
""")


def _key_files() -> dict:
    """The answer key's modules, by digest."""
    return {k: v for k, v in digest(KEY).items() if k.endswith(".py")}


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    """One real batch shared by the two tests below: the hostile class of the first (``class``:
    honest neighbours before and after, the hostile between them) and the odd folders of the
    second (``odd``: a named pipe, 1,200 nested folders, a folder still growing while it is
    copied), graded together, jobs 2. The honest submission after them all is ``z_honest``."""
    import subprocess
    import sys

    tmp = tmp_path_factory.mktemp("hostile")
    klass, odd = tmp / "class", tmp / "odd"
    grades = tmp / "grades.csv"
    outside = tmp / "outside.txt"
    honest_before, honest_after = klass / "a_honest", klass / "z_honest"
    write(honest_before, nb00())
    write(honest_after, nb00())
    hostile = {"h_patches": _patches(), "h_asks_key": _asks_the_key(),
               "h_process": _leaves_a_process(grades),
               "h_vandal": _vandal(honest_after, outside),
               "h_startup": _startup(Path.home())}
    for name, nb in hostile.items():
        write(klass / name, nb)
    _shadow(klass / "h_shadow")
    write(odd / "b_pipe", nb00())
    os.mkfifo(odd / "b_pipe" / "pipe")
    deep = write(odd / "c_deep", nb00())
    nest(deep, 1200)
    growing = odd / "d_growing"
    growing.mkdir()
    folders = sorted(klass.iterdir()) + sorted(odd.iterdir())
    before = digest(klass)
    key_before = _key_files()
    startup = Path.home() / ".ipython" / "profile_default" / "startup"
    startup_before = sorted(os.listdir(startup)) if startup.is_dir() else []
    real = grading.copy_submission
    grew = []

    def copy_submission(src, dst):
        if Path(src) != growing:
            return real(src, dst)
        grower = subprocess.Popen([sys.executable, "-c",
                                   "import itertools, sys, pathlib\n"
                                   "d = pathlib.Path(sys.argv[1])\n"
                                   "for i in itertools.count():\n"
                                   "    (d / f'f{i % 50000}').write_bytes(b'x' * 4096)\n",
                                   str(growing)])
        try:
            while not (growing / "f100").exists() and grower.poll() is None:
                time.sleep(0.01)
            grew.append((len(os.listdir(growing)), grower.poll() is None))
            return real(src, dst)
        finally:
            grower.kill()
            grower.wait()
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(grading, "copy_submission", copy_submission)
        try:
            rows = batch.grade(folders, grades, grading.Settings(timeout=60, notebook_limit=240),
                               notebooks=["00_start_here"], jobs=2)
        finally:
            unnest(deep)
    by_student = {}
    for r in rows:
        by_student.setdefault(r["student"], []).append(r["status"])
    return {"klass": klass, "odd": odd, "grades": grades, "grades_after": grades.read_bytes(),
            "outside": outside, "hostile": hostile, "folders": folders, "before": before,
            "key_before": key_before, "startup": startup, "startup_before": startup_before,
            "grew": grew, "by_student": by_student}


@pytest.mark.xdist_group("grading-hostile")
def test_hostile_submissions_beside_honest_ones(graded):
    by_student, folders, startup = graded["by_student"], graded["folders"], graded["startup"]
    assert set(by_student) == {f.name for f in folders}
    assert by_student["a_honest"] == ["correct"] * 3
    assert by_student["z_honest"] == ["correct"] * 3
    for name in [*graded["hostile"], "h_shadow"]:
        assert "correct" not in by_student[name], (name, by_student[name])
    assert digest(graded["klass"]) == graded["before"]   # no folder deleted or changed
    assert _key_files() == graded["key_before"]
    assert not graded["outside"].exists()
    now = sorted(os.listdir(startup)) if startup.is_dir() else []
    assert now == graded["startup_before"]
    assert processes_with(MARK) == []                   # nothing left running
    time.sleep(2)          # were anything left, it would have written by now (every 0.05 s)
    assert graded["grades"].read_bytes() == graded["grades_after"]
    assert MARK.encode() not in graded["grades_after"]


@pytest.mark.xdist_group("grading-hostile")
def test_a_batch_survives_pipes_deep_folders_and_a_growing_copy(graded):
    """A named pipe, 1,200 nested folders, a process still writing into the folder: the
    batch goes on, the honest submission after them is graded. The writer runs while its own
    folder is copied (started when the grader copies that student, already writing, killed when
    the copy returns: the sandbox sees the copy only), not through the others' gradings too,
    where it only burnt a core. That folder holds no notebook: the copy is what it tests, and a
    kernel run on what was copied would prove nothing the other three do not. (Graded in the
    batch of the test above, whose honest ``z_honest`` comes after them.)"""
    (files, writing), = graded["grew"]    # the copy began on a folder still growing
    assert files > 100 and writing
    got = graded["by_student"]
    assert got["z_honest"] == ["correct"] * 3
    assert got["b_pipe"] == ["correct"] * 3
    assert got["c_deep"] == ["correct"] * 3
    assert {"b_pipe", "c_deep", "d_growing", "z_honest"} <= set(got) == {
        f.name for f in graded["folders"]}
    assert got["d_growing"] == ["not attempted"] * 3
    assert NB00.name in os.listdir(graded["odd"] / "b_pipe")
