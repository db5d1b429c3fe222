"""The server judges are forked from: what they need imported once, each judge a fork of it.

A judge (:mod:`.judging`) used to be a fresh Python that imported nbformat, sympy, numpy and the
answer key again, about 1 s of CPU, two judges per submission. The server is started once per
grader process (:func:`request`, on the first judge) as
``python -m course_kin.classroom.grader.judging FD`` (:func:`serve` with the judge's code); it
imports all that and warms it (an empty notebook read, two of the course's answers judged: a
number, and a symbolic one, which imports sympy), freezes what it holds out of the garbage
collector's reach (a judge's collections then never walk, nor copy, the server's objects), then
serves.

A request is one end of a fresh socket pair, passed on the control socket ``FD`` (SCM_RIGHTS).
For each, the server forks a judge, which reads its job (one JSON line) from that socket and
writes its records there (:func:`course_kin.classroom.grader.judging.child`); the server adds
two lines of its own: ``{"pid": n}`` at once, and ``{"exit": code}`` once the judge has ended
(its status as :mod:`subprocess` gives it: minus the signal that ended it). Then it closes its
end, and the grader reads the end of the lines.

The server reads nothing of a submission. Each judge is in a session of its own (the grader
kills its group), holds no other judge's socket, and dies with the server, which dies with the
grader (the judges by ``PR_SET_PDEATHSIG``; the server when the control socket closes), so a
killed grader leaves no judge behind.
"""

from __future__ import annotations

import gc
import json
import os
import selectors
import signal
import socket
import subprocess
import sys
import threading

_lock = threading.Lock()
_server: tuple[subprocess.Popen, socket.socket] | None = None


def _die_with_parent() -> None:
    import ctypes

    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _start() -> tuple[subprocess.Popen, socket.socket]:
    ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
           "MPLBACKEND": "Agg", "PYTHONDONTWRITEBYTECODE": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "course_kin.classroom.grader.judging", str(theirs.fileno())],
        pass_fds=[theirs.fileno()], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL, env=env, start_new_session=True)
    theirs.close()
    return proc, ours


def request() -> socket.socket:
    """A socket connected to a new judge: write its job as one JSON line, then read its lines.
    Starts the server on first use (again if it died). Raises OSError if no judge can start."""
    global _server
    ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        with _lock:
            for attempt in range(2):
                if _server is None or _server[0].poll() is not None:
                    _server = _start()
                try:
                    socket.send_fds(_server[1], [b"judge"], [theirs.fileno()])
                    break
                except OSError:
                    _server[1].close()
                    _server[0].kill()
                    _server = None
                    if attempt:
                        raise
    except BaseException:
        ours.close()
        raise
    finally:
        theirs.close()
    return ours


# -- the server's side --------------------------------------------------------------------------

def _warm() -> None:
    """Import and exercise what judges use; what fails here is left for each judge to meet
    (and report as its items' status), never the server's end."""
    try:
        from course_kin.classroom import key
        from course_kin.classroom.grader import notebooks, verdicts
        from course_kin.classroom.kernel import answer_data

        nbformat = notebooks.nbformat()
        nbformat.reads(nbformat.writes(nbformat.v4.new_notebook()), as_version=4)
        verdicts.judge("00-frame-of-T03", answer_data.dump(0), None)
        # a symbolic answer too, the right one (compared to the end): rebuilding and comparing
        # it imports sympy and the parts it loads on first use (0.3 s of CPU), which every
        # judge of a notebook with a symbolic exercise would otherwise pay again
        verdicts.judge("00-deg", answer_data.dump(key.expected("00-deg")), None)
    except Exception:  # noqa: BLE001 - a warm-up only
        pass


def _fork(judge, reply: socket.socket, others: list) -> int:
    pid = os.fork()
    if pid:
        return pid
    code = 1
    try:
        _die_with_parent()
        for fd in others:
            os.close(fd)
        judge(reply)
        code = 0
    finally:
        os._exit(code)


def serve(control: socket.socket, judge) -> None:
    """Fork a judge for each request on ``control`` until the grader closes it: each runs
    ``judge(its socket)``."""
    selector = selectors.DefaultSelector()
    selector.register(control, selectors.EVENT_READ)
    while True:
        for key, _ in selector.select():
            if key.fileobj is control:
                try:
                    message, fds, _, _ = socket.recv_fds(control, 64, 4)
                except OSError:
                    return
                if not message:   # the grader is gone
                    return
                for fd in fds[1:]:
                    os.close(fd)
                if not fds:
                    continue
                reply = socket.socket(fileno=fds[0])
                others = [k.fileobj if isinstance(k.fileobj, int) else k.fileobj.fileno()
                          for k in selector.get_map().values()]
                others += [k.data.fileno() for k in selector.get_map().values() if k.data]
                pid = _fork(judge, reply, others)
                selector.register(os.pidfd_open(pid), selectors.EVENT_READ, reply)
                reply.sendall(json.dumps({"pid": pid}).encode() + b"\n")
            else:
                selector.unregister(key.fileobj)
                ended = os.waitid(os.P_PIDFD, key.fileobj, os.WEXITED)
                os.close(key.fileobj)
                _send_exit(key.data, ended)


def _send_exit(reply: socket.socket, ended) -> None:
    killed = ended.si_code in (os.CLD_KILLED, os.CLD_DUMPED)
    code = -ended.si_status if killed else ended.si_status
    try:
        reply.sendall(json.dumps({"exit": code}).encode() + b"\n")
    except OSError:
        pass
    reply.close()


def main(argv: list[str], judge) -> int:
    """The server's process: ``argv`` names the control socket's descriptor."""
    # Not PR_SET_PDEATHSIG here: it follows the grader's thread that started the server, which
    # ends long before the grader. The grader's end closes the control socket, which ends this.
    control = socket.socket(fileno=int(argv[0]))
    _warm()
    gc.freeze()   # what is imported stays out of the judges' collections (no copy, 0.05 s each)
    serve(control, judge)
    return 0
