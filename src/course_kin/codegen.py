"""Numeric code generated from the symbolic model, written once to a cache folder and reused.

:func:`fill_source` writes the source of a plain numpy function ``fill(out, *args)`` that puts
every entry of a list of sympy expressions straight into a preallocated buffer ``out`` (common
subexpressions computed once, the last operation of each entry writing into its slot with
``out=``), so that no result is made as a temporary and copied afterwards.

:func:`load_or_build` keeps that source in a cache folder, one file per key (:func:`code_key`:
the model's data, the sympy version, the package version, the generator version). A cache hit
compiles the file and needs no sympy; a miss builds the source (with sympy) and tries to save it
atomically. A read-only or missing folder only means the code lives in memory; a file that is
corrupted (its first line does not carry the key and the hash of the rest) is rebuilt, never run.

The folder is ``$COURSE_KIN_CACHE``, else ``$XDG_CACHE_HOME/course_kin``, else
``~/.cache/course_kin``.

>>> import sympy
>>> x, y = sympy.symbols("x y", real=True)
>>> print(fill_source([x * y, sympy.cos(x) - y, sympy.Integer(1)], (3,), (x, y)), end="")
import numpy
<BLANKLINE>
def fill(out, v_x, v_y):
    numpy.multiply(v_x, v_y, out=out[0, ...])
    numpy.cos(v_x, out=out[1, ...])
    numpy.subtract(out[1, ...], v_y, out=out[1, ...])
    out[2, ...] = 1.0
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

#: Bump when the generated code changes: old cache files then stop matching.
GENERATOR_VERSION = "1"
_HEADER = "# course_kin generated code: key {key} sha256 {digest}\n"
#: numpy ufuncs that can write a one-argument function straight into the output buffer.
_UFUNCS = {"cos", "sin", "tan", "exp", "log", "sqrt", "arctan", "arcsin", "arccos"}


def cache_folder() -> Path:
    """The cache folder: ``$COURSE_KIN_CACHE``, ``$XDG_CACHE_HOME/course_kin`` or
    ``~/.cache/course_kin`` (it need not exist)."""
    explicit = os.environ.get("COURSE_KIN_CACHE")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "course_kin"


def _sympy_version() -> str:
    """The installed sympy's version, without importing sympy.

    Read from the ``sympy-<version>.dist-info`` folder beside the package (one directory
    listing); :mod:`importlib.metadata`, which does the same, costs more to import than the
    whole numeric path, so it is only the fallback.
    """
    from importlib.util import find_spec

    spec = find_spec("sympy")
    if spec is not None and spec.origin:
        site = os.path.dirname(os.path.dirname(spec.origin))
        try:
            found = [name for name in os.listdir(site)
                     if name.startswith("sympy-") and name.endswith(".dist-info")]
        except OSError:
            found = []
        if len(found) == 1:
            return found[0][len("sympy-"):-len(".dist-info")]
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("sympy")
    except PackageNotFoundError:  # pragma: no cover - sympy is a dependency
        return "none"


def code_key(*parts) -> str:
    """A hex key for generated code made from ``parts`` (their ``repr`` must be deterministic),
    the sympy version (read without importing sympy), the package and the generator versions.

    >>> len(code_key("a", 1)), code_key("a", 1) == code_key("a", 1), code_key("a") == code_key("b")
    (40, True, False)
    """
    from course_kin import __version__

    text = repr((GENERATOR_VERSION, __version__, _sympy_version()) + tuple(parts))
    return hashlib.sha1(text.encode()).hexdigest()


def _emit(expr, target: str, show) -> list[str]:
    """Lines that compute ``expr`` into ``target`` (a slot of ``out``), the last op with out=."""
    import sympy

    if expr.is_Add:
        terms = list(expr.args)
        negative = [t.could_extract_minus_sign() for t in terms]
        pos = [t for t, n in zip(terms, negative, strict=True) if not n]
        neg = [-t for t, n in zip(terms, negative, strict=True) if n]
        if len(pos) >= 2 and not (pos[0].is_Mul or pos[0].is_Function):
            lines = [f"numpy.add({show(pos[0])}, {show(pos[1])}, out={target})"]
            pos = pos[2:]
        elif len(pos) == 1 and neg and not (pos[0].is_Mul or pos[0].is_Function):
            lines = [f"numpy.subtract({show(pos[0])}, {show(neg[0])}, out={target})"]
            pos, neg = [], neg[1:]
        elif pos:
            lines = _emit(pos[0], target, show)
            pos = pos[1:]
        else:
            lines = _emit(neg[0], target, show) + [f"numpy.negative({target}, out={target})"]
            neg = neg[1:]
        lines += [f"numpy.add({target}, {show(t)}, out={target})" for t in pos]
        lines += [f"numpy.subtract({target}, {show(t)}, out={target})" for t in neg]
        return lines
    if expr.is_Mul:
        coeff, factors = expr.as_coeff_mul()
        if coeff == -1:
            rest = sympy.Mul(*factors)
            return _emit(rest, target, show) + [f"numpy.negative({target}, out={target})"]
        if coeff != 1:
            factors = (coeff,) + factors
        if len(factors) >= 2:
            rest = show(sympy.Mul(*factors[1:]))
            return [f"numpy.multiply({show(factors[0])}, {rest}, out={target})"]
    if expr.is_Function and len(expr.args) == 1:
        name = {"asin": "arcsin", "acos": "arccos", "atan": "arctan"}.get(
            type(expr).__name__, type(expr).__name__)
        if name in _UFUNCS:
            return [f"numpy.{name}({show(expr.args[0])}, out={target})"]
    if expr.is_Number:
        return [f"{target} = {float(expr)!r}"]
    return [f"{target} = {show(expr)}"]


def fill_source(entries, shape: tuple[int, ...], arguments, name: str = "fill") -> str:
    """Source of ``def fill(out, *arguments)`` writing ``entries`` (C order of ``shape``) into
    ``out``, an array of shape ``shape + batch``; arguments are numbers or arrays of the batch.

    Needs sympy (``cse`` and the numpy printer); the function it writes needs only numpy.
    """
    import sympy
    from sympy.printing.numpy import NumPyPrinter

    entries = [sympy.sympify(e) for e in entries]
    size = 1
    for s in shape:
        size *= s
    if len(entries) != size:
        raise ValueError(f"entries: expected {size} for shape {shape}, got {len(entries)}")
    # arguments get a prefix (v_), temporaries are t0, t1, ...: no clash with numpy or out
    renamed = {a: sympy.Symbol(f"v_{a.name}") for a in arguments}
    entries = [e.xreplace(renamed) for e in entries]
    printer = NumPyPrinter({"fully_qualified_modules": True})
    show = printer.doprint
    # out[i, j, ...] is a view even for a single pose (out[i, j] would be a numpy scalar)
    slots = [f"out[{', '.join(str(i) for i in idx)}, ...]" for idx in _indices(shape)]
    replacements, reduced = sympy.cse(entries, symbols=sympy.numbered_symbols("t"), order="none")
    # a temporary that is a whole entry is computed in its slot and read from there
    home = {}
    for k, e in enumerate(reduced):
        if e.is_Symbol and e not in renamed.values() and e not in home:
            home[e] = k
    lines = []
    for sym, value in replacements:
        if sym in home:
            lines += _emit(value, slots[home[sym]], show)
            lines.append(f"{sym} = {slots[home[sym]]}")
        else:
            lines.append(f"{sym} = {show(value)}")
    for k, e in enumerate(reduced):
        if home.get(e) != k:
            lines += _emit(e, slots[k], show)
    args = ", ".join(["out"] + [str(renamed[a]) for a in arguments])
    body = "\n".join("    " + line for line in lines)
    return f"import numpy\n\ndef {name}({args}):\n{body}\n"


def _indices(shape):
    if not shape:
        return [()]
    return [(i,) + rest for i in range(shape[0]) for rest in _indices(shape[1:])]


def _with_header(key: str, source: str) -> str:
    digest = hashlib.sha256(source.encode()).hexdigest()
    return _HEADER.format(key=key, digest=digest) + source


def _checked_source(text: str, key: str) -> str | None:
    """The body of a cache file if its first line carries ``key`` and the hash of the rest."""
    first, sep, body = text.partition("\n")
    if not sep or first + "\n" != _HEADER.format(
            key=key, digest=hashlib.sha256(body.encode()).hexdigest()):
        return None
    return body


def _compile(source: str, filename: str, name: str):
    namespace: dict = {}
    exec(compile(source, filename, "exec"), namespace)  # our own generated code only
    return namespace[name]


def _save(path: Path, text: str) -> bool:
    """Write ``text`` to ``path`` atomically (temporary file + os.replace); False if it cannot."""
    import tempfile

    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".tmp")
    except OSError:
        return False
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(tmp, path)
        return True
    except OSError:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        return False


def load_or_build(key: str, build_source, name: str = "fill", folder=None):
    """The function ``name`` of the generated code for ``key``: from the cache file if it is
    intact, else from ``build_source()`` (a callable returning the source), saved if possible.

    ``folder`` defaults to :func:`cache_folder`.
    """
    folder = cache_folder() if folder is None else Path(folder)
    path = folder / f"{key}.py"
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        text = None
    body = None if text is None else _checked_source(text, key)
    if body is not None:
        try:
            return _compile(text, str(path), name)
        except Exception:  # a damaged file with a matching hash is unlikely; rebuild anyway
            pass
    text = _with_header(key, build_source())
    saved = _save(path, text)
    return _compile(text, str(path) if saved else f"<generated {key}>", name)
