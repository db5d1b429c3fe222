"""Inside the sandbox: run a submission's notebooks, hand back what each check cell gave.

``python -m course_kin.classroom.grader.sandbox_runner GRADING_DIR WORK FD`` copies
``GRADING_DIR/work`` (the submission, already copied with limits by the grader) into ``WORK``,
then runs each notebook of ``GRADING_DIR/notebooks`` (built by the grader: the student's cells
with the course's check cells put back) in a fresh kernel in ``WORK`` (started by
:mod:`.graded_kernel`), with a time limit per cell and per notebook, and writes one JSON line
per notebook on the descriptor ``FD`` (the grader's result pipe; its standard output goes to
``/dev/null``)::

    {"notebook": stem, "answers": {exercise: data}, "problems": {exercise: status},
     "timed_out": bool}

It judges nothing and never imports the key: whatever runs in the kernels can only change the
data handed back, which the grader compares with the key in its own process. The runner makes
itself undumpable before any kernel starts, so a kernel cannot write lines of its own into
that pipe (:func:`undumpable`).
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import threading
from pathlib import Path

from course_kin.classroom.grader.notebooks import exercise_of, nbformat
from course_kin.classroom.kernel.answer_data import MIME


def collect(nb) -> tuple[dict, dict]:
    """From an executed notebook: exercise -> the data its check cell handed back (the last
    display of type MIME of that cell), and exercise -> "error"/"timed out"/"not attempted" for
    the parts of the notebook where a cell failed (a check cell failing on a name that was never
    defined: "not attempted")."""
    answers, problems, pending = {}, {}, None
    cells = list(nb.cells)
    segment = [None] * len(cells)
    for i in range(len(cells) - 1, -1, -1):
        pending = exercise_of(cells[i]) or pending
        segment[i] = pending
    for cell, ex in zip(cells, segment, strict=True):
        own = exercise_of(cell)
        for out in cell.get("outputs", []):
            kind = out.get("output_type")
            data = out.get("data", {}).get(MIME) if kind == "display_data" else None
            if own and isinstance(data, dict) and data.get("exercise") == own:
                answers[own] = data.get("answer")
            if kind == "error" and ex is not None:
                name = out.get("ename")
                status = "timed out" if name == "KeyboardInterrupt" else "error"
                if own == ex and name == "NameError" and ex not in problems:
                    status = "not attempted"
                if problems.get(ex) != "timed out":
                    problems[ex] = status
    return answers, problems


def kernel_manager():
    """jupyter_client's kernel manager for the kernel ``python3``, started by
    :mod:`.graded_kernel` (the same interpreter and ipykernel, without its debugger). Its
    kernelspec is that command, not one searched in the Jupyter folders (the search imports
    IPython, 0.1 s of CPU), and its address is the loopback's own (the sandbox's only network;
    finding it otherwise lists the machine's interfaces)."""
    from jupyter_client import AsyncKernelManager
    from jupyter_client.kernelspec import KernelSpec

    from course_kin.classroom.grader.graded_kernel import command

    spec = KernelSpec(argv=command("{connection_file}", []), language="python",
                      display_name="Python 3 (ipykernel)")

    class GradedKernelManager(AsyncKernelManager):
        @property
        def kernel_spec(self):
            return spec

        def _ip_default(self):
            return "127.0.0.1"
    return GradedKernelManager


def run_notebook(nb, cwd: Path, timeout: float, limit: float, env: dict | None = None) -> bool:
    """Execute ``nb`` in place in a fresh kernel in ``cwd`` (its environment ``env``, this
    process's by default); returns whether it hit ``limit``."""
    env = dict(os.environ) if env is None else env
    nbformat()   # first: nbclient imports it
    from nbclient import NotebookClient

    client = NotebookClient(nb, timeout=timeout, allow_errors=True, interrupt_on_timeout=True,
                            kernel_name="python3", resources={"metadata": {"path": str(cwd)}},
                            iopub_timeout=5, kernel_manager_class=kernel_manager())

    def work():
        try:
            client.execute(env=env, cwd=str(cwd))
        except Exception:  # noqa: BLE001 - a dead or hung kernel: the rows say so
            pass

    worker = threading.Thread(target=work, daemon=True)
    worker.start()
    worker.join(limit)
    if not worker.is_alive():
        return False
    try:
        if client.km is not None:
            client.km.shutdown_kernel(now=True)
    except Exception:  # noqa: BLE001
        pass
    worker.join(10)
    return True


def _copy_into(src: Path, dst: Path) -> None:
    """Copy the entries of ``src`` into the existing folder ``dst`` (links as links)."""
    for entry in sorted(src.iterdir()):
        target = dst / entry.name
        if entry.is_symlink():
            os.symlink(os.readlink(entry), target)
        elif entry.is_dir():
            shutil.copytree(entry, target, symlinks=True)
        elif entry.is_file():
            shutil.copy(entry, target)


def undumpable() -> bool:
    """Make this process undumpable (``prctl(PR_SET_DUMPABLE, 0)``): its ``/proc`` files are
    then root's, so a kernel of the same user cannot open the result pipe through
    ``/proc/PID/fd``, read its memory or attach to it. Whether it worked."""
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(4, 0, 0, 0, 0) == 0   # PR_SET_DUMPABLE
    except (OSError, AttributeError):
        return False


def result_line(record: dict, cap: int) -> str:
    """``record`` as one JSON line, or ``{"notebook": stem, "too_large": true}`` if it would be
    longer than ``cap`` bytes (the grader would not read it).

    >>> result_line({"notebook": "00_x", "answers": {"e": "y" * 50}}, 40)
    '{"notebook": "00_x", "too_large": true}\\n'
    """
    line = json.dumps(record) + "\n"
    if len(line.encode()) > cap:
        line = json.dumps({"notebook": record["notebook"], "too_large": True}) + "\n"
    return line


#: What jsonschema imports to check string formats ("email", "uri", "duration"...; 0.05 s of
#: CPU): nbformat never asks for a format check, and the runner validates nothing.
FORMAT_CHECKERS = ("fqdn", "idna", "isoduration", "jsonpointer", "rfc3339_validator",
                   "rfc3986_validator", "rfc3987", "uri_template", "webcolors")


def read_built(path: Path):
    """A notebook the judge built (:func:`.notebooks.build`, written by nbformat, which
    validated it), read without validating it again: its JSON as nbformat's reader makes it,
    the lines of each source joined."""
    for name in FORMAT_CHECKERS:   # before nbformat imports jsonschema
        sys.modules.setdefault(name, None)
    return nbformat().v4.nbjson.reads(path.read_text(encoding="utf-8"))


def main(argv: list[str]) -> int:
    from course_kin.classroom.grader.supervise import LINE_CAP

    undumpable()   # first: before any kernel of the submission starts
    grading, work = Path(argv[0]), Path(argv[1])
    out = os.fdopen(int(argv[2]), "w", encoding="utf-8")   # the result pipe (sandbox.Channel)
    settings = json.loads((grading / "settings.json").read_text(encoding="utf-8"))
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    if (grading / "work").resolve() != work.resolve():
        _copy_into(grading / "work", work)
    kernel_env = dict(os.environ)   # the kernels get the sandbox's environment as it is
    # nbclient validates each output the kernel sends (nbformat.v4.output_from_msg): with
    # jsonschema, not fastjsonschema, whose first use compiles the whole schema (0.05 s of CPU,
    # more than a notebook's outputs take to check); the same schema, the same errors
    os.environ["NBFORMAT_VALIDATOR"] = "jsonschema"
    for stem in settings["notebooks"]:
        path = grading / "notebooks" / f"{stem}.ipynb"
        nb = read_built(path)
        timed_out = run_notebook(nb, work, settings["timeout"], settings["notebook_limit"],
                                 kernel_env)
        answers, problems = collect(nb)
        out.write(result_line({"notebook": stem, "answers": answers, "problems": problems,
                               "timed_out": timed_out}, LINE_CAP))
        out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
