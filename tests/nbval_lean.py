"""A pytest plugin for the notebook run (``make notebooks``): nbformat without jsonschema's IRI
grammar, and kernels without ipykernel's debugger, as in the grader.

nbval imports nbformat when pytest loads it, before any conftest, and nbformat's jsonschema
imports ``rfc3987_syntax`` (when installed: JupyterLab brings it), which builds the RFC 3987
grammar's parsers at import: 1.8 s of CPU in each of the run's three processes (the controller
and two xdist workers). Given first with ``-p tests.nbval_lean`` (``python -m pytest`` from the
repository's root, so that ``tests`` is importable; xdist's workers receive the same ``-p`` and
the same ``sys.path``), it marks the module absent before nbval is imported. No notebook schema
uses the ``iri`` formats, so the validation is the same
(:func:`course_kin.classroom.grader.notebooks.nbformat` does the same for the grader).

With ``--nbval-current-env``, nbval starts each notebook's kernel as ipykernel's own kernelspec
says, ``python -m ipykernel_launcher``, which imports debugpy (0.15 s of CPU per kernel, 2 s for
the course) to offer a debugger nothing here asks for. :func:`pytest_configure` points that one
kernelspec (nbval's ``:nbval-parent-env``, in this process only) at the grader's launcher,
:mod:`course_kin.classroom.grader.graded_kernel`: the same interpreter and the same ipykernel,
set up with debugpy marked absent, the mark taken away before the first cell runs. The
``python3`` kernelspec that ``make lab`` and nbconvert use is not touched, and a notebook whose
output differs from the stored one still fails the run.
"""

import sys

sys.modules.setdefault("rfc3987_syntax", None)


def pytest_configure(config):
    """Start nbval's current-environment kernels without debugpy (when nbval is loaded)."""
    if not config.pluginmanager.hasplugin("nbval"):
        return
    from nbval import kernel

    from course_kin.classroom.grader import graded_kernel

    manager = getattr(kernel, "NbvalKernelspecManager", None)
    name = getattr(kernel, "CURRENT_ENV_KERNEL_NAME", None)
    if manager is None or name is None or getattr(manager.get_kernel_spec, "lean", False):
        return   # another nbval, whose internals moved: its kernels start as it says
    usual = manager.get_kernel_spec

    def get_kernel_spec(self, kernel_name):
        spec = usual(self, kernel_name)
        argv = spec.argv
        if kernel_name == name and \
                argv[:4] == [sys.executable, "-m", "ipykernel_launcher", "-f"]:
            spec.argv = graded_kernel.command(argv[4], argv[5:])
            spec.metadata = {**spec.metadata, "debugger": False}
        return spec

    get_kernel_spec.lean = True
    manager.get_kernel_spec = get_kernel_spec
