"""How large an answer a check (and the grader) is willing to look at: node count, nesting and
the size of exact numbers, each walk with its own stack and stopping at the first node past a
bound, so a hostile answer costs at most the bound.

>>> nesting_ok([[1, 2], [3]])
True
>>> nesting_ok([[[[0]]]], max_depth=2)
False
"""

from __future__ import annotations

#: Nodes (sympy nodes or list items) in all, nesting, decimal digits of an exact integer, and the
#: largest exponent (or function argument) of a sympy power: beyond, not a course answer.
MAX_NODES = 200_000
MAX_DEPTH = 64
MAX_DIGITS = 2_000
MAX_EXPONENT = 10_000
#: Bits of an integer of MAX_DIGITS decimal digits.
MAX_BITS = int(3.33 * MAX_DIGITS)


def bounded(root, children, node_ok, max_depth: int = MAX_DEPTH) -> bool:
    """True when the tree under ``root`` (``children(node)``: its children) is at most
    ``max_depth`` deep and MAX_NODES large and ``node_ok`` holds at every node."""
    stack, seen = [(root, 0)], 0
    while stack:
        node, depth = stack.pop()
        seen += 1
        if depth > max_depth or seen > MAX_NODES or not node_ok(node):
            return False
        stack.extend((x, depth + 1) for x in children(node))
    return True


def nesting_ok(answer, max_depth: int = MAX_DEPTH) -> bool:
    """True when ``answer`` (lists, tuples, sets, dicts) is at most ``max_depth`` deep and not
    huge."""
    def children(item):
        if isinstance(item, list | tuple | set | frozenset):
            return item
        return item.values() if isinstance(item, dict) else ()

    return bounded(answer, children, lambda item: True, max_depth)


def _sympy_node_ok(node) -> bool:
    import sympy

    if isinstance(node, sympy.Rational) and max(abs(node.p), node.q).bit_length() > MAX_BITS:
        return False
    if isinstance(node, sympy.Pow) and node.exp.is_Number and abs(node.exp) > MAX_EXPONENT:
        return False
    # factorial(10**7) and its kind
    return not (isinstance(node, sympy.Basic) and not isinstance(node, sympy.MatrixBase)
                and node.is_Function
                and any(a.is_Number and abs(a) > MAX_EXPONENT for a in node.args))


def sympy_size_ok(expr) -> bool:
    """True when a sympy object is small enough to compare: node count, depth, digits and
    exponents bounded.

    >>> import sympy
    >>> sympy_size_ok(sympy.Pow(3, 10**8, evaluate=False))
    False
    """
    import sympy

    def children(node):
        if isinstance(node, sympy.MatrixBase):
            return node
        return node.args if isinstance(node, sympy.Basic) else ()

    return bounded(expr, children, _sympy_node_ok)
