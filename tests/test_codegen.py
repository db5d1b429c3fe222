"""Generated numeric code and its cache: right numbers, no sympy on a warm cache, safe folders."""

import dataclasses
import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from course_kin.numeric import code_cache
from course_kin.numeric.code_cache import code_key, load_or_build
from course_kin.numeric.codegen import fill_source
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

x, y = sp.symbols("x y", real=True)
SOURCE = fill_source([x * y, sp.cos(x) - 2 * y, -x * sp.sin(y), sp.Integer(1)], (2, 2), (x, y))


def _builder(calls):
    def build():
        calls.append(1)
        return SOURCE
    return build


def _check_fill(fill):
    out = np.empty((2, 2, 3))
    xs, ys = np.array([0.0, 1.0, 2.0]), np.array([0.5, -1.0, 3.0])
    fill(out, xs, ys)
    np.testing.assert_allclose(out[0, 0], xs * ys, rtol=1e-15)
    np.testing.assert_allclose(out[0, 1], np.cos(xs) - 2 * ys, rtol=1e-15)
    np.testing.assert_allclose(out[1, 0], -xs * np.sin(ys), rtol=1e-15)
    np.testing.assert_array_equal(out[1, 1], 1.0)


def test_fill_source_writes_every_entry_and_broadcasts_numbers():
    fill = code_cache._compile(SOURCE, "<test>", "fill")
    _check_fill(fill)
    one = np.empty((2, 2))  # a single point: numbers in, slots of a (2, 2) array out
    fill(one, 1.0, 0.5)
    np.testing.assert_allclose(one, [[0.5, np.cos(1.0) - 1.0], [-np.sin(0.5), 1.0]], rtol=1e-15)
    assert "out=" in SOURCE and "return" not in SOURCE  # written in place, nothing returned


def test_fill_source_refuses_a_wrong_count():
    with pytest.raises(ValueError, match=r"entries: expected 4 for shape \(2, 2\), got 3"):
        fill_source([x, y, x], (2, 2), (x, y))


def test_arguments_cannot_clash_with_generated_names():
    odd = sp.symbols("out numpy t0", real=True)
    source = fill_source([odd[0] + odd[1] * odd[2]], (1,), odd)
    fill = code_cache._compile(source, "<test>", "fill")
    out = np.empty((1,))
    fill(out, 1.0, 2.0, 3.0)
    assert out[0] == 7.0


def test_miss_then_hit_from_the_file(tmp_path):
    calls = []
    key = code_key("test", 1)
    _check_fill(load_or_build(key, _builder(calls), folder=tmp_path))
    path = tmp_path / f"{key}.py"
    assert path.is_file() and path.read_text().startswith(f"# course_kin generated code: key {key}")
    _check_fill(load_or_build(key, _builder(calls), folder=tmp_path))
    assert calls == [1]  # built once, then read back
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary file left


@pytest.mark.parametrize("damage", [
    lambda text: text.replace("multiply", "multiplx"),  # body changed: hash differs
    lambda text: text[: len(text) // 2],  # truncated
    lambda text: "garbage\n",  # no header
    lambda text: "\xff\xfe not text",
])
def test_a_corrupted_file_is_rebuilt_not_run(tmp_path, damage):
    calls = []
    key = code_key("test", 2)
    load_or_build(key, _builder(calls), folder=tmp_path)
    path = tmp_path / f"{key}.py"
    path.write_text(damage(path.read_text()), encoding="latin-1")
    _check_fill(load_or_build(key, _builder(calls), folder=tmp_path))
    assert calls == [1, 1]
    assert path.read_text() == code_cache._with_header(key, SOURCE)  # repaired


def test_a_file_with_the_right_hash_but_broken_code_is_rebuilt(tmp_path):
    calls = []
    key = code_key("test", 3)
    (tmp_path / f"{key}.py").write_text(code_cache._with_header(key, "def fill(:\n"))
    _check_fill(load_or_build(key, _builder(calls), folder=tmp_path))
    assert calls == [1]


def test_a_foreign_file_is_never_executed(tmp_path):
    key = code_key("test", 4)
    marker = tmp_path / "ran"
    foreign = f"open({str(marker)!r}, 'w').close()\ndef fill(out, x, y):\n    pass\n"
    (tmp_path / f"{key}.py").write_text(f"# course_kin generated code: key {key} sha256 0\n"
                                         + foreign)
    _check_fill(load_or_build(key, _builder([]), folder=tmp_path))
    assert not marker.exists()


def _quietly(key, folder, calls):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return load_or_build(key, _builder(calls), folder=folder)


def test_absent_and_uncreatable_folder_works_in_memory(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    calls = []
    fill = _quietly(code_key("test", 5), blocker / "cache", calls)  # mkdir fails, even for root
    _check_fill(fill)
    assert calls == [1] and blocker.read_text() == "not a folder"


def test_absent_folder_is_created(tmp_path):
    folder = tmp_path / "new" / "deeper"
    _check_fill(_quietly(code_key("test", 6), folder, []))
    assert len(list(folder.iterdir())) == 1


def test_read_only_folder_works_in_memory(tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    calls = []
    monkeypatch.setattr(os, "replace", refuse)  # what a read-only folder does to the write
    _check_fill(_quietly(code_key("test", 7), tmp_path, calls))
    monkeypatch.undo()
    assert calls == [1] and list(tmp_path.iterdir()) == []  # temporary file removed


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="permissions do not stop root")
def test_read_only_folder_by_permissions(tmp_path):
    tmp_path.chmod(0o500)
    try:
        _check_fill(_quietly(code_key("test", 8), tmp_path, []))
    finally:
        tmp_path.chmod(0o700)


def test_key_changes_with_every_part():
    base = code_key("pose", repr(SCHEME), 6, True)
    other = dataclasses.replace(SCHEME, nominal_lengths=(350.0, 150.0, 250.0, 220.0, 226.0))
    renamed = dataclasses.replace(SCHEME, name="another robot")
    keys = {base, code_key("pose", repr(other), 6, True), code_key("pose", repr(renamed), 6, True),
            code_key("pose", repr(SCHEME), 5, True), code_key("pose", repr(SCHEME), 6, False)}
    assert len(keys) == 5
    assert code_key("pose", repr(SCHEME), 6, True) == base


def test_key_changes_with_the_versions(monkeypatch):
    base = code_key("pose", 1)
    monkeypatch.setattr(code_cache, "_sympy_version", lambda: "0.0.1")
    assert code_key("pose", 1) != base
    monkeypatch.setattr(code_cache, "GENERATOR_VERSION", "test")
    assert code_key("pose", 1) != base


def test_sympy_version_matches_the_installed_one():
    from importlib.metadata import version

    assert code_cache._sympy_version() == version("sympy") == sp.__version__


def test_cache_folder_from_the_environment(tmp_path):
    """Read from a mapping given here: the test process's own environment is left alone."""
    c, x, h = str(tmp_path / "c"), str(tmp_path / "x"), str(tmp_path / "h")
    environ = {"COURSE_KIN_CACHE": c, "XDG_CACHE_HOME": x, "HOME": h}
    assert Path(code_cache.cache_folder(environ)) == tmp_path / "c"
    del environ["COURSE_KIN_CACHE"]
    assert Path(code_cache.cache_folder(environ)) == tmp_path / "x" / "course_kin"
    environ["XDG_CACHE_HOME"] = ""
    assert Path(code_cache.cache_folder(environ)) == tmp_path / "h" / ".cache" / "course_kin"
    assert code_cache.cache_folder() == code_cache.cache_folder(dict(os.environ))


WARM = """
import json, sys
import numpy as np
from course_kin.numeric.pose import pose_function
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
fk = pose_function(SCHEME)
T = fk(np.deg2rad([45, 12, 22.5, -15, 90]))
R = fk(np.deg2rad([45, 12, 22.5, -15, 90]), dq=np.zeros(5))
print(json.dumps({"p": T[:3, 3].tolist(), "real": R[:3, 3].tolist(),
                  "sympy": "sympy" in sys.modules}))
"""


def test_warm_cache_needs_no_sympy(tmp_path):
    env = dict(os.environ, COURSE_KIN_CACHE=str(tmp_path))  # the child's environment only
    runs = [json.loads(subprocess.run([sys.executable, "-c", WARM], env=env, check=True,
                                      capture_output=True, text=True, timeout=120).stdout)
            for _ in range(2)]
    assert runs[0]["sympy"] is True  # cold: derived and generated with sympy
    assert runs[1]["sympy"] is False  # warm: read from the cache folder
    assert len(list(tmp_path.iterdir())) == 1  # one code: nominal, and real at q + dq, l + dl
    for run in runs:  # the paper's printed nominal position (mm)
        np.testing.assert_allclose(run["p"], [-347.4894, 347.4894, 794.2528], atol=6e-5)
        np.testing.assert_allclose(run["real"], run["p"], atol=1e-9)


COMMANDS = """
import contextlib, io, json, sys
from course_kin.cli.main import main
codes = []
for argv in (["sensitivity", "--q", "45", "12", "22.5", "-15", "90", "--json"],
             ["tolerance", "--q", "45", "12", "22.5", "-15", "90", "--tol-dq", "0.05",
              "--tol-dl", "0.1", "--samples", "2000", "--json"],
             ["compensate", "--q", "45", "12", "22.5", "-15", "90", "--dq", "0.3", "0", "0", "0",
              "0.2", "--dl", "0", "0.1", "0", "0", "0", "--json"]):
    with contextlib.redirect_stdout(io.StringIO()) as out:
        codes.append(main(argv))
    codes.append(json.loads(out.getvalue()) and 0)
print(json.dumps({"codes": codes, "sympy": "sympy" in sys.modules}))
"""


@pytest.mark.slow
def test_warm_cache_serves_the_jacobian_commands_without_sympy(tmp_path):
    """sensitivity, tolerance (its linear prediction) and compensate evaluate the error
    Jacobians from generated code too: once the cache is warm, no sympy is imported."""
    env = dict(os.environ, COURSE_KIN_CACHE=str(tmp_path))
    runs = [json.loads(subprocess.run([sys.executable, "-c", COMMANDS], env=env, check=True,
                                      capture_output=True, text=True, timeout=300).stdout)
            for _ in range(2)]
    assert runs[0]["codes"] == runs[1]["codes"] == [0] * 6
    assert runs[0]["sympy"] is True and runs[1]["sympy"] is False


# --- a cache folder that cannot be turned against its user -----------------------------------

Q_DEG, DQ_DEG = [45, 12, 22.5, -15, 90], [0.35, 0, 0, 0, 0]


def _plant(folder, marker):
    """In ``folder``: for every key the process computes, a file with a valid header whose code
    would leave ``marker`` behind (and return a wrong pose) if it ever ran."""
    from course_kin.numeric.pose import _pose_filler  # noqa: F401 - the key's parts below
    evil = (f"import numpy\nopen({str(marker)!r}, 'w').close()\n"
            "def fill(out, *args):\n    out[...] = 0.0\n")
    key = code_key("pose", code_cache.scheme_key(SCHEME), SCHEME.n_frames)
    (folder / f"{key}.py").write_text(code_cache._with_header(key, evil))
    return key


def _fresh_pose(folder, monkeypatch, capsys):
    """What a fresh process computes with ``COURSE_KIN_CACHE=folder``: the FANUC's real pose
    (its code read from that folder, or refused and built in memory) and what it wrote on
    stderr. Here, in this process, as a fresh one starts: the pose code's memo and the folders
    already refused emptied before (and the memo after). A child Python cost 0.6 s of CPU each
    time, for the same calls; only the warm-cache tests above are about a fresh interpreter."""
    from course_kin.numeric import pose

    monkeypatch.setenv("COURSE_KIN_CACHE", str(folder))
    monkeypatch.setattr(code_cache, "_REFUSED", set())
    capsys.readouterr()
    pose._pose_filler.cache_clear()
    try:
        T = pose.pose_function(SCHEME)(np.deg2rad(Q_DEG), dq=np.deg2rad(DQ_DEG))
    finally:
        pose._pose_filler.cache_clear()
    return T, capsys.readouterr().err


def _expected(fanuc_reference):
    q, dq = np.deg2rad(Q_DEG), np.deg2rad(DQ_DEG)
    return fanuc_reference(q, SCHEME.nominal_lengths, dq)[-1]


@pytest.mark.skipif(os.name != "posix", reason="owners and modes are POSIX")
@pytest.mark.parametrize("mode", [0o777, 0o1777, 0o770, 0o720])
def test_a_folder_others_can_write_is_never_read(tmp_path, mode, fanuc_reference, monkeypatch,
                                                 capsys):
    folder = tmp_path / "shared"
    folder.mkdir()
    marker = tmp_path / "ran"
    key = _plant(folder, marker)
    folder.chmod(mode)
    T, err = _fresh_pose(folder, monkeypatch, capsys)
    assert not marker.exists()  # nothing planted ran
    np.testing.assert_allclose(T, _expected(fanuc_reference), atol=1e-9)
    lines = err.splitlines()
    assert len(lines) == 1 and "writable by group or others" in lines[0]
    assert f"mode {mode & 0o777:04o}" in lines[0] and "built in memory" in lines[0]
    assert sorted(p.name for p in folder.iterdir()) == [f"{key}.py"]  # nothing written either


@pytest.mark.skipif(os.name != "posix" or os.geteuid() != 0,
                    reason="giving a folder to another user needs root")
def test_a_folder_of_another_user_is_never_read(tmp_path, fanuc_reference, monkeypatch, capsys):
    folder = tmp_path / "theirs"
    folder.mkdir(mode=0o700)
    marker = tmp_path / "ran"
    _plant(folder, marker)
    os.chown(folder, 12345, 12345)
    T, err = _fresh_pose(folder, monkeypatch, capsys)
    assert not marker.exists()
    np.testing.assert_allclose(T, _expected(fanuc_reference), atol=1e-9)
    assert err.count("\n") == 1 and "owned by uid 12345" in err


@pytest.mark.skipif(os.name != "posix" or os.geteuid() != 0,
                    reason="giving a file to another user needs root")
def test_a_file_of_another_user_in_a_safe_folder_is_never_run(tmp_path, fanuc_reference,
                                                               monkeypatch, capsys):
    folder = tmp_path / "mine"
    folder.mkdir(mode=0o700)
    marker = tmp_path / "ran"
    key = _plant(folder, marker)
    os.chown(folder / f"{key}.py", 12345, 12345)
    T, err = _fresh_pose(folder, monkeypatch, capsys)
    assert not marker.exists() and err == ""
    np.testing.assert_allclose(T, _expected(fanuc_reference), atol=1e-9)


def test_an_unsafe_folder_warns_once_and_builds_in_memory(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(code_cache, "_REFUSED", set())
    tmp_path.chmod(0o777)
    calls = []
    for _ in range(2):
        _check_fill(load_or_build(code_key("test", 9), _builder(calls), folder=tmp_path))
    assert calls == [1, 1] and list(tmp_path.iterdir()) == []
    assert capsys.readouterr().err.count("\n") == 1


def test_a_new_folder_is_made_for_the_user_alone(tmp_path):
    folder = tmp_path / "fresh"
    old = os.umask(0)  # the most permissive umask: the folder is still 0700
    try:
        _check_fill(load_or_build(code_key("test", 10), _builder([]), folder=folder))
    finally:
        os.umask(old)
    assert folder.stat().st_mode & 0o777 == 0o700
    assert all(p.stat().st_mode & 0o077 == 0 for p in folder.iterdir())


def test_the_folder_is_pruned_least_recently_used_first(tmp_path):
    def entry(i, size):
        path = tmp_path / f"{i:040x}.py"
        path.write_text("x" * size)
        os.utime(path, (1000 + i, 1000 + i))
        return path

    paths = [entry(i, 10) for i in range(10)]
    other = tmp_path / "notes.txt"
    other.write_text("not ours")
    stale = tmp_path / f"{paths[0].name}abc.tmp"
    stale.write_text("cut off")
    os.utime(stale, (0, 0))
    assert code_cache.prune(str(tmp_path), max_entries=4, max_bytes=10**6) == 7
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [p.name for p in paths[6:]] + ["notes.txt"])
    assert code_cache.prune(str(tmp_path), max_entries=100, max_bytes=25) == 2  # bytes cap
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [p.name for p in paths[8:]] + ["notes.txt"])


def test_saving_prunes(tmp_path, monkeypatch):
    monkeypatch.setattr(code_cache, "MAX_ENTRIES", 3)
    for i in range(6):
        load_or_build(code_key("test", "prune", i), _builder([]), folder=tmp_path)
    assert len(list(tmp_path.iterdir())) == 3


def test_unreadable_sources_mean_no_disk_cache(tmp_path, monkeypatch):
    monkeypatch.setattr(code_cache, "MODEL_SOURCES", ("model", "no_such_module.py"))
    assert code_key("test", 11) is None
    calls = []
    for _ in range(2):
        _check_fill(load_or_build(None, _builder(calls), folder=tmp_path))
    assert calls == [1, 1] and list(tmp_path.iterdir()) == []


SOURCES = """
import json, sys
from course_kin.numeric import code_cache
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
from course_kin.numeric import error_jacobians, pose
before = set(sys.modules)
pose._pose_source(SCHEME, SCHEME.n_frames)
error_jacobians.jacobian_source(SCHEME)
used = [m.__file__ for name, m in sys.modules.items()
        if name.startswith("course_kin") and getattr(m, "__file__", None)]
print(json.dumps({"used": used, "hashed": code_cache.source_files()}))
"""


def test_the_key_covers_every_source_that_shapes_the_code():
    """Every module of the package loaded while the pose and Jacobian code is written (the
    writers' own modules included) is hashed into the key, except the robot's data module,
    which supplies the scheme the key holds by value."""
    run = json.loads(subprocess.run([sys.executable, "-c", SOURCES], check=True,
                                    capture_output=True, text=True, timeout=300).stdout)
    hashed = {os.path.realpath(f) for f in run["hashed"]}
    used = {os.path.realpath(f) for f in run["used"]}
    data = {f for f in used if os.sep + "robots" + os.sep in f}
    assert used - data - hashed == set()
