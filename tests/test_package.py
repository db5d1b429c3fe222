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
if "course_kin.perturbation" in sys.modules:
    report["derived"] = sys.modules["course_kin.perturbation"].derive.cache_info().currsize
if "course_kin.numeric" in sys.modules:
    report["compiled"] = sys.modules["course_kin.numeric"]._pose_filler.cache_info().currsize
print(json.dumps(report))
"""


def _probe(modules):
    done = subprocess.run([sys.executable, "-c", PROBE.format(modules=list(modules))],
                          capture_output=True, text=True, timeout=120, check=True)
    return json.loads(done.stdout)


def test_core_modules_exist():
    for name in ("rotations", "transforms", "symbols", "chain", "perturbation", "numeric",
                 "measures", "comparison", "printing", "checks", "cli"):
        assert f"course_kin.{name}" in MODULES
    assert "course_kin.robots.fanuc_lr_mate_100ib" in MODULES
    assert course_kin.__version__


def test_importing_the_package_is_light():
    assert _probe(["course_kin"])["modules"] == []


def test_importing_the_command_is_light():
    """``course-kin --help`` and usage errors need neither sympy nor numpy."""
    assert _probe(["course_kin.cli"])["modules"] == []


def test_importing_every_module_does_no_work():
    report = _probe(MODULES)
    assert "matplotlib.pyplot" not in report["modules"]
    assert "ipywidgets" not in report["modules"]
    assert "IPython" not in report["modules"]
    assert report.get("derived", 0) == 0
    assert report.get("compiled", 0) == 0


NUMERIC_PATH = ["course_kin._validate", "course_kin.rotations", "course_kin.transforms",
                "course_kin.symbols", "course_kin.printing", "course_kin.chain",
                "course_kin.robots.fanuc_lr_mate_100ib", "course_kin.measures",
                "course_kin.codegen", "course_kin.numeric", "course_kin.comparison",
                "course_kin.reports"]


def test_the_numeric_path_imports_no_sympy():
    """What ``course-kin pose`` imports needs numpy only (sympy only on a cold code cache)."""
    assert _probe(NUMERIC_PATH)["modules"] == ["numpy"]
