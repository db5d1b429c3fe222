"""Shared test helpers: an independent numeric model of the FANUC LR Mate 100iB.

The reference below does not use the package: it types the paper's kinematic scheme (T10..T65)
directly with plain numpy, so agreeing with it is evidence, not a tautology.
"""

import sys

import numpy as np
import pytest
from hypothesis import settings

# As in the grader (course_kin.classroom.grader.notebooks.nbformat): nbformat without
# jsonschema's optional IRI grammar, 1.9 s of CPU in every process that imports nbformat.
sys.modules.setdefault("rfc3987_syntax", None)

# No test depends on the wall clock: hypothesis' per-example deadline is off everywhere (a loaded
# classroom server or CI runner is slow, not wrong).
settings.register_profile("course_kin", deadline=None)
settings.load_profile("course_kin")


def pytest_configure(config):
    """An xdist controller, before its workers start, rewrites the test modules' asserts once
    and caches them where each worker's pytest looks (:mod:`rewrite_once`)."""
    if hasattr(config, "workerinput") or config.getoption("assertmode") != "rewrite":
        return
    if config.getoption("numprocesses", None):
        from rewrite_once import rewrite_once

        rewrite_once(config)


def _turn(t, a, b):
    """Rotations by the angles ``t`` (any shape S) in the plane of axes ``a``, ``b`` (a -> b),
    shape S + (3, 3)."""
    c, s = np.cos(t), np.sin(t)
    R = np.zeros(np.shape(t) + (3, 3))
    R[..., 3 - a - b, 3 - a - b] = 1.0
    R[..., a, a], R[..., a, b], R[..., b, a], R[..., b, b] = c, -s, s, c
    return R


def _rx(t):
    return _turn(t, 1, 2)


def _ry(t):
    return _turn(t, 2, 0)


def _rz(t):
    return _turn(t, 0, 1)


def _T(R, p):
    """Situation matrices from rotations R (S + (3, 3)) and points p (S + (3,))."""
    T = np.zeros(R.shape[:-2] + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def fanuc_frames(q, l, dq=(0, 0, 0, 0, 0), dl=(0, 0, 0, 0, 0)):  # noqa: E741
    """[T10, T20, ..., T60] for joint values q (rad), lengths l (mm) and errors dq, dl: each
    (4, 4) for one pose, (N, 4, 4) for q of shape (N, 5) (the errors broadcast likewise)."""
    q = np.add(q, dq)
    L = np.broadcast_to(np.add(l, dl), q.shape)
    q1, q2, q3, q4, q5 = np.moveaxis(q, -1, 0)
    l0, l1, l2, l3, l4 = np.moveaxis(L, -1, 0)
    zero = np.zeros(q.shape[:-1])

    def at(x, y, z):
        return np.stack(np.broadcast_arrays(x, y, z), axis=-1)

    links = [
        _T(_rz(q1), at(zero, zero, l0)),
        _T(_rx(q2), at(zero, l1, zero)),
        _T(_rx(q3), at(zero, zero, l2)),
        _T(_rx(q4), at(zero, l3, zero)),
        _T(_ry(q5), at(zero, zero, zero)),
        _T(np.broadcast_to(np.eye(3), q.shape[:-1] + (3, 3)), at(zero, l4, zero)),
    ]
    out = [links[0]]
    for T in links[1:]:
        out.append(out[-1] @ T)
    return out


def rotation_angle_deg(R_a, R_b):
    """The angle (degrees) of the rotation taking R_a to R_b: a float, or one per pose for
    stacks of rotations (..., 3, 3).

    ``|R_b - R_a|_F = 2 sqrt(2) sin(angle / 2)``: accurate for small angles too, unlike the
    arccos of the trace.
    """
    chord = np.linalg.norm(np.subtract(R_b, R_a), axis=(-2, -1)) / (2.0 * np.sqrt(2.0))
    angle = np.degrees(2.0 * np.arcsin(np.minimum(chord, 1.0)))
    return float(angle) if np.ndim(angle) == 0 else angle


@pytest.fixture
def rotation_angle():
    """The independent rotation angle: a function (R_a, R_b) -> degrees (one per pose for
    stacks)."""
    return rotation_angle_deg


@pytest.fixture
def fanuc_reference():
    """The independent model: a function (q, l, dq, dl) -> list of the six T_0_i (batched
    for q of shape (N, 5))."""
    return fanuc_frames


@pytest.fixture(scope="session")
def agg():
    """matplotlib on its file backend (no display needed), imported by the tests that draw
    (``pytestmark = pytest.mark.usefixtures("agg")``) rather than at collection, where every
    xdist worker would pay its second of CPU. Session-scoped, so it comes before any module's
    fixtures."""
    import matplotlib

    matplotlib.use("Agg")
    return matplotlib


@pytest.fixture
def rng():
    """A seeded generator, fresh for every test."""
    return np.random.default_rng(12345)
