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


def _rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _T(R, p):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def fanuc_frames(q, l, dq=(0, 0, 0, 0, 0), dl=(0, 0, 0, 0, 0)):  # noqa: E741
    """[T10, T20, ..., T60] for joint values q (rad), lengths l (mm) and errors dq, dl."""
    q1, q2, q3, q4, q5 = np.add(q, dq)
    l0, l1, l2, l3, l4 = np.add(l, dl)
    links = [
        _T(_rz(q1), [0, 0, l0]),
        _T(_rx(q2), [0, l1, 0]),
        _T(_rx(q3), [0, 0, l2]),
        _T(_rx(q4), [0, l3, 0]),
        _T(_ry(q5), [0, 0, 0]),
        _T(np.eye(3), [0, l4, 0]),
    ]
    out = [links[0]]
    for T in links[1:]:
        out.append(out[-1] @ T)
    return out


def rotation_angle_deg(R_a, R_b):
    """The angle (degrees) of the rotation taking R_a to R_b.

    ``|R_b - R_a|_F = 2 sqrt(2) sin(angle / 2)``: accurate for small angles too, unlike the
    arccos of the trace.
    """
    chord = np.linalg.norm(R_b - R_a) / (2.0 * np.sqrt(2.0))
    return float(np.degrees(2.0 * np.arcsin(min(chord, 1.0))))


@pytest.fixture
def rotation_angle():
    """The independent rotation angle: a function (R_a, R_b) -> degrees."""
    return rotation_angle_deg


@pytest.fixture
def fanuc_reference():
    """The independent model: a function (q, l, dq, dl) -> list of the six T_0_i."""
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
