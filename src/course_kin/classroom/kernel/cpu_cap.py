"""Running one step of a check under a cap of CPU time: a symbolic comparison, a call of the
student's function, a verifier (used by :mod:`course_kin.classroom.kernel.answers` and the
checks built on it).

The CPU time of the step's own thread is what counts, so a loaded machine gives the same
verdicts, only later; a step that stops computing for :data:`IDLE_CAP` seconds of wall clock is
given up too.

>>> run_capped(lambda: sum(range(10)), 1.0)
45
"""

from __future__ import annotations

import contextlib
import threading
import time

#: Seconds of wall clock a step may spend without computing at all (a ``sleep``, an ``input()``)
#: before the check gives up on it the same way. Never reached by a step that computes.
IDLE_CAP = 10.0
#: Set by :func:`uncapped`: steps run directly, in the calling thread, with no cap.
_UNCAPPED = threading.local()


class CheckTimeout(TimeoutError):
    """A check that ran out of time before reaching a verdict: ``str()`` says how, in words.

    ``waited`` is True for a job that stopped computing (a ``sleep``, an ``input()``, a lock)
    rather than one that used up its CPU time.
    """

    def __init__(self, cap: float, waited: bool = False):
        self.cap, self.waited = cap, waited
        super().__init__(f"waited {IDLE_CAP:g} s without computing (a sleep, an input() or a "
                         "lock?)" if waited else
                         f"could not decide within {cap:g} s of CPU time")


def thread_cpu_clock(thread: threading.Thread):
    """A function giving the CPU seconds ``thread`` has used so far, or None where the platform
    has no per-thread CPU clock (then the process's CPU time stands in)."""
    try:
        clock = time.pthread_getcpuclockid(thread.ident)
        time.clock_gettime(clock)
    except (AttributeError, OSError):   # pragma: no cover - Windows, macOS
        start = time.process_time()
        return lambda: time.process_time() - start
    return lambda: time.clock_gettime(clock)


@contextlib.contextmanager
def uncapped():
    """Within the block, in this thread, :func:`run_capped` calls its job directly: for the
    grader's judge, a process of its own that the grader kills at a CPU limit, so that a step
    that runs away ends with the process instead of living on as a thread."""
    before = getattr(_UNCAPPED, "on", False)
    _UNCAPPED.on = True
    try:
        yield
    finally:
        _UNCAPPED.on = before


def run_capped(job, cap):
    """``job()`` in a daemon thread; its result, or :class:`CheckTimeout` once the thread has
    used ``cap`` seconds of CPU time.

    The CPU time of the job's own thread is what counts, read from its clock
    (``pthread_getcpuclockid``): on a loaded machine the job gets fewer seconds of CPU per second
    of wall clock and simply waits longer, with the same verdict; a job left running by an
    earlier check does not eat into this one's time. A job that stops computing for
    :data:`IDLE_CAP` seconds of wall clock (a ``sleep``, an ``input()``) is given up too. The
    thread cannot be killed: a job that runs out is left running, as a daemon, in the background
    (in a student's own kernel; the grader judges in a process it kills, :func:`uncapped`).
    """
    if getattr(_UNCAPPED, "on", False):
        return job()
    box: list = []

    def target():
        try:
            box.append((True, job()))
        except BaseException as exc:  # noqa: BLE001 - reported to the caller
            box.append((False, exc))

    worker = threading.Thread(target=target, daemon=True)
    worker.start()
    used = thread_cpu_clock(worker)
    last_used, last_progress, poll = 0.0, time.monotonic(), 0.002
    while True:
        worker.join(poll)
        if box or not worker.is_alive():
            break
        poll = min(2 * poll, 0.05)
        try:
            now_used = used()
        except OSError:   # pragma: no cover - the thread ended between the two calls
            continue
        if now_used > cap:
            raise CheckTimeout(cap)
        now = time.monotonic()
        if now_used - last_used > 1e-3:
            last_used, last_progress = now_used, now
        elif now - last_progress > IDLE_CAP:
            raise CheckTimeout(cap, waited=True)
    worker.join()
    ok, value = box[0]
    if not ok:
        raise value
    return value
