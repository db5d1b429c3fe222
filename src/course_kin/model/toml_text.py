"""A robot file's data (the dict ``tomllib`` reads) written back as TOML text.

Only what robot files hold: strings, booleans, integers, floats (written by ``repr``, so that
reading gives the very same float), lists, and tables; top-level tables become ``[name]``
sections, lists of tables ``[[name]]`` sections, deeper tables inline ``{ k = v }``.

>>> import tomllib
>>> data = {"name": "arm", "lengths": {"l1": 0.1 + 0.2}, "links": [{"joint": "revolute",
...         "axis": "z", "offset": [0, 0, "l1"], "rotation": {"axis": "x", "deg": 90}}]}
>>> print(toml_text(data))
name = "arm"
<BLANKLINE>
[lengths]
l1 = 0.30000000000000004
<BLANKLINE>
[[links]]
joint = "revolute"
axis = "z"
offset = [0, 0, "l1"]
rotation = { axis = "x", deg = 90 }
<BLANKLINE>
>>> tomllib.loads(toml_text(data)) == data
True
"""

from __future__ import annotations

import json
import math

__all__ = ["toml_text"]


def _key(name: str) -> str:
    bare = name and all(c.isascii() and (c.isalnum() or c in "_-") for c in name)
    return name if bare else json.dumps(name)


def _value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"toml_text: expected finite numbers, got {value!r}")
        return repr(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items()) + " }"
    raise ValueError(f"toml_text: expected TOML values, got {type(value).__name__}")


def _is_tables(value) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def toml_text(data: dict, comments: tuple[str, ...] = ()) -> str:
    """``data`` as TOML, after ``comments`` (each a line, written with ``# ``).

    >>> print(toml_text({"name": "arm", "tool": {"offset": [0.0, 0.0, 12.5]}}, ("calibrated",)))
    # calibrated
    name = "arm"
    <BLANKLINE>
    [tool]
    offset = [0.0, 0.0, 12.5]
    <BLANKLINE>
    """
    lines = [f"# {c}" for c in comments]
    lines += [f"{_key(k)} = {_value(v)}" for k, v in data.items()
              if not isinstance(v, dict) and not _is_tables(v)]
    for key, value in data.items():
        if isinstance(value, dict):
            lines += ["", f"[{_key(key)}]"]
            lines += [f"{_key(k)} = {_value(v)}" for k, v in value.items()]
    for key, value in data.items():
        if _is_tables(value):
            for row in value:
                lines += ["", f"[[{_key(key)}]]"]
                lines += [f"{_key(k)} = {_value(v)}" for k, v in row.items()]
    return "\n".join(lines) + "\n"
