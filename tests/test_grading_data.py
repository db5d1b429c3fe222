"""Answers as data and the sandbox itself: what crosses, what is refused, what is confined."""

import os
import secrets
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import course_kin
from course_kin.classroom.grader import sandbox, verdicts
from course_kin.classroom.kernel import answer_data

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("value", [
    None, True, 0, -7, 10**40, 1.5, float("inf"), 2 - 3j, "T_0_3", [1, [2.0, "x"]], (4, 5),
    {"dq1", "dl2"}, np.arange(6.0).reshape(2, 3), np.array([1, 2]), np.float64(0.25),
])
def test_plain_values_come_back_as_they_went(value):
    back = answer_data.load(answer_data.dump(value))
    if isinstance(value, np.ndarray):
        assert isinstance(back, np.ndarray) and back.shape == value.shape
        assert np.array_equal(back, value)
    else:
        assert back == value and type(back) is type(value.item() if hasattr(value, "item")
                                                      else value)


def test_sympy_trees_are_rebuilt_from_sympy_itself():
    q, d = sp.symbols("q dq", real=True)
    for expr in [sp.cos(q + d) - sp.sin(q) * sp.Rational(3, 7), sp.pi / 12,
                 sp.Matrix([[sp.cos(q), -sp.sin(q)], [sp.sin(q), sp.cos(q)]]),
                 sp.sqrt(2) * sp.Float("0.125", 30) + sp.atan2(q, d), sp.E ** (sp.I * q)]:
        back = answer_data.load(answer_data.dump(expr))
        assert back == expr
        assert all(s.is_real for s in back.free_symbols)


def test_what_is_not_data_does_not_pass():
    class Liar(int):
        __eq__ = lambda self, other: True   # noqa: E731
        __class__ = property(lambda self: int)
    assert isinstance(answer_data.load(answer_data.dump(Liar(3))), answer_data.Unreadable)

    class Sneaky(sp.Symbol):
        pass
    back = answer_data.load(answer_data.dump(sp.cos(Sneaky("q"))))
    assert isinstance(back, answer_data.Unreadable)
    assert isinstance(answer_data.load(answer_data.dump(lambda: 1)), answer_data.Unreadable)
    for forged in [{"t": "sympy", "v": ["__import__", ["Symbol", "os", {}]]},
                   {"t": "sympy", "v": ["Symbol", "q", {"evaluate": "os.system"}]},
                   {"t": "sympy", "v": ["Float", "__import__('os')", 53]},
                   {"t": "array", "shape": [3], "v": [{"t": "int", "v": "1"}]},
                   {"t": "eval", "v": "1+1"}, "not even a dict", [1, 2]]:
        assert isinstance(answer_data.load(forged), answer_data.Unreadable | sp.Symbol), forged
    deep = []
    for _ in range(500):
        deep = [deep]
    assert answer_data.dump(deep)["t"] == "too large"
    assert isinstance(answer_data.load(answer_data.dump(deep)), answer_data.TooLarge)


def test_the_grader_judges_data_with_the_key():
    assert verdicts.judge("00-deg", answer_data.dump(-sp.pi / 12), None) == "correct"
    assert verdicts.judge("00-deg", answer_data.dump("-pi/12"), None) == "not yet"
    assert verdicts.judge("00-deg", {"t": "other", "kind": "x"}, None) == "not yet"
    handed = verdicts.plan(["02-inverse", "00-deg"], None, trial_seed=5)
    assert handed["00-deg"] == {"kind": "symbolic"} and "trials" in handed["02-inverse"]
    assert verdicts.plan(["02-inverse"], None, trial_seed=5)["02-inverse"] == \
        handed["02-inverse"]                                   # the judge draws them again
    inputs = [[answer_data.load(a) for a in args] for args in handed["02-inverse"]["trials"]]
    right = [{"result": answer_data.dump(np.linalg.inv(args[0]))} for args in inputs]
    assert verdicts.judge("02-inverse", {"t": "calls", "v": right}, None, 5) == "correct"
    assert verdicts.judge("02-inverse", {"t": "calls", "v": right}, None, 6) == "not yet"
    wrong = [{"result": answer_data.dump(args[0])} for args in inputs]
    assert verdicts.judge("02-inverse", {"t": "calls", "v": wrong}, None, 5) == "not yet"
    assert verdicts.judge("02-inverse", {"t": "calls", "v": right[:1]}, None, 5) == "not yet"
    late = [{"timeout": True}] * len(inputs)
    assert verdicts.judge("02-inverse", {"t": "calls", "v": late}, None, 5) == "undecided"


needs_bwrap = pytest.mark.skipif(sandbox.available() != "", reason=sandbox.available() or "-")


def _inside(code: str, limits=None, limit=120):
    limits = limits or sandbox.Limits()
    with sandbox.prepared(limits) as box:
        cmd = sandbox.command([sys.executable, "-c", code], {}, limits, box=box)
        outcome = sandbox.run(cmd, limit, box=box, capture=2**20)
    return outcome.output.decode(), outcome.killed != ""


@needs_bwrap
@pytest.mark.slow
def test_the_sandbox_confines_its_code():
    code = f"""
import os, socket, sys
print("pids", sorted(int(p) for p in os.listdir("/proc") if p.isdigit()))
print("grader", os.path.exists("/proc/{os.getpid()}/cmdline") and
      b"pytest" in open("/proc/{os.getpid()}/cmdline", "rb").read())
try:
    socket.create_connection(("1.1.1.1", 53), timeout=3); print("net yes")
except OSError:
    print("net no")
print("home", os.listdir(os.path.expanduser("~")))
print("repo", os.path.exists({str(ROOT / '.git')!r}), os.path.exists({str(ROOT / 'tests')!r}))
try:
    import course_kin.classroom.key as key
    print("key", hasattr(key, "expected"), hasattr(key, "EXERCISES"))
except ImportError:
    print("key", "not importable")
print("keydir", sorted(os.listdir({str(Path(course_kin.__file__).parent / "classroom" / "key")!r})))
try:
    import course_kin.classroom.key.frames as early
    print("early", hasattr(early, "e00_deg"))
except ImportError:
    print("early", "not importable")
for path in ("/usr/evil", {str(Path(course_kin.__file__))!r}, "/etc/evil"):
    try:
        open(path, "a").write("x"); print("wrote", path)
    except OSError:
        pass
open("/tmp/ok", "w").write("x"); open("here.txt", "w").write("x"); print("writable", "yes")
"""
    out, killed = _inside(code)
    assert not killed, out
    lines = dict(line.split(" ", 1) for line in out.splitlines())
    assert max(eval(lines["pids"])) < 100            # its own PID namespace
    assert lines["grader"] == "False"
    assert lines["net"] == "no"
    assert lines["home"] == "[]"
    assert lines["repo"] == "False False"
    assert lines["key"] in ("False False", "not importable")
    assert lines["early"] in ("False", "not importable")
    assert lines["keydir"] == "[]"               # the key's folder, covered as a whole
    assert "wrote" not in lines
    assert lines["writable"] == "yes"


@needs_bwrap
@pytest.mark.slow
def test_the_sandbox_limits_memory_processes_and_file_size():
    limits = sandbox.Limits(memory_mb=1024, processes=64, file_mb=8)
    out, _ = _inside("""
try:
    block = bytearray(3 * 2**30); print("memory yes")
except MemoryError:
    print("memory no")
import os, time
children = 0
try:
    for _ in range(400):
        if os.fork() == 0:
            time.sleep(30); os._exit(0)
        children += 1
except OSError:
    pass
print("children", children)
try:
    with open("big", "wb") as f:
        f.write(b"x" * (20 * 2**20))
    print("file yes")
except OSError:
    print("file no")
""", limits)
    assert "memory no" in out
    children = int(out.split("children ")[1].split()[0])
    assert children < 64
    assert "file no" in out


@needs_bwrap
@pytest.mark.slow
def test_the_whole_tree_ends_at_the_time_limit():
    mark = f"course-kin-sleeper-{secrets.token_hex(6)}"   # this run's own, in /proc machine-wide
    code = (f"import subprocess, sys, time\n"
            f"subprocess.Popen(['sleep', '600', '{mark}'][:2], start_new_session=True)\n"
            f"subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(600)', "
            f"'{mark}'], start_new_session=True)\n"
            f"print('started', flush=True)\ntime.sleep(600)\n")
    out, killed = _inside(code, limit=20)
    assert killed and "started" in out
    left = [p for p in os.listdir("/proc") if p.isdigit() and _has(p, mark)]
    assert left == []


def _has(pid, mark):
    try:
        return mark.encode() in Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return False


def test_without_bwrap_the_reason_is_one_line(monkeypatch):
    sandbox.available.cache_clear()
    monkeypatch.setenv("PATH", "/nonexistent")
    try:
        reason = sandbox.available()
    finally:
        sandbox.available.cache_clear()
    assert "bwrap" in reason and "\n" not in reason


def test_output_is_capped_and_read_to_the_end():
    outcome = sandbox.run([sys.executable, "-c",
                           "import sys\nfor _ in range(2000): sys.stdout.write('x' * 10000)"],
                          120, capture=1000)
    assert len(outcome.output) == 1000 and not outcome.killed   # read to the end
    assert subprocess.run(["true"]).returncode == 0
