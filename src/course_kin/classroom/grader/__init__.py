"""The grader: submissions copied with limits, run in a sandbox, judged by the key, gathered.

:mod:`.grading` grades one submission (:mod:`.intake`, :mod:`.sandbox`, :mod:`.sandbox_runner`,
:mod:`.verdicts`), :mod:`.batch` a class, :mod:`.gradebook` sums and merges, :mod:`.roster`
gives each student a seed. The sandbox shows a stand-in in place of :mod:`course_kin.classroom.key`.
"""
