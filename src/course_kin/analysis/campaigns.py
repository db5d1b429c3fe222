"""Measurements of a robot: joint readings, measured tool positions and (optionally) orientations.

One campaign is a :class:`Measurements`: ``q`` (N x n, radians inside), ``position`` (N x 3, mm)
and, optionally, ``rotation`` (N x 3 x 3). On disk it is a CSV file whose header names the
columns, in any order: ``q1..qn`` (degrees for a revolute joint, mm for a prismatic one,
:attr:`course_kin.model.chain.KinematicScheme.joint_units`), ``x, y, z`` (mm) and optionally all
nine
``r11 r12 r13 r21 ... r33`` (the rotation matrix, row-major). The joint column names are those of
the scheme's joint symbols.

Every malformed file is refused with one :class:`MeasurementFileError` (a ``ValueError``) whose
message names the file and the line or column at fault.

>>> import numpy as np, tempfile, pathlib
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> m = Measurements(np.deg2rad([[45.0, 12.0, 22.5, -15.0, 90.0]]),
...                  [[-347.4894, 347.4894, 794.2528]])
>>> path = pathlib.Path(tempfile.mkdtemp()) / "m.csv"
>>> write_measurements(path, SCHEME, m)
>>> path.read_text().splitlines()[0]
'q1,q2,q3,q4,q5,x,y,z'
>>> back = read_measurements(path, SCHEME, min_poses=1)
>>> bool(np.allclose(back.q, m.q, rtol=0, atol=1e-15)), back.rotation is None
(True, True)
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from course_kin.model.scheme import check_scheme, joints_from_edge, joints_to_edge

#: The position columns, mm.
POSITION_COLUMNS = ("x", "y", "z")
#: The rotation columns, row-major.
ROTATION_COLUMNS = tuple(f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3))
#: How far R^T R may be from I, and det R from 1, for a measured rotation (largest entry).
ROTATION_TOLERANCE = 1e-6


class MeasurementFileError(ValueError):
    """A measurement file (or array) that cannot be a campaign; the message is one line."""


@dataclass(frozen=True)
class Measurements:
    """Joint readings ``q`` (N x n, radians), measured ``position`` (N x 3, mm) and optionally
    measured ``rotation`` (N x 3 x 3, proper rotations)."""

    q: np.ndarray
    position: np.ndarray
    rotation: np.ndarray | None = None

    def __post_init__(self):
        q = np.array(self.q, dtype=float, ndmin=2)
        p = np.array(self.position, dtype=float, ndmin=2)
        if q.ndim != 2 or p.shape != (q.shape[0], 3):
            raise MeasurementFileError(
                f"measurements: expected q (N, n) and position (N, 3), got {q.shape} and {p.shape}")
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(p))):
            raise MeasurementFileError("measurements: expected finite numbers, got NaN or inf")
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "position", p)
        if self.rotation is not None:
            R = np.array(self.rotation, dtype=float)
            if R.shape != (q.shape[0], 3, 3):
                raise MeasurementFileError(
                    f"measurements: expected rotation ({q.shape[0]}, 3, 3), got {R.shape}")
            for i, Ri in enumerate(R):
                problem = rotation_problem(Ri)
                if problem:
                    raise MeasurementFileError(f"measurements: pose {i + 1}: {problem}")
            object.__setattr__(self, "rotation", R)

    def __len__(self) -> int:
        return self.q.shape[0]

    def subset(self, index) -> Measurements:
        """The poses ``index`` (an index array or a slice) as a new campaign."""
        R = None if self.rotation is None else self.rotation[index]
        return Measurements(self.q[index], self.position[index], R)


def rotation_problem(R) -> str:
    """Why ``R`` (3 x 3) is not a rotation, or ``''`` when it is one (within the tolerance).

    >>> rotation_problem(np.eye(3))
    ''
    >>> rotation_problem(np.diag([1.0, 1.0, -1.0]))
    'not a rotation: det(R) = -1 (expected 1)'
    """
    R = np.asarray(R, dtype=float)
    if not np.all(np.isfinite(R)):
        return "not a rotation: NaN or inf entries"
    det = float(np.linalg.det(R))
    if abs(det - 1.0) > ROTATION_TOLERANCE:
        return f"not a rotation: det(R) = {det:.6g} (expected 1)"
    off = float(np.max(np.abs(R.T @ R - np.eye(3))))
    if off > ROTATION_TOLERANCE:
        return (f"not a rotation: R^T R differs from I by {off:.3g}"
                f" (tolerance {ROTATION_TOLERANCE:g})")
    return ""


def joint_columns(scheme) -> tuple[str, ...]:
    """The joint column names of the CSV: the scheme's joint symbols, ``('q1', ..., 'qn')``."""
    return scheme.joint_names


def write_measurements(path, scheme, measurements: Measurements) -> None:
    """Write a campaign as CSV: joints in degrees (revolute) or mm (prismatic), positions in mm,
    every number in full (repr): reading it back gives the same numbers (joints to the last bit
    of the degree conversion)."""
    check_scheme(scheme)
    m = measurements
    if m.q.shape[1] != scheme.n_joints:
        raise MeasurementFileError(
            f"measurements: expected {scheme.n_joints} joints, got {m.q.shape[1]}")
    header = list(joint_columns(scheme)) + list(POSITION_COLUMNS)
    if m.rotation is not None:
        header += list(ROTATION_COLUMNS)
    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(header)
        for i in range(len(m)):
            row = list(joints_to_edge(scheme, m.q[i])) + list(m.position[i])
            if m.rotation is not None:
                row += list(m.rotation[i].ravel())
            out.writerow([repr(float(v)) for v in row])


def _number(text: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise MeasurementFileError(f"{where}: expected a number, got {text.strip()!r}") from None
    if not math.isfinite(value):
        raise MeasurementFileError(f"{where}: expected a finite number, got {text.strip()!r}")
    return value


def read_measurements(path, scheme, min_poses: int = 1) -> Measurements:
    """Read a campaign from CSV (see the module's description of the columns).

    Raises :class:`MeasurementFileError` with one line naming the file and the line or column:
    a file that does not exist or is empty, a missing, unknown or repeated column, only some of
    the ``r`` columns, a row with too few or too many cells, text or NaN or inf in a cell, fewer
    than ``min_poses`` rows, a rotation that is not a rotation.
    """
    check_scheme(scheme)
    path = Path(path)
    name = str(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise MeasurementFileError(f"{name}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise MeasurementFileError(f"{name}: cannot read the file ({exc})") from None
    rows = [r for r in csv.reader(text.splitlines()) if any(c.strip() for c in r)]
    joints = joint_columns(scheme)
    needed = joints + POSITION_COLUMNS
    if not rows:
        raise MeasurementFileError(
            f"{name}: empty file, expected a header line {','.join(needed)}")
    header = [c.strip() for c in rows[0]]
    known = set(needed) | set(ROTATION_COLUMNS)
    for column in header:
        if column not in known:
            raise MeasurementFileError(
                f"{name}: unknown column {column!r}, expected {', '.join(needed)} "
                f"and optionally r11..r33")
        if header.count(column) > 1:
            raise MeasurementFileError(f"{name}: column {column!r} appears more than once")
    for column in needed:
        if column not in header:
            raise MeasurementFileError(f"{name}: missing column {column!r}")
    given_r = [c for c in ROTATION_COLUMNS if c in header]
    if given_r and len(given_r) != 9:
        missing = [c for c in ROTATION_COLUMNS if c not in header]
        raise MeasurementFileError(
            f"{name}: only some rotation columns, missing {', '.join(missing)} "
            f"(give all nine r11..r33 or none)")
    data = rows[1:]
    if len(data) < min_poses:
        raise MeasurementFileError(
            f"{name}: expected at least {min_poses} poses, got {len(data)}")
    # Line numbers as an editor shows them (blank lines skipped above are rare; count them).
    lines = [i + 1 for i, r in enumerate(csv.reader(text.splitlines()))
             if any(c.strip() for c in r)][1:]
    values = np.empty((len(data), len(header)))
    for k, (row, line) in enumerate(zip(data, lines, strict=True)):
        if len(row) != len(header):
            raise MeasurementFileError(
                f"{name}: line {line}: expected {len(header)} cells, got {len(row)}")
        for j, cell in enumerate(row):
            values[k, j] = _number(cell, f"{name}: line {line}, column {header[j]!r}")
    col = {c: values[:, header.index(c)] for c in header}
    q = joints_from_edge(scheme, np.column_stack([col[c] for c in joints]))
    p = np.column_stack([col[c] for c in POSITION_COLUMNS])
    R = None
    if given_r:
        R = np.stack([col[c] for c in ROTATION_COLUMNS], axis=-1).reshape(-1, 3, 3)
        for k, line in enumerate(lines):
            problem = rotation_problem(R[k])
            if problem:
                raise MeasurementFileError(f"{name}: line {line}: r11..r33 {problem}")
    return Measurements(q, p, R)
