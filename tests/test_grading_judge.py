"""The judge: hostile answers cost at most their own limits, beside honest ones judged at the
same time. Each run is bounded by the judge's own limits (CPU per exercise, memory), and the
test's subprocesses by a timeout, never by an elapsed-time assert."""

import json
import os
import signal
import subprocess
import sys
import threading

import pytest
import sympy as sp

from course_kin.classroom.grader import judge_server, judging
from course_kin.classroom.kernel import answer_data

#: 0.5 s per answer: a judge gets between that and 1.5 s for each (its CPU limit is set in whole
#: seconds), thirty times what the honest answers here take, and a runaway answer burns no more.
LIMITS = judging.Limits(cpu_s=0.5, memory_mb=1024, start_cpu_s=60.0)
JOB = {"mode": "judge", "seed": None, "trial_seed": 1, "problem_statuses": []}


def _many_cosines(n=40_000) -> dict:
    """A forged tree: cos(q) + cos(2 q) + ... , within the node limit, slow to evaluate."""
    q = ["Symbol", "q", {"real": True}]
    terms = [["cos", ["Mul", ["Integer", str(k)], q]] for k in range(1, n)]
    return {"t": "sympy", "v": ["Add", *terms]}


HOSTILE = {
    "00-deg": answer_data.dump(sp.Pow(3, 10**8, evaluate=False)),    # an enormous power
    "01-angle-z-xprime": _many_cosines(),                             # slow to compare
    "00-delta-sign": answer_data.dump(range(10**18)),                 # too large to read
}
HONEST = {"00-frame-of-T03": answer_data.dump(0),
          "01-roty30": answer_data.dump(sp.Matrix([[sp.sqrt(3) / 2, 0, sp.Rational(1, 2)],
                                                   [0, 1, 0],
                                                   [-sp.Rational(1, 2), 0, sp.sqrt(3) / 2]]))}


def _output(tmp_path, answers: dict):
    path = tmp_path / "runner.out"
    lines = [{"notebook": ex[:2], "answers": {ex: data}} for ex, data in answers.items()]
    by_notebook = {}
    for line in lines:
        by_notebook.setdefault(line["notebook"], {"notebook": line["notebook"], "answers": {}})
        by_notebook[line["notebook"]]["answers"].update(line["answers"])
    path.write_text("\n".join(json.dumps(r) for r in by_notebook.values()) + "\n")
    return path


def _parents() -> dict[int, tuple[int, bytes]]:
    """Every process: pid -> (its parent, its command line)."""
    found = {}
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            parent = int(open(f"/proc/{pid}/stat").read().rpartition(")")[2].split()[1])
            found[int(pid)] = (parent, open(f"/proc/{pid}/cmdline", "rb").read())
        except (OSError, ValueError, IndexError):
            pass
    return found


def _judges_left() -> list[int]:
    """This test process's judges still there: the children of its judges' server (another
    test's run in parallel is not ours)."""
    procs = _parents()
    servers = {pid for pid, (parent, cmd) in procs.items()
               if parent == os.getpid() and b"course_kin.classroom.grader.judging" in cmd}
    return [pid for pid, (parent, _) in procs.items() if parent in servers]


def test_a_running_judge_is_seen_and_a_killed_one_is_gone(tmp_path):
    """So that _judges_left can fail: a judge at work on a slow answer is found there, with the
    pid the server gave, and is gone once killed; its end comes with its status."""
    output = _output(tmp_path, {"01-angle-z-xprime": _many_cosines()})
    judge = judge_server.request()
    judge.sendall(json.dumps({**JOB, "output": str(output), "items": [["01", "01-angle-z-xprime"]],
                              "limits": LIMITS.__dict__}).encode() + b"\n")
    lines = judge.makefile("rb")
    records = [json.loads(lines.readline()) for _ in range(2)]
    pid = next(r["pid"] for r in records if "pid" in r)
    assert {"start": 0} in records and _judges_left() == [pid]
    os.killpg(pid, signal.SIGKILL)
    assert json.loads(lines.readline()) == {"exit": -signal.SIGKILL}
    assert lines.readline() == b"" and _judges_left() == []


def test_hostile_answers_get_their_own_status_beside_honest_ones(tmp_path):
    answers = {**HONEST, **HOSTILE}
    output = _output(tmp_path, answers)
    items = [[ex[:2], ex] for ex in ["00-frame-of-T03", "00-deg", "00-delta-sign",
                                     "01-angle-z-xprime", "01-roty30"]]
    got = judging.run({**JOB, "output": str(output)}, items, LIMITS)
    assert got == {("00", "00-frame-of-T03"): "correct", ("00", "00-deg"): "refused",
                   ("00", "00-delta-sign"): "refused", ("01", "01-angle-z-xprime"): "undecided",
                   ("01", "01-roty30"): "correct"}
    assert _judges_left() == []          # the runaway judge was killed, not left running


def test_two_judges_at_once_do_not_wait_for_each_other(tmp_path):
    """As with --jobs 2: a runaway answer in one submission's judge, an honest one in the
    other's, in parallel; the honest one is correct and each ends at its own limits."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    slow = _output(tmp_path / "a", {"01-angle-z-xprime": _many_cosines()})
    honest = _output(tmp_path / "b", HONEST)
    results = {}

    def judge(name, output, items):
        results[name] = judging.run({**JOB, "output": str(output)}, items, LIMITS)
    threads = [threading.Thread(target=judge, args=("slow", slow,
                                                    [["01", "01-angle-z-xprime"]])),
               threading.Thread(target=judge, args=("honest", honest,
                                                    [["00", "00-frame-of-T03"],
                                                     ["01", "01-roty30"]]))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(600)
    assert results["slow"] == {("01", "01-angle-z-xprime"): "undecided"}
    assert results["honest"] == {("00", "00-frame-of-T03"): "correct",
                                 ("01", "01-roty30"): "correct"}


def test_a_runner_output_that_cannot_be_read_refuses_its_exercises(tmp_path):
    output = tmp_path / "runner.out"
    output.write_bytes(b"{" * 100 + b"\n" + json.dumps({"notebook": "00"}).encode() + b"\n")
    got = judging.run({**JOB, "output": str(output)}, [["00", "00-deg"], ["01", "01-roty30"]],
                      LIMITS)
    assert got == {("00", "00-deg"): "error", ("01", "01-roty30"): "timed out"}


@pytest.mark.parametrize("text", [b"not json", b"{\"cells\": 3}", b"\xff\xfe"])
def test_notebooks_are_read_in_the_judge(tmp_path, text):
    (tmp_path / "work").mkdir()
    (tmp_path / "out").mkdir()
    (tmp_path / "work" / "00_x.ipynb").write_bytes(text)
    job = {"mode": "build", "work": str(tmp_path / "work"), "out": str(tmp_path / "out"),
           "checks": {"00_x": [["00-deg", "pass"]], "01_y": [["01-roty30", "pass"]]}}
    got = judging.run(job, ["00_x", "01_y"], LIMITS)
    assert got == {"00_x": "broken", "01_y": "missing"}


def test_judges_outlive_the_thread_that_started_their_server(tmp_path):
    """In a fresh grader process (its server not started yet): a thread judges once and ends;
    the next judge, from another thread, is still served (the server does not die with the
    thread that started it)."""
    output = _output(tmp_path, HONEST)
    script = f"""
import threading
from course_kin.classroom.grader import judging
limits = judging.Limits(cpu_s=20.0, memory_mb=1024, start_cpu_s=60.0)
job = {{"mode": "judge", "seed": None, "trial_seed": 1, "problem_statuses": [],
        "output": {str(output)!r}}}
got = []
first = threading.Thread(target=lambda: got.append(judging.run(job, [["00", "00-frame-of-T03"]],
                                                               limits)))
first.start()
first.join()
got.append(judging.run(job, [["01", "01-roty30"]], limits))
print(got)
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=600, env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert done.stdout.strip() == ("[{('00', '00-frame-of-T03'): 'correct'}, "
                                   "{('01', '01-roty30'): 'correct'}]"), done.stderr[-500:]
