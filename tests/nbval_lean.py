"""A pytest plugin for the notebook run (``make notebooks``): nbformat without jsonschema's IRI
grammar, as in the grader (:func:`course_kin.classroom.grader.notebooks.nbformat`) and in
tests/conftest.py for the unit processes.

nbval imports nbformat when pytest loads it, before any conftest, and nbformat's jsonschema
imports ``rfc3987_syntax`` (when installed: JupyterLab brings it), which builds the RFC 3987
grammar's parsers at import: 1.8 s of CPU in each of the run's three processes (the controller
and two xdist workers). Given first with ``-p tests.nbval_lean`` (``python -m pytest`` from the
repository's root, so that ``tests`` is importable; xdist's workers receive the same ``-p`` and
the same ``sys.path``), it marks the module absent before nbval is imported. No notebook schema
uses the ``iri`` formats, so the validation is the same.
"""

import sys

sys.modules.setdefault("rfc3987_syntax", None)
