"""The grade equals the student's own check: every exercise's answer, in each form a student
may hand in (numpy scalars and matrices, named tuples, ranges, sympy sets and tuples, a dict's
keys...), right and wrong, judged by the check in the kernel and by the grader from its data.

The grader's path is the one the judge's process takes: the answer turned into data in the
kernel (``answer_data.dump``), rebuilt without evaluation and judged by the key's check
(``verdicts.judge``); the check's path is ``check_answer`` in the student's kernel.
"""

import contextlib
import io
from collections import namedtuple

import numpy as np
import pytest
import sympy as sp

from course_kin.classroom import key
from course_kin.classroom.grader import verdicts
from course_kin.classroom.kernel import answer_data
from course_kin.classroom.kernel.check import call_for_grading
from course_kin.classroom.kernel.verdict import status_of


def _named(values):
    fields = [f"f{i}" for i in range(len(values))]
    return namedtuple("Answer", fields)(*values)


def _number_forms(v: float) -> list:
    return [v, np.float64(v), np.float32(v), sp.Float(v, 30), np.array(v), [v], str(v),
            v + 1.0, np.float64(v + 1e-3), sp.Integer(round(v)), None, True]


def _array_forms(v: np.ndarray) -> list:
    return [v, v.tolist(), tuple(v.tolist()), np.matrix(v), v.astype(np.float32),
            sp.Matrix(v.tolist()), _named(v.tolist()), np.asmatrix(v.reshape(-1, 1)),
            v + 1.0, list(v[:-1]), v.tolist() + [0.0]]


def _int_forms(v: int) -> list:
    return [v, np.int64(v), np.int8(v), sp.Integer(v), float(v), np.float64(v), range(v, v + 1),
            np.str_(str(v)), str(v), v + 1, bool(v), sp.Float(v), [v]]


def _collection_forms(v) -> list:
    items = sorted(v, key=str) if isinstance(v, set) else list(v)
    forms = [v, items, tuple(items), frozenset(items), sp.FiniteSet(*items), sp.Tuple(*items),
             dict.fromkeys(items).keys(), np.array(items, dtype=object), items[::-1],
             items[:-1], items + items[:1], _named(items)]
    if all(isinstance(x, int) for x in items) and items == list(range(items[0],
                                                                       items[-1] + 1)):
        forms.append(range(items[0], items[-1] + 1))
    if all(isinstance(x, int) for x in items):
        forms += [np.array(items), [np.int64(x) for x in items], [float(x) for x in items]]
    if all(isinstance(x, str) for x in items):
        forms.append([np.str_(x) for x in items])
    return forms


def _symbolic_forms(v) -> list:
    if isinstance(v, sp.MatrixBase):
        return [v, sp.ImmutableMatrix(v), sp.Matrix(v), v.tolist(), v + sp.ones(*v.shape),
                v.T, np.array(v.tolist(), dtype=object)]
    return [v, sp.expand(v), sp.factor(v), v + 1, 2 * v, sp.Float(1.5), float(v.subs(
        {s: 0.3 for s in v.free_symbols})), str(v)]


def forms_of(value) -> list:
    if isinstance(value, sp.Basic | sp.MatrixBase):
        return _symbolic_forms(value)
    if isinstance(value, set | tuple) and not all(isinstance(x, float) for x in value):
        return _collection_forms(value)
    if isinstance(value, tuple):
        return _array_forms(np.array(value))
    if isinstance(value, np.ndarray):
        return _array_forms(value)
    if isinstance(value, bool | str):
        return [value, np.str_(value), value + " ", value.upper(), None]
    if isinstance(value, int):
        return _int_forms(value)
    return _number_forms(float(value))


def _check_status(exercise, answer) -> str:
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        key.run(exercise, answer, seed=None)
    return status_of(printed.getvalue()) or "not yet"


VALUED = sorted(k for k, e in key.EXERCISES.items() if e.kind not in ("function", "verify"))


@pytest.mark.parametrize("exercise", VALUED)
def test_the_grade_of_each_form_is_the_checks_verdict(exercise):
    forms = forms_of(key.expected(exercise, seed=None))
    seen = set()
    for answer in forms:
        want = _check_status(exercise, answer)
        got = verdicts.judge(exercise, answer_data.dump(answer), None)
        if answer is None:
            assert got == "not attempted"
            continue
        assert got == want, (exercise, type(answer).__name__, repr(answer)[:80], want, got)
        seen.add(want)
    assert "correct" in seen and "not yet" in seen, (exercise, seen)


def _replayed(exercise, function, trial_seed=3) -> str:
    """The grader's path for a function answer: called in the 'kernel' on the plan's inputs,
    its results judged."""
    plan = verdicts.plan([exercise], None, trial_seed)[exercise]
    calls = [call_for_grading(function, trial) for trial in plan["trials"]]
    return verdicts.judge(exercise, {"t": "calls", "v": calls}, None, trial_seed)


def _unit_null(J):
    return np.linalg.svd(np.asarray(J))[2][-1]


FUNCTIONS = {
    "01-rx-product": [lambda A, B: sp.simplify(A @ B), lambda A, B: A @ B,
                      lambda A, B: A + B, lambda A, B: 1 / 0, lambda A, B: "text"],
    "02-inverse": [lambda T: np.linalg.inv(T), lambda T: np.asmatrix(np.linalg.inv(T)),
                   lambda T: np.linalg.inv(T).tolist(), lambda T: T.T, lambda T: None],
    "10-null-direction": [_unit_null, lambda J: tuple(_unit_null(J)), lambda J: -_unit_null(J),
                          lambda J: 2 * _unit_null(J), lambda J: np.zeros(np.shape(J)[1])],
}


@pytest.mark.parametrize("exercise", sorted(FUNCTIONS))
def test_a_function_answer_gets_from_the_grader_what_the_check_gives(exercise):
    assert key.EXERCISES[exercise].kind == "function"
    seen = set()
    for function in FUNCTIONS[exercise]:
        want = _check_status(exercise, function)
        assert _replayed(exercise, function) == want, (exercise, want)
        seen.add(want)
    assert {"correct", "not yet"} <= seen


def test_what_the_judge_cannot_decide_is_undecided_never_correct(monkeypatch):
    """Equal at the random points, but sympy cannot simplify the difference in time: the check
    says Undecided, and so does the grade (it used to count as correct)."""
    from course_kin.classroom.kernel import answers, symbolic_answers

    q = sp.Symbol("q", real=True)
    tricky = sp.cos(q) ** 2 + sp.sin(q) ** 2 - 1 + q + sp.pi / 2     # = the key's q + pi/2

    def slow_simplify(expr, *a, **k):
        raise __import__("course_kin.classroom.kernel.cpu_cap", fromlist=["_"]).CheckTimeout(
            answers.TIME_CAP)
    monkeypatch.setattr(sp, "simplify", slow_simplify)
    assert _check_status("01-angle-z-xprime", tricky) == "undecided"
    assert verdicts.judge("01-angle-z-xprime", answer_data.dump(tricky), None) == "undecided"
    assert symbolic_answers is not None
