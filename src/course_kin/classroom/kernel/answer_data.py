"""Answers as data: what a graded kernel hands back, and how the grader rebuilds it.

The graded kernel never judges: it turns each answer into a JSON tree of plain values
(:func:`dump`), and the grader, in its own process, rebuilds the value (:func:`load`) and compares
it with the key. Only these kinds travel: None, bools, integers, floats, complex numbers,
strings, lists, tuples, sets, numpy arrays (their entries) and sympy expressions and matrices
(their tree: a node's class name and its arguments, leaves being symbols and numbers). The
grader rebuilds a sympy node only from a whitelist of sympy's own classes (:data:`SYMPY_NODES`);
nothing is ever evaluated as text, no class of the student's survives the trip, so an answer
object that lies about its type or its equality arrives as what it really is made of.

Anything else arrives as ``{"t": "other", "kind": ...}``, which :func:`load` turns into an
:class:`Unreadable` (a "Not yet" naming its type).

>>> import numpy as np, sympy as sp
>>> load(dump([1, 2.5, "x", None, True]))
[1, 2.5, 'x', None, True]
>>> load(dump(np.eye(2))).tolist()
[[1.0, 0.0], [0.0, 1.0]]
>>> q = sp.Symbol("q", real=True)
>>> load(dump(sp.cos(q) ** 2 + sp.pi / 2)) == sp.cos(q) ** 2 + sp.pi / 2
True
>>> load(dump({3, 1}))
{1, 3}
>>> load({"t": "sympy", "v": ["Function", "os.system('ls')"]})
Unreadable('a sympy node that is not accepted: Function')
"""

from __future__ import annotations

import math

#: Limits of one answer: tree nodes in all, nesting, characters of a string, digits of an int.
MAX_NODES = 200_000
MAX_DEPTH = 64
MAX_TEXT = 100_000
MAX_DIGITS = 2_000

#: The sympy classes an answer may be rebuilt from (by name; each looked up in ``sympy``).
SYMPY_NODES = frozenset({
    "Add", "Mul", "Pow", "sin", "cos", "tan", "cot", "sec", "csc", "asin", "acos", "atan",
    "acot", "atan2", "sinh", "cosh", "tanh", "exp", "log", "Abs", "sign", "re", "im",
    "Min", "Max", "floor", "ceiling", "conjugate",
})
#: sympy's number singletons, by class name.
SYMPY_CONSTANTS = {"Pi": "pi", "Exp1": "E", "ImaginaryUnit": "I", "Infinity": "oo",
                   "NegativeInfinity": "-oo", "ComplexInfinity": "zoo", "NaN": "nan",
                   "Zero": "0", "One": "1", "NegativeOne": "-1", "Half": "1/2"}
_ASSUMPTIONS = ("real", "positive", "negative", "nonnegative", "integer", "nonzero")


class TooLarge(ValueError):
    """An answer beyond :data:`MAX_NODES`, :data:`MAX_DEPTH` or the size limits."""


class Unreadable:
    """An answer that could not travel as data; the checks see an object of this type."""

    def __init__(self, kind: str):
        self.kind = kind

    def __repr__(self) -> str:
        return f"Unreadable({self.kind!r})"


def dump(value) -> dict:
    """The JSON tree of ``value`` (see the module); never raises, whatever ``value`` is."""
    budget = [MAX_NODES]
    try:
        return _dump(value, 0, budget)
    except TooLarge as exc:
        return {"t": "other", "kind": str(exc)}
    except Exception as exc:  # noqa: BLE001 - whatever the answer does, data comes out
        return {"t": "other", "kind": f"an answer that could not be read ({type(exc).__name__})"}


def _other(value) -> dict:
    return {"t": "other", "kind": f"a {type(value).__name__}"}


def _dump(value, depth: int, budget: list) -> dict:
    budget[0] -= 1
    if budget[0] < 0 or depth > MAX_DEPTH:
        raise TooLarge("an answer far too large or nested too deeply")
    import numpy as np

    # type() and not isinstance: a student's subclass must not choose what it looks like
    kind = type(value)
    if value is None:
        return {"t": "none"}
    if kind in (bool, np.bool_):
        return {"t": "bool", "v": bool(value)}
    if kind is int or isinstance(value, np.integer) and kind.__module__ == "numpy":
        number = int(value)
        if abs(number).bit_length() > 3.33 * MAX_DIGITS:
            raise TooLarge("an enormous integer")
        return {"t": "int", "v": str(number)}
    if kind is float or isinstance(value, np.floating) and kind.__module__ == "numpy":
        return {"t": "float", "v": float(value).hex()}
    if kind is complex or isinstance(value, np.complexfloating) and kind.__module__ == "numpy":
        return {"t": "complex", "v": [complex(value).real.hex(), complex(value).imag.hex()]}
    if kind is str:
        if len(value) > MAX_TEXT:
            raise TooLarge("a string far too long")
        return {"t": "str", "v": str.__str__(value)}
    if kind in (list, tuple, set, frozenset):
        items = list(value) if kind in (list, tuple) else list(set.__iter__(set(value)))
        name = {list: "list", tuple: "tuple", set: "set", frozenset: "set"}[kind]
        return {"t": name, "v": [_dump(x, depth + 1, budget) for x in items]}
    if kind is np.ndarray:
        if value.size > MAX_NODES:
            raise TooLarge("an array far too large")
        flat = np.asarray(value).reshape(-1).tolist()
        return {"t": "array", "shape": list(value.shape),
                "v": [_dump(x, depth + 1, budget) for x in flat]}
    if kind.__module__.startswith("sympy."):
        return {"t": "sympy", "v": _sympy_tree(value, depth, budget)}
    return _other(value)


def _sympy_tree(node, depth: int, budget: list):
    budget[0] -= 1
    if budget[0] < 0 or depth > MAX_DEPTH:
        raise TooLarge("an expression far too large")
    import sympy

    kind = type(node)
    name = kind.__name__
    if isinstance(node, sympy.MatrixBase):
        return ["Matrix", node.rows, node.cols,
                [_sympy_tree(x, depth + 1, budget) for x in node]]
    if name in SYMPY_CONSTANTS:
        return [name]
    if isinstance(node, sympy.Symbol) and kind in (sympy.Symbol, sympy.Dummy):
        facts = {k: v for k, v in node.assumptions0.items() if k in _ASSUMPTIONS
                 and isinstance(v, bool)}
        return ["Symbol", str(node.name), facts]
    if kind is sympy.Integer or isinstance(node, sympy.Integer) and name in ("Integer",):
        if abs(int(node)).bit_length() > 3.33 * MAX_DIGITS:
            raise TooLarge("an enormous integer")
        return ["Integer", str(int(node))]
    if isinstance(node, sympy.Rational) and name == "Rational":
        if max(abs(node.p), node.q).bit_length() > 3.33 * MAX_DIGITS:
            raise TooLarge("an enormous fraction")
        return ["Rational", str(node.p), str(node.q)]
    if kind is sympy.Float:
        from mpmath.libmp import to_str
        digits = max(17, int(node._prec * 0.30103) + 2)
        return ["Float", to_str(node._mpf_, digits), int(node._prec)]
    if name in SYMPY_NODES and kind is getattr(sympy, name, None):
        return [name, *[_sympy_tree(a, depth + 1, budget) for a in node.args]]
    return ["Other", name]


def load(tree):
    """The value of a tree made by :func:`dump` (or by anything else: only data comes out).

    A malformed or refused tree gives an :class:`Unreadable`; this never raises.
    """
    budget = [MAX_NODES]
    try:
        return _load(tree, 0, budget)
    except _Refused as exc:
        return Unreadable(str(exc))
    except Exception as exc:  # noqa: BLE001 - a forged tree is an unreadable answer
        return Unreadable(f"an answer that could not be rebuilt ({type(exc).__name__})")


class _Refused(ValueError):
    pass


def _load(tree, depth: int, budget: list):
    budget[0] -= 1
    if budget[0] < 0 or depth > MAX_DEPTH:
        raise _Refused("an answer far too large or nested too deeply")
    if not isinstance(tree, dict) or not isinstance(tree.get("t"), str):
        raise _Refused("not an answer")
    t, v = tree["t"], tree.get("v")
    if t == "none":
        return None
    if t == "bool" and isinstance(v, bool):
        return v
    if t == "int" and isinstance(v, str) and len(v) <= MAX_DIGITS + 1:
        return int(v)
    if t == "float" and isinstance(v, str) and len(v) < 40:
        return float.fromhex(v)
    if t == "complex" and isinstance(v, list) and len(v) == 2:
        return complex(float.fromhex(v[0]), float.fromhex(v[1]))
    if t == "str" and isinstance(v, str) and len(v) <= MAX_TEXT:
        return v
    if t in ("list", "tuple", "set") and isinstance(v, list):
        items = [_load(x, depth + 1, budget) for x in v]
        return {"list": list, "tuple": tuple, "set": _as_set}[t](items)
    if t == "array" and isinstance(v, list) and isinstance(tree.get("shape"), list):
        return _array([_load(x, depth + 1, budget) for x in v], tree["shape"])
    if t == "sympy":
        return _sympy(v, depth + 1, budget)
    if t == "other":
        return Unreadable(str(tree.get("kind", "an answer of another type"))[:200])
    raise _Refused(f"an answer of an unknown kind: {t[:40]}")


def _as_set(items):
    try:
        return set(items)
    except TypeError:   # unhashable items (lists in a set cannot be, but a forged tree can)
        raise _Refused("a set of unhashable items") from None


def _array(items, shape):
    import numpy as np

    if not all(isinstance(n, int) and n >= 0 for n in shape) or math.prod(shape) != len(items):
        raise _Refused("an array whose shape does not match its entries")
    if all(isinstance(x, bool) for x in items):
        dtype = bool
    elif all(isinstance(x, int) and not isinstance(x, bool) and abs(x) < 2**63 for x in items):
        dtype = np.int64
    elif all(isinstance(x, int | float) and not isinstance(x, bool) for x in items):
        dtype = float
    elif all(isinstance(x, int | float | complex) and not isinstance(x, bool) for x in items):
        dtype = complex
    else:
        dtype = object
    out = np.empty(len(items), dtype=dtype)
    out[:] = items if dtype is not object else [None] * len(items)
    if dtype is object:
        for i, x in enumerate(items):
            out[i] = x
    return out.reshape(shape)


def _sympy(tree, depth: int, budget: list):
    budget[0] -= 1
    if budget[0] < 0 or depth > MAX_DEPTH:
        raise _Refused("an expression far too large")
    import sympy

    if not isinstance(tree, list) or not tree or not isinstance(tree[0], str):
        raise _Refused("not a sympy tree")
    name, args = tree[0], tree[1:]
    if name in SYMPY_CONSTANTS and not args:
        return sympy.S(SYMPY_CONSTANTS[name])
    if name == "Symbol" and len(args) == 2 and isinstance(args[0], str) \
            and isinstance(args[1], dict) and len(args[0]) <= 200:
        facts = {k: v for k, v in args[1].items() if k in _ASSUMPTIONS and isinstance(v, bool)}
        return sympy.Symbol(args[0], **facts)
    if name == "Integer" and len(args) == 1 and isinstance(args[0], str) \
            and len(args[0]) <= MAX_DIGITS + 1:
        return sympy.Integer(int(args[0]))
    if name == "Rational" and len(args) == 2 and all(isinstance(a, str)
                                                     and len(a) <= MAX_DIGITS + 1 for a in args):
        return sympy.Rational(int(args[0]), int(args[1]))
    if name == "Float" and len(args) == 2 and isinstance(args[0], str) and len(args[0]) < 160 \
            and isinstance(args[1], int) and 1 <= args[1] <= 400:
        float(args[0])   # a decimal number, or ValueError
        return sympy.Float(args[0], precision=args[1])
    if name == "Matrix" and len(args) == 3 and all(isinstance(n, int) and n >= 0
                                                   for n in args[:2]) \
            and isinstance(args[2], list) and len(args[2]) == args[0] * args[1]:
        entries = [_sympy(x, depth + 1, budget) for x in args[2]]
        return sympy.Matrix(args[0], args[1], entries)
    if name in SYMPY_NODES:
        return getattr(sympy, name)(*[_sympy(a, depth + 1, budget) for a in args])
    if name == "Other" and len(args) == 1:
        raise _Refused(f"a sympy object that is not accepted: {str(args[0])[:40]}")
    raise _Refused(f"a sympy node that is not accepted: {name[:40]}")
