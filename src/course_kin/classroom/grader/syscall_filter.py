"""The sandbox's system-call filter: a deny list compiled to BPF by libseccomp, which bubblewrap
installs (``--seccomp FD``) just before the sandbox's first command runs.

libseccomp is Debian's ``libseccomp2`` (the library systemd, Docker and bubblewrap's own users
rely on), reached through its Python binding: ``seccomp`` (libseccomp's own, Debian's
``python3-seccomp``, for the system Python) or ``pyseccomp`` (the same API over the same
library with ctypes, installable in a virtual environment). Nothing here assembles BPF by hand.

Every listed call fails with ``EPERM`` and the process goes on (nothing is killed: a kernel
that tries ``unshare`` gets an exception it may print). Two exceptions to a plain "deny":
``clone3`` fails with ``ENOSYS``, so that the C library falls back to ``clone``, whose flags a
filter can read, and ``clone`` itself is refused only with a new-namespace flag; ``personality``
is refused for every persona above ``UNAME26|PER_LINUX32`` (no "no randomisation", no
"read implies exec"), ``socket`` for the address families Docker's default profile refuses
(``AF_VSOCK`` crosses any network namespace), ``ioctl`` for ``TIOCSTI`` and ``TIOCLINUX``
(typing into a terminal). System calls of another ABI (32-bit ``int 0x80``, x32) fail with
``EPERM`` too: the filter only lets the native ABI through.

>>> "unshare" in DENIED["namespaces and mounts"] and "keyctl" in DENIED["kernel keys"]
True
>>> sorted(NEW_NAMESPACE_FLAGS)[:2]
['CLONE_NEWCGROUP', 'CLONE_NEWIPC']
"""

from __future__ import annotations

import errno
import os
import tempfile
from dataclasses import dataclass

#: What the filter refuses, by what it would reach. Compare Docker's default profile
#: (moby's ``profiles/seccomp/default.json``), an allow list that leaves all of these out for a
#: container without extra capabilities; this list also refuses ``ptrace`` and its relatives,
#: which that profile allows on recent kernels, and ``io_uring``, which it leaves out too.
DENIED: dict[str, tuple[str, ...]] = {
    "namespaces and mounts": (
        "unshare", "setns", "mount", "umount2", "pivot_root", "chroot", "fsopen", "fsconfig",
        "fsmount", "fspick", "move_mount", "open_tree", "mount_setattr"),
    "other processes and tracing": (
        "ptrace", "process_vm_readv", "process_vm_writev", "process_madvise", "kcmp",
        "pidfd_getfd", "perf_event_open", "bpf", "userfaultfd", "lookup_dcookie",
        "fanotify_init", "open_by_handle_at", "move_pages", "migrate_pages"),
    "kernel keys": ("keyctl", "add_key", "request_key"),
    "the kernel": (
        "kexec_load", "kexec_file_load", "init_module", "finit_module", "delete_module",
        "create_module", "reboot", "swapon", "swapoff", "acct", "syslog", "quotactl",
        "quotactl_fd", "iopl", "ioperm", "nfsservctl", "uselib", "_sysctl", "vhangup",
        "vm86", "vm86old", "io_uring_setup", "io_uring_enter", "io_uring_register"),
    "the clock and the machine's names": (
        "settimeofday", "clock_settime", "clock_adjtime", "adjtimex", "stime",
        "sethostname", "setdomainname"),
}
#: ``clone`` is refused when its flags (argument 0 on x86-64 and arm64) ask for any of these.
NEW_NAMESPACE_FLAGS = {"CLONE_NEWNS": 0x00020000, "CLONE_NEWCGROUP": 0x02000000,
                       "CLONE_NEWUTS": 0x04000000, "CLONE_NEWIPC": 0x08000000,
                       "CLONE_NEWUSER": 0x10000000, "CLONE_NEWPID": 0x20000000,
                       "CLONE_NEWNET": 0x40000000}
#: The highest persona allowed (``PER_LINUX32 | UNAME26``; 0 is Linux itself).
MAX_PERSONA = 0x0002_0008
#: Address families ``socket`` may not open (Docker's default profile refuses these too).
DENIED_FAMILIES = (12, 19, 20, 23, 25, 34, 37, 38, 40)
FIRST_UNKNOWN_FAMILY = 46
#: Terminal ioctls that push input into a terminal or read its screen.
DENIED_IOCTLS = {"TIOCSTI": 0x5412, "TIOCLINUX": 0x541C}


def binding():
    """libseccomp's Python binding: its own (``seccomp``) or ``pyseccomp``; ``ImportError``
    saying what to install if neither is there."""
    try:
        import seccomp
        return seccomp
    except ImportError:
        pass
    try:
        import pyseccomp
        return pyseccomp
    except (ImportError, OSError, TypeError) as exc:   # no libseccomp.so.2: ctypes fails
        raise ImportError(
            "no libseccomp binding: install pyseccomp (pip) and Debian's libseccomp2, or "
            f"python3-seccomp for the system Python ({type(exc).__name__})") from None


@dataclass(frozen=True)
class Program:
    """A compiled filter: ``bpf`` (the bytes bubblewrap reads), ``denied`` (the calls refused
    here), ``absent`` (listed calls this architecture does not have)."""

    bpf: bytes
    denied: tuple[str, ...]
    absent: tuple[str, ...]


def compile_filter() -> Program:
    """The deny list above, compiled for this machine's architecture."""
    sc = binding()
    eperm = sc.ERRNO(errno.EPERM)
    f = sc.SyscallFilter(sc.ALLOW)
    f.set_attr(sc.Attr.ACT_BADARCH, eperm)
    arch = sc.system_arch()
    denied, absent = [], []

    def known(name):
        ok = sc.resolve_syscall(arch, name) >= 0
        (denied if ok else absent).append(name)
        return ok

    for names in DENIED.values():
        for name in names:
            if known(name):
                f.add_rule(eperm, name)
    if known("clone3"):
        f.add_rule(sc.ERRNO(errno.ENOSYS), "clone3")
    if known("clone"):
        for flag in NEW_NAMESPACE_FLAGS.values():
            f.add_rule(eperm, "clone", sc.Arg(0, sc.MASKED_EQ, flag, flag))
    if known("personality"):
        f.add_rule(eperm, "personality", sc.Arg(0, sc.GT, MAX_PERSONA))
    if known("socket"):
        for family in DENIED_FAMILIES:
            f.add_rule(eperm, "socket", sc.Arg(0, sc.EQ, family))
        f.add_rule(eperm, "socket", sc.Arg(0, sc.GE, FIRST_UNKNOWN_FAMILY))
    if known("ioctl"):
        for request in DENIED_IOCTLS.values():
            f.add_rule(eperm, "ioctl", sc.Arg(1, sc.MASKED_EQ, 0xFFFFFFFF, request))
    with tempfile.TemporaryFile() as out:
        f.export_bpf(out)
        out.seek(0)
        bpf = out.read()
    return Program(bpf, tuple(denied), tuple(absent))


def program_fd(program: Program) -> int:
    """A file descriptor to read ``program.bpf`` from (an unlinked file, at offset 0), for
    ``bwrap --seccomp FD``; the caller closes it once the sandbox has started."""
    fd = os.memfd_create("course-kin-seccomp", os.MFD_CLOEXEC) if hasattr(os, "memfd_create") \
        else os.open(tempfile.gettempdir(), os.O_TMPFILE | os.O_RDWR, 0o600)
    os.write(fd, program.bpf)
    os.lseek(fd, 0, os.SEEK_SET)
    return fd
