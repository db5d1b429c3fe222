"""Package level: importing course_kin or any of its modules does no heavy work."""

import json
import pkgutil
import subprocess
import sys

import course_kin

MODULES = sorted(
    m.name for m in pkgutil.walk_packages(course_kin.__path__, "course_kin.")
    if m.name != "course_kin.__main__"  # that one runs the command
)

PROBE = """
import importlib, json, sys
for name in {modules!r}:
    importlib.import_module(name)
report = {{"modules": sorted(m for m in ("sympy", "numpy", "matplotlib", "matplotlib.pyplot",
                                         "ipywidgets", "IPython") if m in sys.modules)}}
if "course_kin.model.perturbation" in sys.modules:
    report["derived"] = sys.modules["course_kin.model.perturbation"].derive.cache_info().currsize
if "course_kin.numeric.pose" in sys.modules:
    report["compiled"] = sys.modules["course_kin.numeric.pose"]._pose_filler.cache_info().currsize
print(json.dumps(report))
"""


def _probe(modules):
    done = subprocess.run([sys.executable, "-c", PROBE.format(modules=list(modules))],
                          capture_output=True, text=True, timeout=120, check=True)
    return json.loads(done.stdout)


STUDENT_NAMES = ("rotx", "roty", "rotz", "rot", "deg", "situation", "inverse", "split",
                 "transform_point", "pose_function", "derive", "chain_numeric", "link_matrices",
                 "compose", "check_answer", "explore", "load_robot", "latex", "paper_str")


def test_the_students_first_names_come_from_the_top():
    """``from course_kin import rotx, situation, pose_function, ...`` works, lazily: each name is
    the object its own module defines."""
    import importlib

    for name in STUDENT_NAMES:
        value = getattr(course_kin, name)
        module = importlib.import_module(value.__module__)
        assert getattr(module, name) is value, name
        assert name in dir(course_kin)
    assert "course_kin.robots.fanuc_lr_mate_100ib" in MODULES
    assert course_kin.__version__


def test_an_unknown_top_name_is_an_attribute_error():
    import pytest

    with pytest.raises(AttributeError, match="no attribute 'rotw'"):
        course_kin.rotw  # noqa: B018


def test_a_top_name_imports_only_what_it_needs():
    """``from course_kin import rotx`` needs numpy, not sympy or the widgets."""
    code = ("import sys, json; from course_kin import rotx; rotx(0.1); "
            "print(json.dumps(sorted(m for m in ('sympy', 'ipywidgets', 'matplotlib') "
            "if m in sys.modules)))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, check=True)
    assert json.loads(done.stdout) == []


def test_importing_the_package_is_light():
    assert _probe(["course_kin"])["modules"] == []


def test_importing_the_command_is_light():
    """``course-kin --help`` and usage errors need neither sympy nor numpy."""
    assert _probe(["course_kin.cli.main"])["modules"] == []


def test_importing_every_module_does_no_work():
    report = _probe(MODULES)
    assert "matplotlib.pyplot" not in report["modules"]
    assert "ipywidgets" not in report["modules"]
    assert "IPython" not in report["modules"]
    assert report.get("derived", 0) == 0
    assert report.get("compiled", 0) == 0


NUMERIC_PATH = ["course_kin._validate", "course_kin.model.rotations", "course_kin.model.transforms",
                "course_kin.model.symbols", "course_kin.teaching.notation",
                "course_kin.model.chain",
                "course_kin.robots.fanuc_lr_mate_100ib", "course_kin.numeric.pose_error",
                "course_kin.numeric.codegen", "course_kin.numeric.pose",
                "course_kin.analysis.comparison",
                "course_kin.teaching.tables"]


def test_the_numeric_path_imports_no_sympy():
    """What ``course-kin pose`` imports needs numpy only (sympy only on a cold code cache)."""
    assert _probe(NUMERIC_PATH)["modules"] == ["numpy"]
