"""The architecture: layers that import only the layers below them, no cycle, small modules.

Every ``import`` statement is read from the source (those inside functions too, which is where a
hidden cycle would sit), so the rule holds for what runs, not only for what loads first.
"""

import ast
import functools
from pathlib import Path

import pytest

import course_kin

PACKAGE = Path(course_kin.__file__).parent
#: Lowest first; the order the package docstring states. A module may import its own layer and
#: the layers before it, never one after it.
LAYERS = ("_validate", "model", "robots", "numeric", "analysis", "teaching", "classroom", "cli")
MAX_LINES = 450
# One xdist worker runs them all (under --dist loadgroup), so one reads the import graph.
pytestmark = pytest.mark.xdist_group("architecture")


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _imports(name: str, path: Path) -> set[str]:
    """The course_kin modules that ``name`` imports anywhere in its source."""
    found = set()
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1]
                                + ([base] if base else []))
            targets = [base] + [f"{base}.{alias.name}" for alias in node.names]
        else:
            continue
        for target in targets:
            while target and target not in MODULES:
                target = target.rpartition(".")[0]
            if target and target != name and target.startswith("course_kin."):
                found.add(target)
    return found


@functools.cache
def graph() -> dict[str, set[str]]:
    """Every module's course_kin imports: read (120-odd sources parsed, 0.35 s of CPU) by the
    worker that runs these tests, not at collection by every worker."""
    return {name: _imports(name, path) for name, path in MODULES.items()}


def _layer(name: str) -> int | None:
    parts = name.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else None


def test_every_module_sits_in_a_layer():
    """Only the package's front door (``__init__``, lazy names) and ``__main__`` stand outside."""
    outside = {n for n in MODULES if _layer(n) is None}
    assert outside == {"course_kin", "course_kin.__main__"}


def test_at_least_four_subpackages():
    subpackages = {n for n, p in MODULES.items() if p.name == "__init__.py" and n != "course_kin"}
    assert len(subpackages) >= 4, subpackages


@pytest.mark.parametrize("name", sorted(n for n in MODULES if _layer(n) is not None))
def test_a_layer_imports_only_layers_below_it(name):
    upward = {t for t in graph()[name] if _layer(t) is not None and _layer(t) > _layer(name)}
    assert not upward, f"{name} imports a higher layer: {sorted(upward)}"


def test_the_front_door_imports_nothing_at_import_time():
    """``course_kin/__init__.py`` names its lazy exports as strings: no import statement."""
    assert graph()["course_kin"] == set()


def _cycles(graph):
    """Every strongly connected component of more than one module (Tarjan's algorithm)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycle_anywhere():
    assert _cycles(graph()) == []


def test_the_graph_reads_function_level_imports():
    """Imports inside functions are read (the command line imports its work lazily)."""
    commands = graph()["course_kin.cli.analysis_commands"]
    assert any(t.startswith("course_kin.analysis.") for t in commands)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_module_over_450_lines(name):
    lines = MODULES[name].read_text(encoding="utf-8").count("\n")
    assert lines <= MAX_LINES, f"{name}: {lines} lines (at most {MAX_LINES}: one job a module)"


def test_the_package_docstring_states_the_layers_in_order():
    doc = course_kin.__doc__
    positions = [doc.index(f"``{layer}``") for layer in LAYERS]
    assert positions == sorted(positions)


#: The calibration subpackage, lowest first: a module imports only those before it.
CALIBRATION = ("csv_numbers", "campaigns", "rank", "design", "model", "complete", "solver",
               "result", "result_file", "checks", "fit", "report", "written", "written_urdf")
CAL = "course_kin.analysis.calibration"


def test_the_calibration_subpackage_holds_its_modules_and_no_other():
    inside = {n.rpartition(".")[2] for n in MODULES if n.startswith(CAL + ".")}
    assert inside == set(CALIBRATION)


@pytest.mark.parametrize("module", CALIBRATION)
def test_a_calibration_module_imports_only_the_ones_before_it(module):
    """Inside the subpackage, the order above; outside it, of the analysis layer only
    ``sensitivity`` (the error Jacobians): calibration depends on no comparison, tolerance or
    compensation."""
    name = f"{CAL}.{module}"
    allowed = {f"{CAL}.{m}" for m in CALIBRATION[: CALIBRATION.index(module)]}
    analysis = {t for t in graph()[name] if t.startswith("course_kin.analysis.")}
    assert analysis <= allowed | {"course_kin.analysis.sensitivity"}, sorted(analysis - allowed)


def test_the_calibration_front_imports_nothing_at_import_time():
    """``analysis/calibration/__init__.py`` names its lazy exports as strings: importing it is
    cheap, and no submodule is named after an exported name (a submodule bound to the package
    would hide the function of the same name)."""
    import course_kin.analysis.calibration as cal

    assert graph()[CAL] == set()
    assert not set(CALIBRATION) & set(cal.__all__)
    for name in cal.__all__:
        assert getattr(cal, name) is not None, name


def test_generated_code_depends_on_no_layer_above_numeric():
    """Code generation lives entirely in ``numeric``: the sources hashed into the cache key
    (those that shape the generated code) are all of ``numeric`` or the layers below it, and
    no module of ``numeric`` imports a higher layer (checked above), so none can shape it."""
    from course_kin.numeric.code_cache import source_files

    top = LAYERS.index("numeric")
    for file in source_files():
        name = _module_name(Path(file))
        layer = _layer(name)
        assert name == "course_kin" or (layer is not None and layer <= top), name


# -- classroom: what runs in a student's kernel, the answer key, the grader ----------------------

CLASSROOM = ("kernel", "key", "grader")


def _classroom_part(name: str) -> str | None:
    parts = name.split(".")
    return parts[2] if len(parts) > 2 and parts[1] == "classroom" else None


def test_every_classroom_module_sits_in_one_of_its_three_subpackages():
    modules = {n for n in MODULES if n.startswith("course_kin.classroom.")}
    assert modules and {_classroom_part(n) for n in modules} == set(CLASSROOM)


@pytest.mark.parametrize("name", sorted(n for n in MODULES if _classroom_part(n) == "kernel"))
def test_the_kernel_side_imports_no_grader(name):
    """What runs in a student's kernel never needs the grader; its comparisons need no key
    either (only ``check``, outside a graded kernel, reads the key)."""
    parts = {_classroom_part(t) for t in graph()[name]}
    assert "grader" not in parts, f"{name} imports the grader"
    if name != "course_kin.classroom.kernel.check":
        assert "key" not in parts, f"{name} imports the key"


@pytest.mark.parametrize("name", sorted(n for n in MODULES if _classroom_part(n) == "key"))
def test_the_key_imports_no_grader(name):
    assert "grader" not in {_classroom_part(t) for t in graph()[name]}, name


def test_only_the_grader_and_the_command_line_import_the_grader():
    users = {n for n, targets in graph().items()
             if any(_classroom_part(t) == "grader" for t in targets)}
    assert all(_classroom_part(n) == "grader" or n.startswith("course_kin.cli.")
               for n in users), sorted(users)


def _sandbox_command(stand_in):
    from course_kin.classroom.grader import sandbox

    return sandbox, sandbox.command(["true"], {}, sandbox.Limits(), key_stand_in=stand_in)


@pytest.mark.parametrize("stand_in", [None, "/some/stand-in"])
def test_the_sandbox_shows_no_part_of_the_key_by_construction(stand_in):
    """The key's whole subpackage folder is covered by another (a stand-in, or an empty
    read-only tmpfs), after the package is shown: no list of file names to keep up to date.
    Every module of the key lives in that folder, so none is visible, whatever is added."""
    sandbox, cmd = _sandbox_command(stand_in)
    key_dir = sandbox.package_dir() / sandbox.KEY
    key_modules = [p for n, p in MODULES.items() if _classroom_part(n) == "key"]
    assert len(key_modules) > 3
    assert all(p.resolve().is_relative_to(key_dir) for p in key_modules)
    binds = [(cmd[i], cmd[i + 1], cmd[i + 2]) for i, a in enumerate(cmd)
             if a in ("--ro-bind", "--bind")]
    shown = [i for i, (_, src, dst) in enumerate(binds) if dst == str(sandbox.package_dir())
             or sandbox.package_dir().is_relative_to(dst)]
    assert shown, "the package is shown read-only"
    # nothing from inside the real key folder is bound anywhere
    assert not any(Path(src).resolve().is_relative_to(key_dir) for _, src, _ in binds)
    if stand_in is None:
        at = cmd.index("--tmpfs", cmd.index(str(key_dir)) - 1)
        assert cmd[at + 1] == str(key_dir) and cmd[at + 2:at + 4] == ["--remount-ro",
                                                                       str(key_dir)]
        assert at > cmd.index("--ro-bind", cmd.index(binds[shown[-1]][1]) - 1)
    else:
        cover = binds.index(("--ro-bind", stand_in, str(key_dir)))
        assert cover > max(shown)


def _private_uses(name: str, path: Path) -> list[str]:
    """The private names (``_x``) of other course_kin modules that ``name`` uses."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    modules, found = set(), []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("course_kin"):
            for alias in node.names:
                target = f"{node.module}.{alias.name}"
                if target in MODULES:
                    modules.add(alias.asname or alias.name)
                elif alias.name.startswith("_") and not alias.name.startswith("__"):
                    found.append(f"{node.module}.{alias.name}")
        elif isinstance(node, ast.Import):
            modules |= {a.asname for a in node.names if a.asname and a.name in MODULES}
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                and node.value.id in modules and node.attr.startswith("_") \
                and not node.attr.startswith("__"):
            found.append(f"{node.value.id}.{node.attr}")
    return found


@pytest.mark.parametrize("name", sorted(n for n in MODULES if _classroom_part(n)))
def test_no_private_name_crosses_a_classroom_module(name):
    assert _private_uses(name, MODULES[name]) == []


def test_the_private_name_finder_finds_one(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("from course_kin.classroom.kernel.answers import _key\n"
                    "from course_kin.classroom.grader import batch\nbatch._x\n")
    assert _private_uses("m", path) == ["course_kin.classroom.kernel.answers._key", "batch._x"]
