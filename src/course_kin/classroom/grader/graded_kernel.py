"""How a graded kernel starts: ipykernel as ``ipykernel_launcher`` starts it, without its debugger.

The sandbox's runner (:mod:`.sandbox_runner`) starts each kernel as ``python PATH/graded_kernel.py
-f CONNECTION_FILE ...`` (:func:`command`), this file run as a script, not ``-m``: the kernel's
working folder is the submission's copy, and a module of the same name there would otherwise be
imported in its place. As ``ipykernel_launcher`` does, the script's folder leaves ``sys.path``
first (IPython puts the working folder back for the notebook's own imports).

The one difference: ipykernel imports debugpy (0.15 s of CPU) to offer a debugger that nothing
asks of a graded kernel. While the kernel is set up, ``debugpy`` is marked absent (ipykernel then
starts without its debugger), and the mark is taken away before the first cell runs, so a
notebook that imports debugpy still can. Nothing else changes: the same interpreter, the same
ipykernel, the same options (``extra_arguments``).

>>> cmd = command("/tmp/kernel-1.json", ["--HistoryManager.hist_file=:memory:"])
>>> cmd[0] == sys.executable, cmd[1].endswith("graded_kernel.py"), cmd[2:]
(True, True, ['-f', '/tmp/kernel-1.json', '--HistoryManager.hist_file=:memory:'])
"""

from __future__ import annotations

import sys
from pathlib import Path


def command(connection_file: str, extra_arguments: list[str]) -> list[str]:
    """The command line of a graded kernel that connects with ``connection_file``."""
    return [sys.executable, str(Path(__file__).resolve()), "-f", connection_file,
            *extra_arguments]


def main() -> None:
    """Set up an IPython kernel without debugpy, then run it (its options: ``sys.argv``)."""
    absent = "debugpy" not in sys.modules
    if absent:
        sys.modules["debugpy"] = None   # ImportError for ipykernel: no debugger
    try:
        from ipykernel.kernelapp import IPKernelApp

        app = IPKernelApp.instance()
        app.initialize()
    finally:
        if absent and sys.modules.get("debugpy", 0) is None:
            del sys.modules["debugpy"]
    app.start()


if __name__ == "__main__":
    if sys.path and Path(sys.path[0]).resolve() == Path(__file__).resolve().parent:
        del sys.path[0]
    main()
