"""One sandbox per submission: Debian's bubblewrap (``bwrap``) around the graded kernels.

Inside, the system (``/usr``, ``/etc``), Python and the course package are read-only, the answer
key's whole subpackage (:data:`KEY`, every module and cache in it) is replaced by a folder the
grader gives (a stand-in that knows the student's numbers, no answer; empty if none), and the
grader's files are not there at all; the
submission's copy lives on a size-limited tmpfs (the only writable place besides a fresh empty
home and ``/tmp``, also tmpfs); there is no network (a new network namespace: loopback only),
its own PID namespace (the grader, other sandboxes and their command lines are invisible; when
the sandbox's first process dies, the kernel ends every process in it), and limits on memory
(address space), processes, file size and CPU time (``prlimit``). Run as root, the sandbox drops
to the user ``nobody`` first, since the process limit does not apply to root.

:func:`run` starts it, reads at most ``max_output`` bytes of its standard output and kills the
whole tree at the time limit.

>>> cmd = command(["python3", "-c", "pass"], {"/grading": "/tmp"}, Limits())
>>> cmd[0], "--unshare-net" in cmd, "--unshare-pid" in cmd, "--die-with-parent" in cmd
('bwrap', True, True, True)
"""

from __future__ import annotations

import functools
import os
import shutil
import signal
import subprocess
import sys
import threading
from dataclasses import dataclass
from pathlib import Path

#: The subpackage a graded kernel must not see (the answer key), relative to the package: the
#: sandbox shows another folder in its place, so nothing under it is visible, whatever it holds.
KEY = Path("classroom", "key")
#: Where the submission's writable copy lives inside the sandbox, and the fresh home.
WORK = "/submission"
HOME = "/home/student"
NOBODY = 65534


@dataclass(frozen=True)
class Limits:
    """What one sandbox may use: memory (MB of address space per process), processes, the size
    of any file written and of each tmpfs (MB), CPU seconds per process."""

    memory_mb: int = 4096
    processes: int = 256
    file_mb: int = 64
    tmpfs_mb: int = 256
    cpu_s: int = 1800


def package_dir() -> Path:
    """The installed ``course_kin`` package's folder (what the sandbox shows read-only)."""
    import course_kin
    return Path(course_kin.__file__).resolve().parent


def _readonly_roots() -> list[Path]:
    """The folders Python and the package need, read-only: the interpreter's prefixes, the
    venv, the package itself (only the package: not the repository around it)."""
    roots = {Path(p).resolve() for p in (sys.prefix, sys.base_prefix, sys.exec_prefix)}
    roots.add(Path(sys.executable).resolve().parent.parent)
    roots.add(package_dir())
    keep = []
    for root in sorted(roots, key=lambda p: len(p.parts)):
        if str(root).startswith(("/usr/", "/etc/")) or str(root) == "/usr":
            continue
        if not any(root.is_relative_to(k) for k in keep):
            keep.append(root)
    return keep


def _dirs_above(path: Path, made: set) -> list[str]:
    out = []
    for parent in reversed(path.parents[:-1] if len(path.parts) > 1 else []):
        if str(parent) not in made:
            made.add(str(parent))
            out += ["--perms", "0755", "--dir", str(parent)]
    return out


def command(inner: list[str], readonly: dict[str, str], limits: Limits,
            env: dict[str, str] | None = None, key_stand_in: str | None = None) -> list[str]:
    """The ``bwrap`` command line running ``inner`` in a sandbox; ``readonly`` maps a folder
    inside to the host folder shown there (read-only); ``key_stand_in`` is the host folder shown
    in place of the answer key's subpackage (an empty read-only folder when None)."""
    cmd = ["bwrap", "--unshare-pid", "--unshare-net", "--unshare-ipc", "--unshare-uts",
           "--unshare-cgroup-try", "--die-with-parent", "--new-session",
           "--ro-bind", "/usr", "/usr", "--ro-bind", "/etc", "/etc"]
    for top in ("/bin", "/sbin", "/lib", "/lib32", "/lib64"):
        if os.path.islink(top):
            cmd += ["--symlink", os.readlink(top), top]
        elif os.path.isdir(top):
            cmd += ["--ro-bind", top, top]
    cmd += ["--proc", "/proc", "--dev", "/dev"]
    made: set = {"/", "/usr", "/etc"}
    # The writable places first: a venv or a course that lives under /tmp on the host (a CI
    # clone, a temporary checkout) is bound over the fresh /tmp afterwards, not hidden by it.
    size = str(limits.tmpfs_mb * 2**20)
    for place in ("/tmp", HOME, WORK):
        cmd += _dirs_above(Path(place), made)
        cmd += ["--perms", "1777", "--size", size, "--tmpfs", place]
        made.add(place)
    for root in _readonly_roots():
        cmd += _dirs_above(root, made) + ["--ro-bind", str(root), str(root)]
    key = str(package_dir() / KEY)
    if key_stand_in is None:
        cmd += ["--tmpfs", key, "--remount-ro", key]
    else:
        cmd += ["--ro-bind", str(key_stand_in), key]
    for inside, host in readonly.items():
        cmd += _dirs_above(Path(inside), made) + ["--ro-bind", str(host), inside]
    cmd += ["--clearenv", "--chdir", WORK]
    # PYTHONPATH: the kernels import the very package the grader runs (a checkout, a worktree),
    # not another install the interpreter's own paths may name
    for name, value in {"HOME": HOME, "PATH": f"{Path(sys.executable).parent}:/usr/bin:/bin",
                        "LANG": "C.UTF-8", "PYTHONPATH": str(package_dir().parent),
                        **(env or {})}.items():
        cmd += ["--setenv", name, value]
    if os.geteuid() == 0:   # RLIMIT_NPROC does not hold root: become nobody first
        cmd += ["--cap-add", "CAP_SETUID", "--cap-add", "CAP_SETGID", "--",
                "setpriv", f"--reuid={NOBODY}", f"--regid={NOBODY}", "--clear-groups",
                "--inh-caps=-all", "--bounding-set=-all"]
    else:
        cmd += ["--"]
    cmd += ["prlimit", f"--as={limits.memory_mb * 2**20}", f"--nproc={limits.processes}",
            f"--fsize={limits.file_mb * 2**20}", f"--cpu={limits.cpu_s}", "--core=0", "--"]
    return cmd + list(inner)


@functools.cache
def available() -> str:
    """``""`` when a sandbox can be made here, else the reason (one line)."""
    if shutil.which("bwrap") is None:
        return "bubblewrap (bwrap) is not installed: run 'make grading-tools' (Debian's " \
               "bubblewrap package), or grade in the container the guide shows"
    probe = command([sys.executable, "-c", "import course_kin"], {}, Limits())
    try:
        done = subprocess.run(probe, capture_output=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"bwrap cannot start a sandbox here ({type(exc).__name__})"
    if done.returncode != 0:
        err = done.stderr.decode("utf-8", "replace").strip().splitlines()
        return f"bwrap cannot start a sandbox here ({err[-1] if err else done.returncode})"
    return ""


def run(cmd: list[str], limit: float, max_output: int = 64 * 2**20,
        env: dict[str, str] | None = None, cwd: str | None = None) -> tuple[bytes, bool]:
    """Run ``cmd`` (a sandbox, or with ``--no-sandbox`` the runner itself); returns ``(its
    standard output, at most max_output bytes; whether it was killed at the time limit)``.
    The whole process group is killed at ``limit`` seconds, and anything left when it ends."""
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, start_new_session=True, env=env, cwd=cwd)
    chunks, size = [], [0]

    def drain():
        while True:
            block = proc.stdout.read(65536)
            if not block:
                return
            if size[0] < max_output:
                chunks.append(block[: max_output - size[0]])
                size[0] += len(chunks[-1])

    reader = threading.Thread(target=drain, daemon=True)
    reader.start()
    killed = False
    try:
        proc.wait(timeout=limit)
    except subprocess.TimeoutExpired:
        killed = True
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        proc.wait()
    reader.join(10)
    proc.stdout.close()
    return b"".join(chunks), killed
