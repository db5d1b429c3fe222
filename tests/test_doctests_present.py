"""Every name a student imports from ``course_kin`` and every public function and class of
``model/`` and ``numeric/`` carries a doctest (an example that ``pytest --doctest-modules``
runs), so that none can lose its example unnoticed.

A doctest counts if the object's own docstring has a ``>>>`` line; the examples themselves
are run by ``pytest --doctest-modules src/course_kin``."""

import importlib
import inspect
import pkgutil

import pytest

import course_kin

LAYERS = ("model", "numeric")


def _modules():
    for layer in LAYERS:
        package = importlib.import_module(f"course_kin.{layer}")
        yield package.__name__
        for info in pkgutil.walk_packages(package.__path__, f"course_kin.{layer}."):
            yield info.name


def _public(module_name):
    """The public functions and classes defined in ``module_name`` (not imported into it)."""
    module = importlib.import_module(module_name)
    for name, obj in vars(module).items():
        if name.startswith("_") or not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        if getattr(obj, "__module__", None) == module_name:
            yield f"{module_name}.{name}", obj


def _has_doctest(obj) -> bool:
    return ">>>" in (inspect.getdoc(obj) if obj.__doc__ else "")


EXPORTS = sorted(course_kin._EXPORTS)
PUBLIC = sorted({qualified: obj for m in _modules() for qualified, obj in _public(m)}.items())


@pytest.mark.parametrize("name", EXPORTS)
def test_every_export_has_a_doctest(name):
    assert _has_doctest(getattr(course_kin, name)), f"course_kin.{name} has no doctest"


@pytest.mark.parametrize("qualified, obj", PUBLIC, ids=[q for q, _ in PUBLIC])
def test_every_public_function_of_model_and_numeric_has_a_doctest(qualified, obj):
    assert _has_doctest(obj), f"{qualified} has no doctest"


def test_the_walk_finds_the_modules_and_their_functions():
    """The walk itself: it reaches the modules and tells a function with an example from one
    without (so the tests above cannot pass by finding nothing)."""
    names = {q for q, _ in PUBLIC}
    assert {"course_kin.numeric.pose.pose_function", "course_kin.model.chain.compose",
            "course_kin.model.scheme.KinematicScheme"} <= names
    assert len(PUBLIC) > 50

    def bare():
        """No example."""

    assert not _has_doctest(bare) and _has_doctest(course_kin.numeric.pose.pose_function)
