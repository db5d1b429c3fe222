"""The classroom: three subpackages, each one idea, each with its own rule of imports.

- :mod:`~course_kin.classroom.kernel`: what runs in a student's kernel, the notebooks'
  ``check_answer`` and the comparison of an answer with an expected value (numbers, exact
  values, sympy expressions, functions), and ``answer_data``, an answer as plain data. It imports
  no grader; only ``check`` (outside a graded kernel) reads the key.
- :mod:`~course_kin.classroom.key`: the answer key, one module per topic, its registry in its
  ``__init__``. It imports the kernel's comparisons, never the grader.
- :mod:`~course_kin.classroom.grader`: grading a class, in a sandbox that shows a stand-in in the
  key's place. It may import the key and the kernel.

``tests/test_architecture.py`` holds these rules.
"""
