"""What runs in a student's kernel: the notebooks' check and the comparison of answers.

Imports nothing of :mod:`course_kin.classroom.grader`; only :mod:`.check` reads the key, and only
outside a graded kernel (inside one it hands the answer back as data, :mod:`.answer_data`).
"""
