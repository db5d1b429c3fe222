"""The error Jacobians as generated numpy code: the numeric side of
:mod:`course_kin.analysis.sensitivity`.

:func:`jacobian_source` writes ``fill(out, q..., l...)`` that puts ``J_p`` and ``J_w`` (the
derivatives of the tool's position and rotation with respect to the errors, which enter only as
``q + dq`` and ``l + dl``) into a (2, 3, k, ...) buffer, from the frames and twists of
:func:`course_kin.numeric.chain_code.jacobian_steps`. :func:`jacobian_filler` compiles it,
cached on disk like the pose (:mod:`course_kin.numeric.code_cache`), so that with a warm cache
no sympy is imported; :func:`trusted_error_jacobians` evaluates it on checked arrays.

Units: radians and mm (``J_p`` in mm/rad and mm/mm, ``J_w`` in rad/rad and rad/mm).

>>> import numpy as np
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> Jp, Jw = trusted_error_jacobians(SCHEME, np.zeros(5), np.array(SCHEME.nominal_lengths))
>>> Jp[:, 5].tolist(), Jw[:, 0].tolist()      # dl0 lifts the tool, dq1 turns it about z
([0.0, 0.0, 1.0], [0.0, 0.0, 1.0])
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from course_kin.numeric.blocks import fill_in_blocks


def jacobian_source(scheme) -> str:
    """The generated source writing J_p and J_w into a (2, 3, k, ...) buffer: the frames and the
    twists of :func:`course_kin.numeric.chain_code.jacobian_steps`, no simplification.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> jacobian_source(SCHEME).splitlines()[3]
    'def fill(out, v_q1, v_q2, v_q3, v_q4, v_q5, v_l0, v_l1, v_l2, v_l3, v_l4):'
    """
    import sympy

    from course_kin.numeric.chain_code import SYMBOLS, jacobian_steps
    from course_kin.numeric.codegen import fill_source

    names = sympy.numbered_symbols(SYMBOLS)
    blocks, entries = jacobian_steps(scheme, names)
    return fill_source(entries, (2, 3, scheme.n_errors), scheme.q + scheme.l, steps=blocks,
                       names=names)


@lru_cache(maxsize=16)
def jacobian_filler(scheme):
    """The compiled ``fill`` of :func:`jacobian_source`, cached on disk
    (:func:`course_kin.numeric.code_cache.load_or_build`) and in memory.

    >>> import numpy as np
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> out = np.empty((2, 3, 10))
    >>> jacobian_filler(SCHEME)(out, *np.zeros(5), *SCHEME.nominal_lengths)
    >>> out[1, :, 0].tolist()                     # dq1 turns the tool about z
    [0.0, 0.0, 1.0]
    """
    from course_kin.numeric.code_cache import code_key, load_or_build, scheme_key

    return load_or_build(code_key("error-jacobians", scheme_key(scheme)),
                         lambda: jacobian_source(scheme))


def trusted_error_jacobians(scheme, q: np.ndarray, l: np.ndarray):  # noqa: E741
    """``(J_p, J_w)``, each (3, k) or (N, 3, k), for callers that already checked ``scheme``,
    ``q`` and ``l`` (float64 arrays, ``l`` given, one batch dimension at most): no checks again
    (the checked edge is :func:`course_kin.analysis.sensitivity.error_jacobians`).

    >>> import numpy as np
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> Jp, Jw = trusted_error_jacobians(SCHEME, np.zeros((4, 5)), np.array(SCHEME.nominal_lengths))
    >>> Jp.shape, Jw.shape
    ((4, 3, 10), (4, 3, 10))
    """
    batch = np.broadcast_shapes(q.shape[:-1], l.shape[:-1])
    columns = [np.ascontiguousarray(c) if p.ndim > 1 else c
               for p in (q, l) for c in np.moveaxis(p, -1, 0)]
    k = scheme.n_errors
    out = np.empty((2, 3, k) + batch)
    fill_in_blocks(jacobian_filler(scheme), out, columns)
    out = np.moveaxis(out, (1, 2), (-2, -1))
    return out[0], out[1]
