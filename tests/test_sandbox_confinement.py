"""What a process inside the sandbox meets: the system-call filter, its own user, an /etc and a
/dev of a few entries, no way into the grader's environment or the runner's result pipe, a
control group per sandbox, caps on what comes back, a private folder that outlives no run.

Each probe runs real system calls in the sandbox and, as a control, outside it (in a forked
child of an ordinary process, where each of them is harmless), so a refusal seen inside is the
sandbox's doing, not the kernel's answer to anyone.
"""

import errno
import json
import os
import subprocess
import sys
import threading
import tracemalloc
from pathlib import Path

import pytest

from course_kin.classroom.grader import cgroups, sandbox, supervise, syscall_filter, workspace

needs_bwrap = pytest.mark.skipif(sandbox.available() != "", reason=sandbox.available() or "-")
needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="a user per slot needs root")
needs_cgroup = pytest.mark.skipif(bool(sandbox.warnings()), reason="; ".join(sandbox.warnings()))

# Each probe: a name and a system call with arguments that do nothing if the call is allowed
# (a bad descriptor, a missing path, a query), each made in a forked child. NR: x86-64 numbers.
PROBE = r'''
import ctypes, json, os, socket, sys
libc = ctypes.CDLL(None, use_errno=True)
C = ctypes.c_char_p
CALLS = {
    "unshare(CLONE_NEWUSER)": (272, 0x10000000),
    "clone(CLONE_NEWUSER)": (56, 0x10000000 | 17, 0, 0, 0, 0),
    "clone(CLONE_NEWNS)": (56, 0x00020000 | 17, 0, 0, 0, 0),
    "clone3": (435, 0, 0),
    "setns": (308, -1, 0),
    "mount": (165, 0, C(b"/nonexistent-ck"), 0, 0, 0),
    "umount2": (166, C(b"/nonexistent-ck"), 0),
    "pivot_root": (155, C(b"/nonexistent-ck"), C(b"/nonexistent-ck")),
    "chroot": (161, C(b"/nonexistent-ck")),
    "ptrace(PTRACE_TRACEME)": (101, 0, 0, 0, 0),
    "process_vm_readv": (310, os.getpid(), 0, 0, 0, 0, 0),
    "kcmp": (312, os.getpid(), os.getpid(), 0, 0, 0),
    "pidfd_getfd": (438, -1, 0, 0),
    "keyctl(GET_KEYRING_ID)": (250, 0, -3, 0),
    "request_key": (249, C(b"user"), C(b"ck-none"), 0, 0),
    "bpf": (321, 9999, 0, 0),
    "perf_event_open": (298, 0, 0, -1, -1, 0),
    "userfaultfd": (323, 0),
    "io_uring_setup": (425, 1, 0),
    "personality(ADDR_NO_RANDOMIZE)": (135, 0x0040000),
    "open_by_handle_at": (304, -1, 0, 0),
    "finit_module": (313, -1, C(b""), 0),
    "delete_module": (176, C(b"ck_no_such_module"), 0o4000),
    "kexec_file_load": (320, -1, -1, 0, C(b""), 0),
    "reboot(bad magic)": (169, 0, 0, 0, 0),
    "swapon": (167, C(b"/nonexistent-ck"), 0),
    "acct": (163, C(b"/nonexistent-ck")),
    "quotactl": (179, 0, 0, 0, 0),
    "clock_settime": (227, 1, 0),
    "settimeofday(NULL, NULL)": (164, 0, 0),
    "sethostname(bad length)": (170, 0, -1),
    "fsopen": (430, 0, 0),
    "ioctl(TIOCSTI)": (16, 0, 0x5412, 0),
}

def child(nr, *args):
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        ctypes.set_errno(0)
        ret = libc.syscall(ctypes.c_long(nr), *[a if isinstance(a, C) else ctypes.c_long(a)
                                                for a in args])
        if ret == 0 and nr == 56:
            os._exit(0)              # a clone that worked: its child leaves at once
        os.write(w, str(0 if ret >= 0 else ctypes.get_errno()).encode())
        os._exit(0)
    os.close(w)
    got = os.read(r, 32)
    os.waitpid(pid, 0)
    return int(got or 0)

out = {name: child(*call) for name, call in CALLS.items()}
try:
    socket.socket(40, socket.SOCK_STREAM).close(); out["socket(AF_VSOCK)"] = 0
except OSError as exc:
    out["socket(AF_VSOCK)"] = exc.errno
status = dict(line.split(":", 1) for line in open("/proc/self/status"))
out["Seccomp"] = status["Seccomp"].strip()
print(json.dumps(out))
'''
#: Calls that an unprivileged process makes without error (or with an error that is not
#: EPERM): refused inside, they show that the filter, not the lack of a privilege, refuses.
ALLOWED_OUTSIDE = ("unshare(CLONE_NEWUSER)", "clone(CLONE_NEWUSER)", "clone3",
                   "ptrace(PTRACE_TRACEME)", "process_vm_readv", "kcmp", "pidfd_getfd",
                   "keyctl(GET_KEYRING_ID)", "request_key", "io_uring_setup",
                   "personality(ADDR_NO_RANDOMIZE)", "open_by_handle_at", "fsopen",
                   "ioctl(TIOCSTI)", "setns")


def _inside(code: str, limits=None, limit=120, env=None) -> str:
    limits = limits or sandbox.Limits()
    with sandbox.prepared(limits) as box:
        cmd = sandbox.command([sys.executable, "-c", code], {}, limits, env, box=box)
        outcome = sandbox.run(cmd, limit, box=box, capture=2**20, errors=True)
    assert not outcome.killed, outcome.output
    return outcome.output.decode()


@pytest.mark.skipif(os.uname().machine != "x86_64", reason="the probe's numbers are x86-64's")
@needs_bwrap
@pytest.mark.slow
def test_the_filter_refuses_what_container_runtimes_refuse():
    outside = json.loads(subprocess.run([sys.executable, "-c", PROBE], capture_output=True,
                                        text=True, timeout=120, check=True).stdout)
    inside = json.loads(_inside(PROBE).splitlines()[-1])
    assert inside.pop("Seccomp") == "2" and outside.pop("Seccomp") == "0"
    wrong = {name: errno.errorcode.get(e, e) for name, e in inside.items()
             if e != (errno.ENOSYS if name == "clone3" else errno.EPERM)}
    assert wrong == {}, wrong
    not_telling = [n for n in ALLOWED_OUTSIDE if outside[n] == errno.EPERM]
    assert not_telling == [], f"these probes prove nothing here: {not_telling}"


def test_the_deny_list_covers_dockers_refusals_and_compiles():
    """Docker's default profile leaves these out of its allow list (a container without extra
    capabilities cannot make them); every one of them is on our list."""
    docker_refuses = {"unshare", "setns", "mount", "umount2", "pivot_root", "chroot", "bpf",
                      "perf_event_open", "kexec_load", "kexec_file_load", "init_module",
                      "finit_module", "delete_module", "open_by_handle_at", "userfaultfd",
                      "reboot", "swapon", "swapoff", "acct", "settimeofday", "clock_settime",
                      "iopl", "ioperm", "quotactl", "keyctl", "add_key", "request_key",
                      "process_vm_readv", "process_vm_writev", "kcmp", "pidfd_getfd",
                      "lookup_dcookie", "fsopen", "fsmount", "move_mount", "open_tree",
                      "syslog", "sethostname", "setdomainname", "io_uring_setup", "vhangup",
                      "nfsservctl", "uselib", "fanotify_init", "quotactl_fd", "mount_setattr"}
    listed = {name for names in syscall_filter.DENIED.values() for name in names}
    assert docker_refuses - listed == set()
    program = syscall_filter.compile_filter()
    assert len(program.bpf) % 8 == 0 and len(program.bpf) > 8 * len(program.denied)
    assert set(program.denied) | set(program.absent) >= listed


@needs_bwrap
@pytest.mark.slow
def test_no_nested_user_namespace_and_no_capability():
    out = _inside("""
import os, subprocess
print(subprocess.run(["unshare", "-U", "-r", "id", "-u"], capture_output=True, text=True)
      .returncode)
status = dict(line.split(":", 1) for line in open("/proc/self/status"))
print(status["CapEff"].strip(), status["CapBnd"].strip(), status["NoNewPrivs"].strip())
""")
    code, caps = out.split("\n")[:2]
    assert code != "0"                         # unshare -U -r fails: no uid 0 inside
    assert caps == "0000000000000000 0000000000000000 1"


@needs_bwrap
@pytest.mark.slow
def test_etc_and_dev_are_the_few_entries_the_course_needs(monkeypatch):
    monkeypatch.setenv("COURSE_KIN_TEST_SECRET", "s3cr3t-7d1e")
    out = _inside("""
import os, pwd, json
found = {"etc": sorted(os.listdir("/etc")), "dev": sorted(os.listdir("/dev")),
         "user": pwd.getpwuid(os.getuid()).pw_name, "uid": os.getuid()}
for path in ("/dev/evil", "/dev/shm/a", "/dev/shm/b", "/dev/shm/c", "/etc/evil"):
    try:
        with open(path, "wb") as f:
            f.write(b"x" * (30 * 2**20))
        found[path] = "written"
    except OSError as exc:
        found[path] = exc.errno
leaks = []
for pid in filter(str.isdigit, os.listdir("/proc")):
    try:
        if b"s3cr3t-7d1e" in open(f"/proc/{pid}/environ", "rb").read():
            leaks.append(pid)
    except OSError:
        pass
found["leaks"] = leaks
found["host"] = os.uname().nodename
print(json.dumps(found))
""")
    found = json.loads(out.splitlines()[-1])
    host_etc = set(os.listdir("/etc"))
    assert set(found["etc"]) <= {*sandbox.HOST_ETC, *sandbox.etc_files(0),
                                 *(n for n in host_etc if n.startswith("python3"))}
    assert len(found["etc"]) < len(host_etc) / 4
    assert set(found["dev"]) <= {"null", "zero", "full", "random", "urandom", "tty", "pts",
                                 "ptmx", "shm", "fd", "stdin", "stdout", "stderr", "core"}
    assert found["/dev/evil"] == errno.EROFS and found["/etc/evil"] in (errno.EROFS,
                                                                        errno.EACCES)
    assert found["/dev/shm/a"] == found["/dev/shm/b"] == "written"
    assert found["/dev/shm/c"] == errno.ENOSPC     # 64 MB in all, not half the RAM
    assert found["leaks"] == [] and found["host"] == "sandbox"
    assert found["user"] == "student"
    if os.geteuid() == 0:
        assert found["uid"] >= workspace.UID_BASE


@needs_bwrap
@pytest.mark.slow
def test_a_kernel_cannot_write_into_the_runners_pipe():
    """The runner's way: undumpable first, then a child of the same user looks for its pipe
    through /proc (the issue's /proc/2/fd/3) and bubblewrap's first process (/proc/1/fd)."""
    code = """
import os, subprocess, sys
from course_kin.classroom.grader.sandbox_runner import undumpable
fd = int(sys.argv[1])
print("undumpable", undumpable(), flush=True)
child = '''
import os, sys
wrote = []
for pid in filter(str.isdigit, os.listdir("/proc")):
    for n in range(0, 64):
        try:
            with open(f"/proc/{pid}/fd/{n}", "w") as f:
                f.write('{"notebook": "00_start_here", "forged": true}\\\\n')
            wrote.append(f"{pid}/{n}")
        except OSError:
            pass
print("wrote", wrote, flush=True)
'''
subprocess.run([sys.executable, "-c", child])
os.write(fd, b'{"notebook": "00_start_here", "from": "runner"}\\n')
"""
    channel = sandbox.Channel()
    limits = sandbox.Limits()
    with sandbox.prepared(limits) as box:
        cmd = sandbox.command([sys.executable, "-c", code, str(channel.fd)], {}, limits,
                              box=box)
        outcome = sandbox.run(cmd, 120, box=box, channel=channel, capture=2**16)
    printed = outcome.output.decode()
    assert "undumpable True" in printed
    wrote = printed.split("wrote ")[1].splitlines()[0]
    assert all(not w.endswith(f"/{channel.fd}") for w in eval(wrote)), wrote
    assert outcome.lines == [b'{"notebook": "00_start_here", "from": "runner"}']


def test_a_result_line_is_capped_before_it_is_read():
    """A 64 MB line through the pipe: kept as "too large", read with a few MB at most."""
    r, w = os.pipe()

    def write():
        with os.fdopen(w, "wb") as f:
            f.write(b'{"notebook": "00_start_here", "answers": {"00-deg": "')
            for _ in range(64):
                f.write(b"x" * 2**20)
            f.write(b'"}}\n{"notebook": "01_next", "answers": {}}\n')
    writer = threading.Thread(target=write)
    tracemalloc.start()
    writer.start()
    lines = supervise.read_lines(r)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    writer.join()
    os.close(r)
    assert lines == [b'{"notebook": "00_start_here", "too_large": true}',
                     b'{"notebook": "01_next", "answers": {}}']
    assert peak < 2 * supervise.LINE_CAP          # not the 64 MB


def test_all_lines_together_are_capped():
    r, w = os.pipe()
    line = b'{"notebook": "n", "x": "' + b"y" * 900 + b'"}\n'
    writer = threading.Thread(target=lambda: (os.write(w, line * 50), os.close(w)))
    writer.start()
    lines = supervise.read_lines(r, line_cap=1000, total_cap=10_000)
    writer.join()
    os.close(r)
    assert lines[:10] == [line[:-1]] * 10 and len(lines) < 50
    assert sum(map(len, lines)) <= 10_000


@needs_root
def test_each_concurrent_sandbox_has_its_own_user():
    with workspace.slot() as a, workspace.slot() as b, workspace.slot() as c:
        assert len({a, b, c}) == 3
    done = subprocess.run([sys.executable, "-c",   # another grader process takes another slot
                           "from course_kin.classroom.grader import workspace\n"
                           "with workspace.slot() as n: print(n)"],
                          capture_output=True, text=True, timeout=60, check=True)
    with workspace.slot() as mine:
        assert int(done.stdout) == mine           # released when that process ended


@needs_cgroup
@needs_bwrap
@pytest.mark.slow
def test_the_control_group_caps_the_sandbox_as_a_whole():
    """Four processes of 300 MB each, under a 600 MB budget for the whole sandbox (each alone
    is under its address-space limit): not all of them live; 100 processes under 40."""
    limits = sandbox.Limits(memory_mb=600, processes=40)
    out = _inside("""
import os, subprocess, sys, time
hold = "x = bytearray(300 * 2**20); import time; time.sleep(20)"
procs = [subprocess.Popen([sys.executable, "-c", hold]) for _ in range(4)]
time.sleep(8)
print("alive", sum(p.poll() is None for p in procs))
started = 0
try:
    for _ in range(100):
        if os.fork() == 0:
            time.sleep(5); os._exit(0)
        started += 1
except OSError:
    pass
print("started", started)
for p in procs:
    p.kill()
""", limits, limit=180)
    alive = int(out.split("alive ")[1].split()[0])
    started = int(out.split("started ")[1].split()[0])
    assert alive < 4 and started < 40


def test_the_cgroup_settings_follow_the_limits():
    limits = sandbox.Limits(memory_mb=1024, processes=64, cpus=0.5)
    two, one = cgroups.v2_settings(limits), cgroups.v1_settings(limits)
    assert two["memory.max"] == str(2**30) == one["memory"]["memory.limit_in_bytes"]
    assert two["pids.max"] == "64" == one["pids"]["pids.max"]
    assert two["cpu.max"] == "50000 100000" and one["cpu"]["cpu.cfs_quota_us"] == "50000"


def test_a_dead_runs_folder_is_removed_by_the_next_run(tmp_path):
    env = {**os.environ, "TMPDIR": str(tmp_path)}
    started = subprocess.Popen([sys.executable, "-c",
                                "from course_kin.classroom.grader import workspace\n"
                                "import os, time\n"
                                "with workspace.grading_folder() as g:\n"
                                "    open(os.path.join(g, 'answer.ipynb'), 'w').write('x')\n"
                                "    print(g, flush=True)\n"
                                "    time.sleep(600)\n"],
                               env=env, stdout=subprocess.PIPE, text=True)
    try:
        folder = Path(started.stdout.readline().strip())
    finally:
        started.kill()                            # kill -9: no clean-up of its own
        started.wait()
    assert (folder / "answer.ipynb").exists()
    private = tmp_path / f"course-kin-{os.geteuid()}"
    assert folder.is_relative_to(private) and (private.stat().st_mode & 0o777) == 0o700
    assert [p for p in tmp_path.iterdir() if p != private] == []   # nothing else in TMPDIR
    subprocess.run([sys.executable, "-c", "from course_kin.classroom.grader import workspace\n"
                    "workspace.run_folder()"], env=env, timeout=60, check=True)
    assert not folder.exists()
    assert sorted(p.name for p in private.iterdir()) == []


def test_a_private_folder_someone_else_made_is_refused(tmp_path, monkeypatch):
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile
    monkeypatch.setattr(tempfile, "tempdir", None)
    (tmp_path / f"course-kin-{os.geteuid()}").mkdir(mode=0o755)
    os.chmod(tmp_path / f"course-kin-{os.geteuid()}", 0o755)
    with pytest.raises(OSError, match="mode 0700"):
        workspace.private_folder()


@needs_bwrap
@pytest.mark.slow
def test_without_a_control_group_the_whole_sandbox_still_stops_at_its_cpu_time(monkeypatch):
    """As a non-root grader, where cgroup v1 is root's: three spinning processes, each under its
    own 1 s (prlimit) and a short-lived one started every 0.1 s; their sum, the ended ones'
    included (read from /proc through the processes that waited for them), stops the sandbox.
    (1 s, not more: the spinners never stop, and the sum passes 1 s, read every 0.5 s, while
    each has about a third of it, at most 0.7 s on two cores.)"""
    from course_kin.classroom.grader import cgroups, supervise

    monkeypatch.setattr(cgroups, "layout", lambda: (None, "none in this test"))
    limits = sandbox.Limits(cpu_s=1)
    with sandbox.prepared(limits) as box:
        assert box.group is None
        cmd = sandbox.command(["sh", "-c", "for i in 1 2 3; do (while :; do :; done) & done; "
                               "while :; do (i=0; while [ $i -lt 20000 ]; do i=$((i+1)); done) & "
                               "sleep 0.1; done"], {}, limits, box=box)
        outcome = sandbox.run(cmd, 300, box=box)
    assert outcome.killed == "cpu"
    assert supervise.tree_cpu_seconds(os.getpid()) > 0


@needs_cgroup
@needs_bwrap
@pytest.mark.slow
def test_the_whole_sandbox_stops_at_its_cpu_time():
    """Three spinning processes share the sandbox's one CPU: none reaches its own 1 s, their
    sum does, and the sandbox is stopped for it (not at the 300 s wall limit). (1 s: each
    spinner has a third of the sum, read every 0.5 s, at most 0.5 s; a larger cap proves no
    more.)"""
    limits = sandbox.Limits(cpu_s=1)
    with sandbox.prepared(limits) as box:
        cmd = sandbox.command(["sh", "-c", "for i in 1 2 3; do (while :; do :; done) & done; "
                               "wait"], {}, limits, box=box)
        outcome = sandbox.run(cmd, 300, box=box)
        assert box.group.cpu_seconds() >= 1
    assert outcome.killed == "cpu"
