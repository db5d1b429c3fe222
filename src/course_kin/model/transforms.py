"""Situation matrices: 4x4 homogeneous transforms ``[[R, p], [0, 0, 0, 1]]``.

``T_a_b`` (written :math:`{}^{a}_{b}T`) is the pose of frame {b} expressed in frame {a}: its
rotation block ``R`` holds the axes of {b} as columns in {a}, its position column ``p`` the origin
of {b} in {a}. Then ``T_0_2 = T_0_1 @ T_1_2`` and a point known in {b} is found in {a} by
``T_a_b @ [x, y, z, 1]``.

As everywhere in the package, sympy input gives a ``sympy.Matrix``, numbers a float64 array.

>>> import numpy as np
>>> from course_kin.model.rotations import rotz
>>> T = situation(rotz(np.pi / 2), [1.0, 0.0, 0.0])
>>> transform_point(T, [1.0, 0.0, 0.0]).round(12).tolist()
[1.0, 1.0, 0.0]
>>> np.allclose(inverse(T) @ T, np.eye(4))
True
"""

from __future__ import annotations

import numpy as np

from course_kin._validate import describe, is_symbolic, real_array


def _has_symbols(value) -> bool:
    if isinstance(value, list | tuple):
        return any(_has_symbols(v) for v in value)
    return is_symbolic(value)


def _sympy_matrix(value, name: str):
    import sympy as sp

    if isinstance(value, sp.MatrixBase):
        return value
    try:
        return sp.Matrix(value)
    except (TypeError, ValueError, sp.SympifyError):
        raise TypeError(f"{name}: expected a matrix of numbers or expressions, "
                        f"got {describe(value)}") from None


def _as_matrix(value, shape: tuple[int, int], name: str):
    """A sympy Matrix or a float64 array of ``shape``; a vector (shape (n, 1)) may be flat."""
    rows, cols = shape
    if _has_symbols(value):  # a sympy Matrix or anything holding sympy objects
        import sympy as sp

        m = sp.Matrix(value)
        if cols == 1 and m.shape in ((rows, 1), (1, rows)):
            return m.reshape(rows, 1)
        if m.shape != shape:
            got = f"{m.shape[0]}x{m.shape[1]}"
            raise ValueError(f"{name}: expected a {rows}x{cols} matrix, got {got}")
        return m
    arr = real_array(value, (), name)
    want = (rows,) if cols == 1 else shape
    if arr.shape != want:
        raise ValueError(f"{name}: expected shape {want}, got shape {arr.shape}")
    return arr


def situation(R, p):
    """Build the situation matrix from a 3x3 rotation ``R`` and a position ``p`` (3 entries).

    >>> import sympy as sp
    >>> from course_kin.model.rotations import rotx
    >>> l1, q = sp.symbols("l1 q", real=True)
    >>> situation(rotx(q), [0, l1, 0])
    Matrix([
    [1,      0,       0,  0],
    [0, cos(q), -sin(q), l1],
    [0, sin(q),  cos(q),  0],
    [0,      0,       0,  1]])
    >>> situation(rotx(q), [1, 0, 0])[:3, 3].T  # plain numbers beside symbols stay exact
    Matrix([[1, 0, 0]])
    >>> situation(np.eye(3), [1, 2])
    Traceback (most recent call last):
    ...
    ValueError: p: expected shape (3,), got shape (2,)
    """
    if _has_symbols(R) or _has_symbols(p):
        # one symbolic part makes the whole matrix symbolic; keep plain integers exact
        R, p = _sympy_matrix(R, "R"), _sympy_matrix(p, "p")
    R = _as_matrix(R, (3, 3), "R")
    p = _as_matrix(p, (3, 1), "p")
    if is_symbolic(R, p):
        import sympy as sp

        R, p = sp.Matrix(R), sp.Matrix(p).reshape(3, 1)
        return sp.Matrix.vstack(sp.Matrix.hstack(R, p), sp.Matrix([[0, 0, 0, 1]]))
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.ravel(p)
    return T


def split(T):
    """Split a situation matrix into its rotation ``R`` (3x3) and position ``p``.

    For sympy, ``p`` is a 3x1 Matrix; for numbers, an array of shape (3,).

    >>> R, p = split(situation(np.eye(3), [1, 2, 3]))
    >>> p.tolist()
    [1.0, 2.0, 3.0]
    """
    T = _as_matrix(T, (4, 4), "T")
    if is_symbolic(T):
        return T[:3, :3], T[:3, 3]
    return T[:3, :3].copy(), T[:3, 3].copy()


def inverse(T):
    """Inverse of a situation matrix, ``[[R^T, -R^T p], [0, 1]]`` (no general matrix inverse).

    >>> import sympy as sp
    >>> from course_kin.model.rotations import rotz
    >>> q, a = sp.symbols("q a", real=True)
    >>> T = situation(rotz(q), [a, 0, 0])
    >>> sp.simplify(inverse(T) * T) == sp.eye(4)
    True
    """
    R, p = split(T)
    if is_symbolic(R):
        return situation(R.T, -R.T * p)
    return situation(R.T, -R.T @ p)


def transform_point(T, point):
    """Coordinates in frame {a} of a point given in frame {b}, for ``T = T_a_b``.

    >>> transform_point(situation(np.eye(3), [1, 0, 0]), [0, 0, 1]).tolist()
    [1.0, 0.0, 1.0]
    """
    R, p = split(T)
    if is_symbolic(R):
        import sympy as sp

        return R * sp.Matrix(point).reshape(3, 1) + p
    x = real_array(point, (3,), "point")
    return x @ R.T + p


def _check_symbolic_rotation(R) -> None:
    import sympy as sp

    free = sorted(R.free_symbols, key=lambda s: s.name)
    if not free:
        if sp.simplify(R.T * R - sp.eye(3)) != sp.zeros(3):
            raise ValueError("T: the rotation block is not orthonormal (R^T R != I)")
        det = sp.simplify(R.det())
        if det != 1:
            raise ValueError(f"T: the rotation block has determinant {det}, expected 1")
        return
    rng = np.random.default_rng(20240917)
    for _ in range(3):
        point = {s: sp.Float(float(v), 30) for s, v in zip(free, rng.uniform(-3, 3, len(free)),
                                                            strict=True)}
        Rn = R.xreplace(point).evalf(30)
        if not all(e.is_number for e in Rn):
            raise ValueError("T: the rotation block does not evaluate to numbers")
        if max(abs(complex(e)) for e in Rn.T * Rn - sp.eye(3)) > 1e-20:
            raise ValueError("T: the rotation block is not orthonormal (R^T R != I)")
        det = complex(Rn.det(method="berkowitz"))
        if abs(det - 1) > 1e-20:
            shown = f"{det.real:.3g}" if abs(det.imag) < 1e-20 else f"{det:.3g}"
            raise ValueError(f"T: the rotation block has determinant {shown} (at a random point)"
                             ", expected 1")


def check_situation(T, tol: float = 1e-9):
    """Return ``T`` if it is a valid situation matrix, else raise ValueError saying why.

    Valid means: 4x4, bottom row ``[0, 0, 0, 1]``, ``R^T R = I`` and ``det R = 1`` (to ``tol`` for
    numbers). For sympy, a matrix of constants is checked exactly (``simplify``); a matrix with
    symbols is checked at three seeded random values of its symbols in 30-digit arithmetic, since
    ``simplify`` would take minutes on the FANUC's last frames, and an identity between such
    (analytic) entries that holds at random points holds everywhere, barring a chance of zero.

    >>> check_situation(np.diag([1.0, 1.0, -1.0, 1.0]))
    Traceback (most recent call last):
    ...
    ValueError: T: the rotation block has determinant -1, expected 1 (a reflection?)
    >>> bad = np.eye(4); bad[3, 0] = 0.5
    >>> check_situation(bad)
    Traceback (most recent call last):
    ...
    ValueError: T: expected bottom row [0, 0, 0, 1], got [0.5, 0.0, 0.0, 1.0]
    >>> import sympy as sp
    >>> from course_kin.model.rotations import rotx
    >>> q = sp.Symbol("q", real=True)
    >>> check_situation(situation(2 * rotx(q), [0, 0, 0]))
    Traceback (most recent call last):
    ...
    ValueError: T: the rotation block is not orthonormal (R^T R != I)
    """
    T = _as_matrix(T, (4, 4), "T")
    if is_symbolic(T):
        if list(T[3, :]) != [0, 0, 0, 1]:
            raise ValueError(f"T: expected bottom row [0, 0, 0, 1], got {list(T[3, :])}")
        _check_symbolic_rotation(T[:3, :3])
        return T
    if not np.allclose(T[3], [0, 0, 0, 1], atol=0, rtol=0):
        raise ValueError(f"T: expected bottom row [0, 0, 0, 1], got {T[3].tolist()}")
    R = T[:3, :3]
    err = float(np.max(np.abs(R.T @ R - np.eye(3))))
    if err > tol:
        raise ValueError(f"T: the rotation block is not orthonormal (max |R^T R - I| = {err:.3g})")
    det = float(np.linalg.det(R))
    if abs(det - 1.0) > tol:
        raise ValueError(
            f"T: the rotation block has determinant {det:.3g}, expected 1 (a reflection?)"
        )
    return T


