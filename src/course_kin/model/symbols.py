"""The one place where the model's symbols are created (all ``real=True``).

Names follow the paper: generalized coordinates ``q1..qn``, lengths ``l0..l(m-1)``, and their
errors ``dq1..dqn`` and ``dl0..dl(m-1)``. sympy identifies symbols by name *and* assumptions, so
going through :func:`symbol` everywhere guarantees that ``q1`` here is ``q1`` there.

>>> symbol("q1").is_real
True
>>> joint_symbols(3)
(q1, q2, q3)
>>> error_symbols(length_symbols(2))
(dl0, dl1)
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # sympy is imported by the functions that make symbols, not on import
    import sympy as sp

_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


def symbol(name: str) -> sp.Symbol:
    """The real symbol called ``name``.

    >>> symbol("2x")
    Traceback (most recent call last):
    ...
    ValueError: symbol name: expected letters, digits or _, starting with a letter, got '2x'
    """
    if not isinstance(name, str) or not _NAME.match(name):
        raise ValueError(
            f"symbol name: expected letters, digits or _, starting with a letter, got {name!r}"
        )
    import sympy

    return sympy.Symbol(name, real=True)


def joint_symbols(n: int) -> tuple[sp.Symbol, ...]:
    """``q1 .. qn``, the generalized coordinates (radians).

    >>> joint_symbols(3)
    (q1, q2, q3)
    """
    return tuple(symbol(f"q{i}") for i in range(1, n + 1))


def length_symbols(m: int) -> tuple[sp.Symbol, ...]:
    """``l0 .. l(m-1)``, the constructive lengths (mm).

    >>> length_symbols(3)
    (l0, l1, l2)
    """
    return tuple(symbol(f"l{i}") for i in range(m))


def error_symbols(symbols) -> tuple[sp.Symbol, ...]:
    """The error symbol ``d<name>`` of each symbol: ``q1 -> dq1``, ``l0 -> dl0``.

    >>> error_symbols(joint_symbols(2) + length_symbols(1))
    (dq1, dq2, dl0)
    """
    return tuple(symbol(f"d{s.name}") for s in symbols)
