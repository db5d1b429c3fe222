"""Every name of the package a notebook mentions exists: in its code (``from course_kin... import
X``, ``import course_kin.x as y``, then ``y.attr``) and in its text (``alias.attr`` and dotted
``course_kin.x.y`` names between backticks). A statement that sends a student to
``sens.error_jacobians_deg`` (which never existed) fails here, not in class."""

import ast
import importlib
import json
import re
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("[0-9][0-9]_*.ipynb"))
DOTTED = re.compile(r"\b([A-Za-z_]\w*)((?:\.[A-Za-z_]\w*)+)")
TICKS = re.compile(r"`([^`\n]+)`")


def _resolve(root, path: list[str]):
    """The object at ``root.path[0].path[1]...`` or the first missing name."""
    obj = root
    for k, name in enumerate(path):
        if isinstance(obj, type(importlib)) and not hasattr(obj, name):
            try:   # a submodule not imported yet
                obj = importlib.import_module(f"{obj.__name__}.{name}")
                continue
            except ImportError:
                return None, ".".join(path[: k + 1])
        if not hasattr(obj, name):
            return None, ".".join(path[: k + 1])
        obj = getattr(obj, name)
    return obj, ""


def _cells(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    return [(c["cell_type"], "".join(c["source"])) for c in nb["cells"]]


def _code_tree(source: str):
    lines = [line for line in source.splitlines() if not line.lstrip().startswith(("%", "!"))]
    try:
        return ast.parse("\n".join(lines))
    except SyntaxError:
        return None


def aliases(cells) -> tuple[dict, list[str]]:
    """The names bound to package objects by the notebook's imports, and the imports that fail."""
    bound, missing = {}, []
    for kind, source in cells:
        tree = _code_tree(source) if kind == "code" else None
        for node in ast.walk(tree) if tree else ():
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.split(".")[0] == "course_kin":
                        try:
                            module = importlib.import_module(a.name)
                        except ImportError:
                            missing.append(a.name)
                            continue
                        if a.asname:
                            bound[a.asname] = module
                        else:
                            bound["course_kin"] = importlib.import_module("course_kin")
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("course_kin"):
                try:
                    module = importlib.import_module(node.module)
                except ImportError:
                    missing.append(node.module)
                    continue
                for a in node.names:
                    obj, gap = _resolve(module, [a.name])
                    if gap:
                        missing.append(f"{node.module}.{a.name}")
                    else:
                        bound[a.asname or a.name] = obj
    return bound, missing


def mentioned(cells, bound) -> list[str]:
    """``alias.attr...`` in code and between backticks in text that do not exist."""
    bad = []
    for kind, source in cells:
        if kind == "code":
            tree = _code_tree(source)
            texts = [ast.unparse(n) for n in ast.walk(tree) if isinstance(n, ast.Attribute)] \
                if tree else []
        else:
            texts = TICKS.findall(source)
        for text in texts:
            for head, tail in DOTTED.findall(text):
                if head not in bound and head != "course_kin":
                    continue
                root = bound.get(head) or importlib.import_module("course_kin")
                # only modules and classes are checked: an instance's attributes may be data
                if not (isinstance(root, type(importlib)) or isinstance(root, type)):
                    continue
                _, gap = _resolve(root, tail.lstrip(".").split("."))
                if gap:
                    bad.append(f"{head}.{gap}")
    return sorted(set(bad))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_package_name_a_notebook_uses_exists(path):
    cells = _cells(path)
    bound, missing = aliases(cells)
    assert not missing, f"{path.name}: imports of names that do not exist: {missing}"
    bad = mentioned(cells, bound)
    assert not bad, f"{path.name}: names of the package that do not exist: {bad}"


def test_the_scan_finds_the_name_notebook_07_once_had():
    cells = [("code", "from course_kin.analysis import sensitivity as sens\n"),
             ("markdown", "compare with the column of `sens.error_jacobians_deg` there")]
    bound, missing = aliases(cells)
    assert not missing and mentioned(cells, bound) == ["sens.error_jacobians_deg"]
    cells = [("markdown", "see `course_kin.numeric.pose.pose_functions`")]
    assert mentioned(cells, {}) == ["course_kin.numeric.pose.pose_functions"]
    assert aliases([("code", "from course_kin import no_such_name")])[1] == [
        "course_kin.no_such_name"]
