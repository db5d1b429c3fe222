"""course_kin: the geometric model of an industrial robot and the errors that move its tool.

The helper package of the course built on the paper "Geometric model of FANUC LR Mate 100iB
considering the dimensional and generalized coordinates errors". Conventions, stated once:

- ``T_a_b`` (in formulas :math:`{}^{a}_{b}T`) is the situation matrix of frame {b} in frame {a};
  ``T_0_i = T_0_(i-1) @ T_(i-1)_i``.
- Rotations are active and right-handed.
- Units, one rule: a function's arguments and results are in radians and mm unless its name says
  otherwise (``_deg``: ``orientation_error_deg``, ...). Degrees only at the human edges that say
  so (command line, widgets, reports, notebook tables, and ``as_dict()`` whose JSON keys name
  their unit), with :func:`course_kin.model.rotations.deg` converting (exactly, for sympy input).
- Output type follows input: sympy in, ``sympy.Matrix`` out; numbers in, float64 numpy out.
- Symbols are made in one place, :mod:`course_kin.model.symbols`, all ``real=True``.
- Errors: ``q_i -> q_i + dq_i``, ``l_i -> l_i + dl_i``; the paper's difference
  ``dT = T_nominal - T_real`` is *nominal minus real*; error vectors are *real minus nominal*.

The layers, lowest first. A module imports only from its own layer and the layers before it in
this list (imports inside functions included), and no import cycle exists anywhere
(``tests/test_architecture.py`` holds both rules):

1. ``_validate``: checks of numbers and arrays at the public edge (imports nothing of the package).
2. ``model``: rotations, transforms, symbols, the kinematic scheme (``scheme``) and its links'
   constant steps (``steps``), the chain of situation matrices (``chain``), Denavit-Hartenberg
   tables (``dh``), robot files (``robot_files``, ``robot_places`` for base and tool,
   ``file_limits``), URDF (``urdf_xml``, ``urdf_parse``, ``urdf_scheme``, ``urdf_convert``) and
   the symbolic model with errors (``perturbation``).
3. ``robots``: the shipped robot files, and the FANUC with the paper's case as loaded data.
4. ``numeric``: generated code (``chain_code`` from the raw link product, parallel axes folded,
   ``codegen``, and its guarded disk cache ``code_cache``) for pose functions (``pose``) and the
   error Jacobians (``error_jacobians``), run on ``blocks`` that stay in cache with ``sincos``,
   and the measures of a pose error (``pose_error``).
5. ``analysis``: nominal against real (``comparison``), ``sensitivity``, ``tolerance`` (Monte
   Carlo) and ``linear_tolerance``, the ``calibration`` subpackage (measurement ``campaigns``,
   CSV read by ``csv_numbers``, identifiability ``rank``, campaign ``design``, the measurement
   ``model``, its ``solver``, the ``fit`` and its ``checks``), ``compensation``, whole programs
   (``program``) and the inverse geometric model (``inverse``: ``inverse_closed``, the FANUC's
   closed form, and ``inverse_numeric``, damped least squares for any robot).
6. ``teaching``: the paper's ``notation`` (printing), the ``paper_listing``, ``tables`` (reports
   and JSON records), ``plotting`` (and a calibration report's ``calibration_plots``),
   ``scheme_drawing`` (a robot file's kinematic scheme, drawn),
   ``widgets`` (the explorer) and ``explorer_settings``.
7. ``classroom``, three subpackages: ``kernel``, what runs in a student's kernel (the notebooks'
   ``check``, answer comparison in ``answers``, ``symbolic_answers``, ``function_answers``, each
   slow step under a CPU-time cap: ``cpu_cap``, the verdict line ``verdict``, size ``bounds``,
   and ``answer_data``, answers as data); ``key``, the answer key (its registry, the student's
   numbers in ``students``, one module per topic); ``grader``: ``judging`` (a killable process
   reads and judges what a submission made), ``verdicts``, ``notebooks``, ``sandbox`` and
   ``sandbox_runner``, ``intake``, ``grading``, ``batch``, ``csv_files``, ``gradebook``,
   ``feedback``, ``roster``. The kernel's code imports no grader, the key imports no grader,
   and the sandbox shows no key (its subpackage is replaced by a stand-in).
8. ``cli``: the ``course-kin`` command, one module per command family.

The names a student types first are here at the top, imported lazily (PEP 562): importing
``course_kin`` does no work, ``from course_kin import rotx`` imports only what ``rotx`` needs.

>>> from course_kin import rotz, situation
>>> situation(rotz(0.0), [1.0, 2.0, 3.0])[:3, 3].tolist()
[1.0, 2.0, 3.0]
"""

__version__ = "0.1.0"

#: name -> the module that holds it (imported on first use, never at import time).
_EXPORTS = {
    "rotx": "course_kin.model.rotations", "roty": "course_kin.model.rotations",
    "rotz": "course_kin.model.rotations", "rot": "course_kin.model.rotations",
    "deg": "course_kin.model.rotations",
    "situation": "course_kin.model.transforms", "inverse": "course_kin.model.transforms",
    "split": "course_kin.model.transforms", "transform_point": "course_kin.model.transforms",
    "KinematicScheme": "course_kin.model.scheme", "Link": "course_kin.model.scheme",
    "link_matrices": "course_kin.model.chain", "compose": "course_kin.model.chain",
    "chain_numeric": "course_kin.model.chain",
    "derive": "course_kin.model.perturbation",
    "load_robot": "course_kin.model.robot_files", "read_robot": "course_kin.model.robot_files",
    "robot_file": "course_kin.model.robot_files",
    "pose_function": "course_kin.numeric.pose", "substitute": "course_kin.numeric.pose",
    "position_error": "course_kin.numeric.pose_error",
    "orientation_error": "course_kin.numeric.pose_error",
    "compare": "course_kin.analysis.comparison", "paper_case": "course_kin.analysis.comparison",
    "latex": "course_kin.teaching.notation", "paper_str": "course_kin.teaching.notation",
    "format_matrix": "course_kin.teaching.notation",
    "draw_robot": "course_kin.teaching.plotting", "draw_frame": "course_kin.teaching.plotting",
    "new_axes_3d": "course_kin.teaching.plotting", "set_equal_3d": "course_kin.teaching.plotting",
    "explore": "course_kin.teaching.widgets",
    "check_answer": "course_kin.classroom.kernel.check",
}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str):
    """The student's first names, imported from their module on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'course_kin' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(__all__)
