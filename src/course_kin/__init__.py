"""course_kin: the geometric model of an industrial robot and the errors that move its tool.

The helper package of the course built on the paper "Geometric model of FANUC LR Mate 100iB
considering the dimensional and generalized coordinates errors". Conventions, stated once:

- ``T_a_b`` (in formulas :math:`{}^{a}_{b}T`) is the situation matrix of frame {b} in frame {a};
  ``T_0_i = T_0_(i-1) @ T_(i-1)_i``.
- Rotations are active and right-handed.
- Units, one rule: a function's arguments and results are in radians and mm unless its name says
  otherwise (``_deg``: ``error_jacobians_deg``, ``ranking_deg``, ``orientation_error_deg``, ...).
  Degrees only at the human edges that say so (command line, widgets, reports, notebook tables,
  and ``as_dict()`` whose JSON keys name their unit), with :func:`course_kin.rotations.deg`
  converting (exactly, for sympy input).
- Output type follows input: sympy in, ``sympy.Matrix`` out; numbers in, float64 numpy out.
- Symbols are made in one place, :mod:`course_kin.symbols`, all ``real=True``.
- Errors: ``q_i -> q_i + dq_i``, ``l_i -> l_i + dl_i``; the paper's difference
  ``dT = T_nominal - T_real`` is *nominal minus real*; error vectors are *real minus nominal*.

Modules: rotations, transforms, symbols, chain (a scheme as data), dh (Denavit-Hartenberg tables),
robot_files (robot description files, TOML) and robots (the shipped ones), perturbation, codegen
(generated numeric code, cached), numeric, measures, comparison, reports, printing, sensitivity,
tolerance (Monte Carlo), linear_tolerance (first-order prediction), measurements (campaigns, CSV),
calibration (identification, identifiability, pose selection), compensation, paper_listing (the
paper's printed symbolic text), plotting, widgets, checks and exercises (the answer key), grading,
cli and cli_parsing (the ``course-kin`` command).
Importing the package does no work; import the module you need.
"""

__version__ = "0.1.0"
