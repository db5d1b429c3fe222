"""Answers as data: what a graded kernel hands back, and how the grader rebuilds it.

The graded kernel never judges: it turns each answer into a JSON tree of plain values
(:func:`dump`), and the grader, in a process of its own, rebuilds the value (:func:`load`) and
compares it with the key. Only these kinds travel: None, bools, integers, floats, complex
numbers, strings, lists, tuples (a named tuple as its items), sets, ranges, a dict's keys, numpy
arrays and matrices (their entries), numpy scalars (as the Python number or string they hold)
and sympy expressions, matrices, ``FiniteSet`` and ``Tuple`` (their tree: a node's class name
and its arguments, leaves being symbols and numbers). The grader rebuilds a sympy node only from
a whitelist of sympy's own classes (:data:`SYMPY_NODES`), **without evaluating it** (as the
student's object was made: ``evaluate=False``), within the limits of
:mod:`course_kin.classroom.kernel.bounds`; nothing is ever evaluated as text, no class of the
student's survives the trip, so an answer object that lies about its type or its equality
arrives as what it really is made of.

Anything else arrives as ``{"t": "other", "kind": ...}``, which :func:`load` turns into an
:class:`Unreadable` (a "Not yet" naming its type); a tree past a limit gives a :class:`TooLarge`
(the grade "refused").

>>> import numpy as np, sympy as sp
>>> load(dump([1, 2.5, "x", None, True]))
[1, 2.5, 'x', None, True]
>>> load(dump(np.eye(2))).tolist()
[[1.0, 0.0], [0.0, 1.0]]
>>> q = sp.Symbol("q", real=True)
>>> load(dump(sp.cos(q) ** 2 + sp.pi / 2)) == sp.cos(q) ** 2 + sp.pi / 2
True
>>> load(dump({3, 1})), load(dump(range(2, 5))), load(dump({"a": 1}.keys()))
({1, 3}, range(2, 5), dict_keys(['a']))
>>> load({"t": "sympy", "v": ["Function", "os.system('ls')"]})
Unreadable('a sympy node that is not accepted: Function')
>>> load(dump(sp.Pow(3, 10**8, evaluate=False)))
TooLarge('a power with an exponent beyond 10000')
"""

from __future__ import annotations

import math

from course_kin.classroom.kernel.bounds import (
    MAX_BITS,
    MAX_DEPTH,
    MAX_DIGITS,
    MAX_EXPONENT,
    MAX_NODES,
)

#: The display type a graded kernel hands an answer back as (kept here, beside the data it
#: carries, so the sandbox's runner reads it without importing numpy with the checks).
MIME = "application/vnd.course-kin.answer+json"
#: Characters of a string answer.
MAX_TEXT = 100_000

#: The sympy classes an answer may be rebuilt from (by name; each looked up in ``sympy``).
SYMPY_NODES = frozenset({
    "Add", "Mul", "Pow", "sin", "cos", "tan", "cot", "sec", "csc", "asin", "acos", "atan",
    "acot", "atan2", "sinh", "cosh", "tanh", "exp", "log", "Abs", "sign", "re", "im",
    "Min", "Max", "floor", "ceiling", "conjugate", "FiniteSet", "Tuple",
})
#: Nodes built as they are (no ``evaluate`` keyword).
_AS_IS = frozenset({"Tuple"})
#: sympy's number singletons, by class name.
SYMPY_CONSTANTS = {"Pi": "pi", "Exp1": "E", "ImaginaryUnit": "I", "Infinity": "oo",
                   "NegativeInfinity": "-oo", "ComplexInfinity": "zoo", "NaN": "nan",
                   "Zero": "0", "One": "1", "NegativeOne": "-1", "Half": "1/2"}
_ASSUMPTIONS = ("real", "positive", "negative", "nonnegative", "integer", "nonzero")


class Unreadable:
    """An answer that could not travel as data; the checks see an object of this type."""

    def __init__(self, kind: str):
        self.kind = kind

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.kind!r})"


class TooLarge(Unreadable):
    """An answer past a limit (nodes, nesting, digits, an exponent, a string's length): the
    grader refuses it rather than spend time on it."""


class _Past(ValueError):
    """Raised inside a walk past a limit; the message names which."""


def _spend(budget: list, depth: int) -> None:
    budget[0] -= 1
    if budget[0] < 0 or depth > MAX_DEPTH:
        raise _Past("an answer far too large or nested too deeply")


def _checked_int(number: int) -> int:
    if abs(number).bit_length() > MAX_BITS:
        raise _Past(f"an integer of more than {MAX_DIGITS} digits")
    return number


# -- dump: in the graded kernel --------------------------------------------------------------

def dump(value) -> dict:
    """The JSON tree of ``value`` (see the module); never raises, whatever ``value`` is."""
    try:
        return _dump(value, 0, [MAX_NODES])
    except _Past as exc:
        return {"t": "too large", "kind": str(exc)}
    except Exception as exc:  # noqa: BLE001 - whatever the answer does, data comes out
        return {"t": "other", "kind": f"an answer that could not be read ({type(exc).__name__})"}


def _numpy_plain(value):
    """A numpy scalar of numpy's own classes as the Python value it holds, else None."""
    import numpy as np

    if type(value).__module__ != "numpy" or not isinstance(value, np.generic):
        return None
    if isinstance(value, np.bool_ | np.integer | np.floating | np.complexfloating | np.str_):
        return value.item() if not isinstance(value, np.str_) else str.__str__(value)
    return None


def _dump_items(name: str, items, depth: int, budget: list) -> dict:
    return {"t": name, "v": [_dump(x, depth + 1, budget) for x in items]}


def _dump_array(value, depth: int, budget: list) -> dict:
    import numpy as np

    if value.size > MAX_NODES:
        raise _Past("an array far too large")
    flat = np.asarray(value).reshape(-1).tolist()
    out = {"t": "array", "shape": list(value.shape), "v": [_dump(x, depth + 1, budget)
                                                         for x in flat]}
    if type(value) is np.matrix:
        out["matrix"] = True
    return out


def _dump(value, depth: int, budget: list) -> dict:
    """One node. ``type()`` and not ``isinstance``: a student's subclass must not choose what it
    looks like (its items are read with the base class's own methods)."""
    import numpy as np

    _spend(budget, depth)
    plain = _numpy_plain(value)
    value = value if plain is None else plain
    kind = type(value)
    if value is None:
        return {"t": "none"}
    if kind is bool:
        return {"t": "bool", "v": value}
    if kind is int:
        return {"t": "int", "v": str(_checked_int(value))}
    if kind is float:
        return {"t": "float", "v": value.hex()}
    if kind is complex:
        return {"t": "complex", "v": [value.real.hex(), value.imag.hex()]}
    if kind is str:
        if len(value) > MAX_TEXT:
            raise _Past("a string far too long")
        return {"t": "str", "v": str.__str__(value)}
    if kind in (list, tuple, set, frozenset, type({}.keys())):
        name = {list: "list", tuple: "tuple", set: "set", frozenset: "set"}.get(kind, "keys")
        items = list.__iter__(value) if kind is list else tuple.__iter__(value) \
            if kind is tuple else iter(value)
        return _dump_items(name, items, depth, budget)
    if isinstance(value, tuple) and isinstance(getattr(kind, "_fields", None), tuple):
        return _dump_items("tuple", tuple.__iter__(value), depth, budget)   # a named tuple
    if kind is range:
        return {"t": "range", "v": [str(_checked_int(n)) for n in
                                    (value.start, value.stop, value.step)]}
    if kind in (np.ndarray, np.matrix):
        return _dump_array(value, depth, budget)
    if kind.__module__.startswith("sympy."):
        return {"t": "sympy", "v": _sympy_tree(value, depth, budget)}
    return {"t": "other", "kind": f"a {kind.__name__}"}


def _sympy_leaf(node):
    """The tree of a sympy leaf (a constant, a symbol, a number), or None for other nodes."""
    import sympy

    kind, name = type(node), type(node).__name__
    if name in SYMPY_CONSTANTS:
        return [name]
    if kind in (sympy.Symbol, sympy.Dummy):
        facts = {k: v for k, v in node.assumptions0.items() if k in _ASSUMPTIONS
                 and isinstance(v, bool)}
        return ["Symbol", str(node.name), facts]
    if kind is sympy.Integer:
        return ["Integer", str(_checked_int(int(node)))]
    if kind is sympy.Rational:
        return ["Rational", str(_checked_int(node.p)), str(_checked_int(node.q))]
    if kind is sympy.Float:
        from mpmath.libmp import to_str
        digits = max(17, int(node._prec * 0.30103) + 2)
        return ["Float", to_str(node._mpf_, digits), int(node._prec)]
    return None


def _sympy_tree(node, depth: int, budget: list):
    import sympy

    _spend(budget, depth)
    if isinstance(node, sympy.MatrixBase):
        return ["Matrix", node.rows, node.cols,
                [_sympy_tree(x, depth + 1, budget) for x in node]]
    leaf = _sympy_leaf(node)
    if leaf is not None:
        return leaf
    name = type(node).__name__
    if name in SYMPY_NODES and type(node) is getattr(sympy, name, None):
        return [name, *[_sympy_tree(a, depth + 1, budget) for a in node.args]]
    return ["Other", name]


# -- load: in the grader's judge ---------------------------------------------------------------

def load(tree):
    """The value of a tree made by :func:`dump` (or by anything else: only data comes out).

    A malformed or refused tree gives an :class:`Unreadable`, one past a limit a
    :class:`TooLarge`; this never raises.
    """
    try:
        return _load(tree, 0, [MAX_NODES])
    except _Past as exc:
        return TooLarge(str(exc))
    except _Refused as exc:
        return Unreadable(str(exc))
    except Exception as exc:  # noqa: BLE001 - a forged tree is an unreadable answer
        return Unreadable(f"an answer that could not be rebuilt ({type(exc).__name__})")


class _Refused(ValueError):
    pass


def _text(v, limit: int) -> str:
    if not isinstance(v, str) or len(v) > limit:
        raise _Refused("a malformed answer")
    return v


def _load_int(v) -> int:
    return _checked_int(int(_text(v, MAX_DIGITS + 1)))


def _load_list(v, depth, budget, make):
    if not isinstance(v, list):
        raise _Refused("a malformed answer")
    return make([_load(x, depth + 1, budget) for x in v])


def _load_keys(items):
    _as_set(items)   # hashable, or refused
    return dict.fromkeys(items).keys()


_LOADERS = {
    "none": lambda v, tree, depth, budget: None,
    "bool": lambda v, tree, depth, budget: v if isinstance(v, bool) else _bad(),
    "int": lambda v, tree, depth, budget: _load_int(v),
    "float": lambda v, tree, depth, budget: float.fromhex(_text(v, 40)),
    "complex": lambda v, tree, depth, budget: complex(float.fromhex(_text(v[0], 40)),
                                                      float.fromhex(_text(v[1], 40))),
    "str": lambda v, tree, depth, budget: _text(v, MAX_TEXT),
    "list": lambda v, tree, depth, budget: _load_list(v, depth, budget, list),
    "tuple": lambda v, tree, depth, budget: _load_list(v, depth, budget, tuple),
    "set": lambda v, tree, depth, budget: _load_list(v, depth, budget, _as_set),
    "keys": lambda v, tree, depth, budget: _load_list(v, depth, budget, _load_keys),
    "range": lambda v, tree, depth, budget: range(*[_load_int(n) for n in v[:3]]),
    "array": lambda v, tree, depth, budget: _array(
        _load_list(v, depth, budget, list), tree.get("shape"), tree.get("matrix") is True),
    "sympy": lambda v, tree, depth, budget: _sympy(v, depth + 1, budget),
    "other": lambda v, tree, depth, budget: Unreadable(
        str(tree.get("kind", "an answer of another type"))[:200]),
    "too large": lambda v, tree, depth, budget: TooLarge(str(tree.get("kind", ""))[:200]),
}


def _bad():
    raise _Refused("a malformed answer")


def _load(tree, depth: int, budget: list):
    _spend(budget, depth)
    if not isinstance(tree, dict) or not isinstance(tree.get("t"), str):
        raise _Refused("not an answer")
    loader = _LOADERS.get(tree["t"])
    if loader is None:
        raise _Refused(f"an answer of an unknown kind: {tree['t'][:40]}")
    return loader(tree.get("v"), tree, depth, budget)


def _as_set(items):
    try:
        return set(items)
    except TypeError:   # unhashable items (lists in a set cannot be, but a forged tree can)
        raise _Refused("a set of unhashable items") from None


def _dtype_of(items):
    import numpy as np

    def all_of(types):
        return all(isinstance(x, types) and not isinstance(x, bool) for x in items)
    if all(isinstance(x, bool) for x in items):
        return bool
    if all_of(int) and all(abs(x) < 2**63 for x in items):
        return np.int64
    for types, dtype in ((int | float, float), (int | float | complex, complex)):
        if all_of(types):
            return dtype
    return object


def _array(items, shape, matrix: bool):
    import numpy as np

    if not isinstance(shape, list) or not all(isinstance(n, int) and n >= 0 for n in shape) \
            or math.prod(shape) != len(items) or (matrix and len(shape) != 2):
        raise _Refused("an array whose shape does not match its entries")
    dtype = _dtype_of(items)
    out = np.empty(len(items), dtype=dtype)
    if dtype is object:
        for i, x in enumerate(items):
            out[i] = x
    else:
        out[:] = items
    out = out.reshape(shape)
    return np.asmatrix(out) if matrix else out


def _sympy_symbol(args):
    import sympy

    name, facts = args
    facts = {k: v for k, v in facts.items() if k in _ASSUMPTIONS and isinstance(v, bool)}
    return sympy.Symbol(_text(name, 200), **facts)


def _sympy_float(args):
    import sympy

    text, precision = _text(args[0], 160), args[1]
    if not isinstance(precision, int) or not 1 <= precision <= 400:
        raise _Refused("a malformed number")
    float(text)   # a decimal number, or ValueError
    return sympy.Float(text, precision=precision)


def _sympy_matrix(args, depth, budget):
    import sympy

    rows, cols, entries = args
    if not (isinstance(rows, int) and isinstance(cols, int) and rows >= 0 and cols >= 0
            and isinstance(entries, list) and len(entries) == rows * cols):
        raise _Refused("a malformed Matrix")
    return sympy.Matrix(rows, cols, [_sympy(x, depth + 1, budget) for x in entries])


def _sympy_node(name, args, depth, budget):
    """A whitelisted node, rebuilt without evaluation; a power's numeric exponent bounded."""
    import sympy

    parts = [_sympy(a, depth + 1, budget) for a in args]
    if name == "Pow" and len(parts) == 2 and parts[1].is_Number \
            and abs(parts[1]) > MAX_EXPONENT:
        raise _Past(f"a power with an exponent beyond {MAX_EXPONENT}")
    if name in _AS_IS:
        return getattr(sympy, name)(*parts)
    return getattr(sympy, name)(*parts, evaluate=False)


_SYMPY_LEAVES = {
    "Symbol": (2, _sympy_symbol),
    "Integer": (1, lambda args: __import__("sympy").Integer(_load_int(args[0]))),
    "Rational": (2, lambda args: __import__("sympy").Rational(_load_int(args[0]),
                                                              _load_int(args[1]))),
    "Float": (2, _sympy_float),
}


def _sympy(tree, depth: int, budget: list):
    import sympy

    _spend(budget, depth)
    if not isinstance(tree, list) or not tree or not isinstance(tree[0], str):
        raise _Refused("not a sympy tree")
    name, args = tree[0], tree[1:]
    if name in SYMPY_CONSTANTS and not args:
        return sympy.S(SYMPY_CONSTANTS[name])
    if name in _SYMPY_LEAVES and len(args) == _SYMPY_LEAVES[name][0]:
        return _SYMPY_LEAVES[name][1](args)
    if name == "Matrix" and len(args) == 3:
        return _sympy_matrix(args, depth, budget)
    if name in SYMPY_NODES:
        return _sympy_node(name, args, depth, budget)
    if name == "Other" and len(args) == 1:
        raise _Refused(f"a sympy object that is not accepted: {str(args[0])[:40]}")
    raise _Refused(f"a sympy node that is not accepted: {name[:40]}")
