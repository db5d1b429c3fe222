"""A control group per sandbox: the memory, processes and CPU of all its processes together.

Per-process limits (``prlimit``) do not add up: 256 processes of 4 GB each are 1 TB, and a
tmpfs is no process's memory. A control group counts the whole sandbox, its tmpfs pages
included. :func:`layout` finds where this grader may make groups:

- **cgroup v2**, the unified hierarchy, when the ``memory``, ``pids`` and ``cpu`` controllers
  can be given to a folder of ours: the hierarchy's root (root on a host), or the grader's own
  group when it is alone in it (a delegated ``systemd-run --scope -p Delegate=yes``, a
  container whose only process is the grader): the grader then moves into a leaf of its own;
- **cgroup v1** (the hybrid layout of older hosts and some containers): the ``memory``,
  ``pids``, ``cpu`` and ``cpuacct`` hierarchies, when writable;
- none: :func:`layout` says why, in one line, and the sandbox keeps its per-process limits.

:class:`Group` is one sandbox's group: made with its limits, entered by the sandbox's first
process before it runs anything (:meth:`Group.enter_command`), its CPU time read while it runs,
every process in it killed and the group removed at the end. Groups live in a folder per
grader run (``course-kin-PID-N``); the folders of runs that died are removed by the next run.

>>> Limits = __import__("collections").namedtuple("Limits", "memory_mb processes cpus")
>>> v2_settings(Limits(4096, 256, 1.0))["pids.max"]
'256'
"""

from __future__ import annotations

import atexit
import functools
import itertools
import os
import signal
import time
from dataclasses import dataclass
from pathlib import Path

CONTROLLERS = ("memory", "pids", "cpu")
V1 = ("memory", "pids", "cpu", "cpuacct")
PERIOD_US = 100_000
_counter = itertools.count()


@dataclass(frozen=True)
class Layout:
    """Where this grader's groups go: ``version`` 2 (one folder) or 1 (one per hierarchy)."""

    version: int
    parents: tuple[tuple[str, Path], ...]   # (controller or "unified", the run's folder)


def _mounts() -> dict[str, Path]:
    """cgroup mount points: "unified" for v2, else each v1 controller."""
    found = {}
    try:
        lines = Path("/proc/self/mountinfo").read_text().splitlines()
    except OSError:
        return found
    for line in lines:
        left, _, right = line.partition(" - ")
        fields, kind = left.split(), right.split()
        if len(fields) < 5 or not kind:
            continue
        if kind[0] == "cgroup2":
            found.setdefault("unified", Path(fields[4]))
        elif kind[0] == "cgroup" and len(kind) >= 3:
            for option in kind[2].split(","):
                if option in V1:
                    found.setdefault(option, Path(fields[4]))
    return found


def _own_paths() -> dict[str, str]:
    """This process's group in each hierarchy ("unified" for v2)."""
    own = {}
    for line in Path("/proc/self/cgroup").read_text().splitlines():
        _, names, path = line.split(":", 2)
        for name in (names.split(",") if names else ["unified"]):
            own[name] = path
    return own


def _write(path: Path, text: str) -> None:
    with open(path, "w") as f:
        f.write(text)


def _enable(folder: Path) -> None:
    """Give the controllers to ``folder``'s children (v2)."""
    have = set((folder / "cgroup.subtree_control").read_text().split())
    missing = [c for c in CONTROLLERS if c not in have]
    if missing:
        _write(folder / "cgroup.subtree_control", " ".join(f"+{c}" for c in missing))


RUN = f"course-kin-{os.getpid()}-{time.time_ns() % 10**9}"


def _run_folder(parent: Path) -> Path:
    run = parent / RUN
    run.mkdir(mode=0o755, exist_ok=True)
    atexit.register(_remove_run, run)
    return run


def _remove_run(run: Path) -> None:
    try:
        run.rmdir()
    except OSError:
        pass


def _v2(mount: Path, own: str) -> Layout:
    root = mount
    available = set((root / "cgroup.controllers").read_text().split())
    if not set(CONTROLLERS) <= available:
        raise OSError(f"cgroup v2 controllers {' '.join(sorted(set(CONTROLLERS) - available))}"
                      " not available")
    errors = []
    for parent in (root, mount / own.lstrip("/")):
        try:
            if parent != root:   # our own group: move into a leaf first (no process may stay)
                procs = (parent / "cgroup.procs").read_text().split()
                if procs != [str(os.getpid())]:
                    raise OSError("the grader is not alone in its cgroup")
                leaf = parent / f"course-kin-grader-{os.getpid()}"
                leaf.mkdir(exist_ok=True)
                _write(leaf / "cgroup.procs", str(os.getpid()))
            _enable(parent)
            clean_stale(parent)
            run = _run_folder(parent)
            _enable(run)
            return Layout(2, (("unified", run),))
        except OSError as exc:
            errors.append(exc.strerror or str(exc))
    raise OSError(f"cgroup v2 not delegated here ({'; '.join(errors)})")


def _v1(mounts: dict, own: dict) -> Layout:
    missing = [c for c in V1 if c not in mounts]
    if missing:
        raise OSError(f"cgroup v1 hierarchies {' '.join(missing)} not mounted")
    parents = []
    for controller in V1:
        parent = mounts[controller] / own.get(controller, "/").lstrip("/")
        clean_stale(parent)
        parents.append((controller, _run_folder(parent)))
    return Layout(1, tuple(parents))


@functools.cache
def layout() -> tuple[Layout | None, str]:
    """``(where groups go, "")``, or ``(None, why not)``: computed once per grader run."""
    mounts = _mounts()
    try:
        own = _own_paths()
    except (OSError, ValueError):
        return None, "no /proc/self/cgroup"
    reasons = []
    if "unified" in mounts:
        try:
            return _v2(mounts["unified"], own.get("unified", "/")), ""
        except OSError as exc:
            reasons.append(exc.strerror or str(exc))
    if any(c in mounts for c in V1):
        try:
            return _v1(mounts, own), ""
        except OSError as exc:
            reasons.append(f"cgroup v1: {exc.strerror or exc}")
    if not mounts:
        reasons.append("no cgroup file system mounted")
    return None, "; ".join(reasons)


def v2_settings(limits) -> dict[str, str]:
    """The v2 files of a sandbox's group and what they get."""
    return {"memory.max": str(limits.memory_mb * 2**20), "memory.swap.max": "0",
            "pids.max": str(limits.processes),
            "cpu.max": f"{max(1000, int(limits.cpus * PERIOD_US))} {PERIOD_US}"}


def v1_settings(limits) -> dict[str, dict[str, str]]:
    """The v1 files of a sandbox's group, per hierarchy, in the order they must be written."""
    memory = str(limits.memory_mb * 2**20)
    return {"memory": {"memory.limit_in_bytes": memory, "memory.memsw.limit_in_bytes": memory},
            "pids": {"pids.max": str(limits.processes)},
            "cpu": {"cpu.cfs_period_us": str(PERIOD_US),
                    "cpu.cfs_quota_us": str(max(1000, int(limits.cpus * PERIOD_US)))},
            "cpuacct": {}}


class Group:
    """One sandbox's control group (``layout`` from :func:`layout`)."""

    def __init__(self, where: Layout, limits):
        name = f"sandbox-{next(_counter)}"
        self.folders: list[tuple[str, Path]] = []
        try:
            for controller, run in where.parents:
                folder = run / name
                folder.mkdir(mode=0o755)
                self.folders.append((controller, folder))
                if where.version == 2:
                    settings = v2_settings(limits)
                else:
                    settings = v1_settings(limits)[controller]
                for file, value in settings.items():
                    if (folder / file).exists():   # no swap accounting: no swap file
                        _write(folder / file, value)
        except OSError:
            self.remove()
            raise
        self.version = where.version

    def procs_files(self) -> list[str]:
        return [str(folder / "cgroup.procs") for _, folder in self.folders]

    def enter_command(self, cmd: list[str]) -> list[str]:
        """``cmd`` started by a shell that first moves itself into the group (every process
        of the sandbox is then in it from its first instruction)."""
        script = ('n=$1; shift; while [ "$n" -gt 0 ]; do echo $$ > "$1" || exit 125; '
                  'shift; n=$((n-1)); done; exec "$@"')
        files = self.procs_files()
        return ["/bin/sh", "-c", script, "sh", str(len(files)), *files, *cmd]

    def cpu_seconds(self) -> float:
        """CPU time used by all the group's processes so far (dead ones included)."""
        for controller, folder in self.folders:
            try:
                if controller == "unified":
                    for line in (folder / "cpu.stat").read_text().splitlines():
                        if line.startswith("usage_usec "):
                            return int(line.split()[1]) / 1e6
                elif controller == "cpuacct":
                    return int((folder / "cpuacct.usage").read_text()) / 1e9
            except (OSError, ValueError):
                return 0.0
        return 0.0

    def _pids(self) -> set[int]:
        pids = set()
        for _, folder in self.folders:
            try:
                pids |= {int(p) for p in (folder / "cgroup.procs").read_text().split()}
            except (OSError, ValueError):
                pass
        return pids

    def kill(self, wait: float = 10.0) -> bool:
        """Kill every process of the group; whether it is empty after at most ``wait`` s."""
        deadline = time.monotonic() + wait
        while True:
            for controller, folder in self.folders:
                if controller == "unified" and (folder / "cgroup.kill").exists():
                    try:
                        _write(folder / "cgroup.kill", "1")
                    except OSError:
                        pass
            pids = self._pids()
            if not pids:
                return True
            for pid in pids:
                try:
                    os.kill(pid, signal.SIGKILL)
                except OSError:
                    pass
            if time.monotonic() > deadline:
                return False
            time.sleep(0.05)

    def remove(self) -> None:
        """Kill what is left and remove the group's folders."""
        self.kill()
        for _, folder in reversed(self.folders):
            try:
                folder.rmdir()
            except OSError:
                pass
        self.folders = []


def clean_stale(parent: Path) -> None:
    """Remove the run folders under ``parent`` left by grader runs that are no longer alive
    (their processes killed first: a run that died by kill -9 leaves its groups behind)."""
    for run in parent.glob("course-kin-*-*"):
        head = run.name.split("-")
        if len(head) != 4 or not head[2].isdigit() or head[2] == str(os.getpid()):
            continue
        if Path(f"/proc/{head[2]}").exists():
            continue
        for folder in sorted(run.iterdir()) if run.is_dir() else []:
            if folder.is_dir():
                stale = Group.__new__(Group)
                stale.folders, stale.version = [("unified", folder)], 0
                stale.remove()
        try:
            run.rmdir()
        except OSError:
            pass
