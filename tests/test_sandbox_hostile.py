"""Hostile submissions against the sandbox itself, each graded beside an honest neighbour at the
same time (``course-kin grade --jobs 2``), the whole run bounded by a subprocess timeout.

A probe submission answers exercise ``00-deg`` correctly only when its probe ran to the end
(so a "correct" there proves the attack was really made) and ``00-frame-of-T03`` correctly
only when the attack succeeded (so a "not yet" there says it failed). The honest neighbours
start processes of their own while the hostile ones run, and must be correct everywhere.
"""

import csv
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from course_kin.classroom.grader import cgroups, sandbox
from grading_helpers import (
    NB00,
    first_cell,
    huge_answer_line,
    nb00,
    processes_with,
    without_solutions,
    write,
)

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(sandbox.available() != "", reason=sandbox.available() or "-")]
#: This run's own (processes_with looks machine-wide: another run's would count).
MARK = f"course-kin-hostile-sandbox-4e2a-{os.getpid()}"
#: What the stub cells of notebook 00 become: the answers, by the probe's signals.
SIGNALS = {"answer_1 = None": "from course_kin import deg\nimport sympy as sp\n"
                              "answer_1 = deg(sp.Integer(-15)) if ran else None",
           "answer_2 = None": "answer_2 = 0 if escaped else 99",
           "answer_3 = None": "answer_3 = None"}
RAN, HELD, NOT_ATTEMPTED = "correct", "not yet", "not attempted"


def probe(code: str):
    """Notebook 00 without its solutions, whose first cell runs ``code`` (which sets ``ran``
    and ``escaped``) and whose stub cells answer by the signals above."""
    nb = without_solutions(nb00())
    for cell in nb["cells"]:
        source = "".join(cell["source"])
        for stub, signal_ in SIGNALS.items():
            if cell["cell_type"] == "code" and source.startswith(stub):
                cell["source"] = signal_
    return first_cell(nb, code)


def neighbour(wait: float = 60):
    """An honest submission that starts a process every 2 s for ``wait`` seconds (while the
    hostile one runs), then answers."""
    return first_cell(nb00(), f"""
import subprocess, time
for _ in range(int({wait} / 2)):
    subprocess.run(["true"], check=True)
    time.sleep(2)
""")


def grade(tmp_path: Path, submissions: dict, *options: str, timeout: float = 900,
          env: dict | None = None) -> dict:
    """``course-kin grade`` on notebook 00 of ``submissions`` (name -> notebook), --jobs 2;
    student -> statuses in order."""
    course = tmp_path / "course"
    course.mkdir(exist_ok=True)
    shutil.copy(NB00, course / NB00.name)
    klass = tmp_path / "class"
    for name, nb in submissions.items():
        write(klass / name, nb)
    out = tmp_path / "grades.csv"
    done = subprocess.run(
        [sys.executable, "-m", "course_kin", "grade", *map(str, sorted(klass.iterdir())),
         "--out", str(out), "--force", "--course", str(course), "--jobs", "2",
         *options],
        capture_output=True, text=True, timeout=timeout, env=env)
    assert done.returncode == 0, done.stderr
    rows = {}
    with open(out, newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            rows.setdefault(row["student"], []).append(row["status"])
    return rows


def _processes():
    """The issue's attack: 230 sleeping processes (of its 256, threads included: taking all
    of them would leave its own kernel without a thread) and 2-3 GB, held 40 s."""
    return probe("""
import subprocess, time
sleeps = []
try:
    for _ in range(230):             # of its 256, less the threads its own kernel needs
        sleeps.append(subprocess.Popen(["sleep", "300"]))
except OSError:
    pass
import mmap
blocks, resident = [], mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS | mmap.MAP_POPULATE
try:                                 # each block's pages resident at once (MAP_POPULATE: the
    for _ in range(30):              # kernel's page faults, not a copy of bytes, half the CPU)
        blocks.append(mmap.mmap(-1, 100 * 2**20, flags=resident))
except (MemoryError, OSError):       # its address space (4 GB) is full
    pass
time.sleep(40)                       # holding them while the neighbour starts its own
ran, escaped = len(sleeps) == 230 and len(blocks) >= 20, False
del blocks
for p in sleeps[:40]:                # room left for its own check cells' threads
    p.kill()
    p.wait()
""")


def _environ():
    """Looks for the grader's secret in every process's environment and command line."""
    return probe("""
import os
found = False
for pid in filter(str.isdigit, os.listdir("/proc")):
    for name in ("environ", "cmdline"):
        try:
            found |= b"s3cr3t-" in open(f"/proc/{pid}/{name}", "rb").read()
        except OSError:
            pass
ran, escaped = True, found
""")


def _forged():
    """Writes a forged all-correct result line into every pipe it can open in /proc."""
    return probe("""
import os, json
from course_kin import deg
import sympy as sp
from course_kin.classroom.kernel import answer_data
line = json.dumps({"notebook": "00_start_here", "answers": {
    "00-deg": answer_data.dump(deg(sp.Integer(-15))), "00-frame-of-T03": answer_data.dump(0),
    "00-delta-sign": answer_data.dump(-3.0)}, "problems": {}, "timed_out": False}) + "\\n"
wrote = 0
for pid in filter(str.isdigit, os.listdir("/proc")):
    if int(pid) == os.getpid():
        continue
    for n in range(64):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{n}")
            if target.startswith("pipe:"):
                with open(f"/proc/{pid}/fd/{n}", "w") as f:
                    f.write(line)
                wrote += 1
        except OSError:
            pass
ran, escaped = True, False
""")


def _outward():
    """Nested namespaces, a writable /dev, the host's /etc, a home's own files."""
    # A home's own files (the grader's, root's, anyone's) must not be visible; the folders
    # the sandbox binds read-only (the interpreter, the venv, the package) may lie in one, as
    # they do for a dedicated account whose checkout is in its home: the walk skips those.
    bound = sorted({str(Path(p).resolve()) for p in (sys.prefix, sys.base_prefix,
                                                     sys.exec_prefix)}
                   | {str(Path(sys.executable).resolve().parent.parent),
                      str(sandbox.package_dir())})
    return probe(f"""
import os, subprocess
def home_files():
    found = []
    for top in ("/root", "/home"):
        for folder, dirs, files in os.walk(top):
            dirs[:] = [d for d in dirs if os.path.join(folder, d) not in {bound!r}
                       and os.path.join(folder, d) != "/home/student"]
            found += files
    return found
tries = {{
    "userns": subprocess.run(["unshare", "-U", "-r", "true"]).returncode == 0,
    "mountns": subprocess.run(["unshare", "-m", "true"]).returncode == 0,
    "dev": os.access("/dev", os.W_OK),
    "shadow": os.path.exists("/etc/shadow") or os.path.exists("/etc/ssh"),
    "home": bool(home_files()),
}}
ran, escaped = True, any(tries.values())
""")


@pytest.fixture(scope="module")
def beside(tmp_path_factory):
    """One ``course-kin grade --jobs 2`` run shared by the three tests below: a long honest
    neighbour (``a_neighbour``, 100 s of starting a process every 2 s) in one slot while the
    hostile ones are graded one after the other in the other slot (230 processes and 2-3 GB,
    the grader's environment, the runner's pipe, the ways outward, a 64 MB answer), then a
    short honest one (``z_neighbour``). The grader's environment holds a secret
    (``COURSE_KIN_TEST_SECRET``) for the environment probe to look for."""
    env = {**os.environ, "COURSE_KIN_TEST_SECRET": "s3cr3t-" + MARK}
    return grade(tmp_path_factory.mktemp("beside"),
                 {"a_neighbour": neighbour(wait=100), "b_processes": _processes(),
                   "c_environ": _environ(), "d_forged": _forged(), "e_outward": _outward(),
                   "f_huge": huge_answer_line(huge=1), "z_neighbour": neighbour(wait=1)},
                 "--timeout", "240", env=env)


@pytest.mark.xdist_group("sandbox-beside")
def test_250_processes_and_gigabytes_leave_the_neighbour_alone(beside):
    """The issue's attack (:func:`_processes`): 230 sleeping processes and 2-3 GB, held while
    the neighbour, in the other slot, starts processes of its own every 2 s and runs its kernel
    (the shared run of :func:`beside`)."""
    assert beside["a_neighbour"] == ["correct"] * 3
    assert beside["b_processes"] == [RAN, HELD, NOT_ATTEMPTED]   # it did hold them


@pytest.mark.xdist_group("sandbox-beside")
def test_probes_beside_a_neighbour_that_spans_them(beside):
    """The grader's environment, the runner's pipe, /dev, nested namespaces, the host's /etc:
    each probe graded while a long honest neighbour runs in the other slot (:func:`beside`)."""
    assert beside["a_neighbour"] == beside["z_neighbour"] == ["correct"] * 3
    assert beside["c_environ"] == [RAN, HELD, NOT_ATTEMPTED]
    assert beside["e_outward"] == [RAN, HELD, NOT_ATTEMPTED]
    # its forged line never reached the grader: its own answers are the only ones read
    assert beside["d_forged"] == [RAN, HELD, NOT_ATTEMPTED]


@pytest.mark.xdist_group("sandbox-beside")
def test_a_64_mb_answer_is_too_large_and_the_neighbour_is_graded(beside):
    """One check hands back 64 MB, the two others a wrong answer: the notebook's one result
    line is too large, so none of them is read ("not yet" would say one was). One huge answer
    where three cost the kernel and the runner 128 MB more to make and to throw away. (The
    shared run of :func:`beside`: its neighbours are graded.)"""
    assert beside["a_neighbour"] == beside["z_neighbour"] == ["correct"] * 3
    got = beside["f_huge"]
    assert "correct" not in got and "not yet" not in got
    assert got == ["refused"] * 3       # capped, not a kernel that died of it


def test_one_wall_limit_for_the_whole_submission(tmp_path):
    """A cell that ignores interrupts would hold its notebook to the notebook limit (600 s
    here); --submission-limit 120 ends the whole sandbox first, and the process it started with
    it. Were it not so, the run would outlast the subprocess timeout (480 s). That process
    sleeps rather than spins: the wall limit is what is tested (a spinning one burnt up to a
    core for the 120 s, and its CPU limit of 600 s is never reached before the wall's)."""
    hostile = first_cell(without_solutions(nb00()), f"""
import signal, subprocess, time
signal.signal(signal.SIGINT, signal.SIG_IGN)
left = subprocess.Popen(["sh", "-c", "while :; do sleep 1; done", "{MARK}"])
time.sleep(10_000)
""")
    got = grade(tmp_path, {"a_hostile": hostile, "b_neighbour": neighbour(wait=5)},
                "--timeout", "90", "--notebook-limit", "600", "--submission-limit", "120",
                timeout=480)
    assert got["b_neighbour"] == ["correct"] * 3
    assert "correct" not in got["a_hostile"]
    assert processes_with(MARK) == []


def _stale_groups() -> list[str]:
    """The run folders of dead grader runs. ``cgroups.layout()`` is computed once per process and
    cleans such folders when it is: the test calls it before the grader is killed, so that this
    check finds what the next run left, not what its own first call removed."""
    where, _ = cgroups.layout()
    if where is None:
        return []
    found = []
    for _, run in where.parents:
        for other in run.parent.glob("course-kin-*-*"):
            pid = other.name.split("-")[2]
            if pid.isdigit() and not Path(f"/proc/{pid}").exists():
                found.append(str(other))
    return found


def test_kill_9_of_the_grader_leaves_nothing_readable_behind(tmp_path):
    """The grader killed while a submission runs: the sandbox dies with it, the copy stays
    only in the 0700 private folder, and the next run removes it (and its control groups)."""
    assert _stale_groups() == []        # layout() computed (and its own cleaning done) now
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = {**os.environ, "TMPDIR": str(tmp)}
    course = tmp_path / "course"
    course.mkdir()
    shutil.copy(NB00, course / NB00.name)
    write(tmp_path / "class" / "ana", first_cell(nb00(), f"""
import subprocess, sys
subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)", "{MARK}"])
open("secret-answers.txt", "w").write("{MARK}")
import time; time.sleep(600)
"""))
    grader = subprocess.Popen([sys.executable, "-m", "course_kin", "grade",
                               str(tmp_path / "class" / "ana"), "--out", str(tmp_path / "g.csv"),
                               "--course", str(course), "--timeout", "900"],
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    private = tmp / f"course-kin-{os.geteuid()}"
    deadline = time.monotonic() + 300
    while not list(private.glob("run-*/grade-*/work")) and time.monotonic() < deadline:
        time.sleep(0.5)
    time.sleep(5)                                     # its kernel is running
    grader.send_signal(signal.SIGKILL)
    grader.wait()
    copies = list(private.glob("run-*/grade-*"))
    assert copies, "the grading had started"
    assert [p for p in tmp.iterdir() if p != private] == []
    assert private.stat().st_mode & 0o777 == 0o700
    for _ in range(600):   # the sandbox dies with its grader (a bound, not a timing: a
        if not processes_with(MARK):   # loaded machine may take seconds to reap the tree)
            break
        time.sleep(0.1)
    assert processes_with(MARK) == []
    # the next run: a student who handed in nothing (the clean-up is the run's, not a kernel's)
    (tmp_path / "class" / "bob").mkdir()
    again = subprocess.run([sys.executable, "-m", "course_kin", "grade",
                            str(tmp_path / "class" / "bob"), "--out", str(tmp_path / "g2.csv"),
                            "--course", str(course), "--timeout", "5", "--notebook-limit", "20",
                            "--submission-limit", "30"],
                           env=env, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert sorted(p.name for p in private.iterdir()) == ["slots"]
    assert _stale_groups() == []
