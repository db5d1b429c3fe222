"""tests/rewrite_once.py: the controller's cache of rewritten test modules is what pytest reads."""

import types
from pathlib import Path

import pytest
from _pytest.assertion.rewrite import PYC_TAIL, _read_pyc, get_cache_dir

from rewrite_once import rewrite_once

SOURCE = "def test_it():\n    x = [1, 2]\n    assert len(x) == {n}\n"


class _Run:
    """This run's configuration, but with other arguments (a folder of our own)."""

    def __init__(self, config, folder: Path, ignore=()):
        self._config, self.args = config, [str(folder)]
        self.invocation_params = types.SimpleNamespace(dir=folder)
        self._ignore = list(ignore)

    def getoption(self, name, *default):
        return self._ignore if name == "ignore" else self._config.getoption(name, *default)

    def __getattr__(self, name):
        return getattr(self._config, name)


def test_the_cache_is_pytests_own_rewritten_code_and_follows_the_source(pytestconfig, tmp_path):
    module = tmp_path / "test_probe.py"
    module.write_text(SOURCE.format(n=3), encoding="utf-8")
    (tmp_path / "helper.py").write_text("x = 1\n", encoding="utf-8")
    (tmp_path / "skipped").mkdir()
    (tmp_path / "skipped" / "test_other.py").write_text("", encoding="utf-8")
    run = _Run(pytestconfig, tmp_path, ignore=["skipped"])

    assert rewrite_once(run) == 1          # the test module; not the helper, not the ignored
    pyc = get_cache_dir(module) / (module.name[:-3] + PYC_TAIL)
    code = _read_pyc(module, pyc)
    assert code is not None                # what a worker's pytest accepts as its cache
    space = {}
    exec(code, space)
    with pytest.raises(AssertionError) as failed:
        space["test_it"]()
    assert "where 2 = len([1, 2])" in str(failed.value)   # rewritten: the detailed message

    assert rewrite_once(run) == 0          # still valid: nothing done again
    module.write_text(SOURCE.format(n=2), encoding="utf-8")
    assert _read_pyc(module, pyc) is None  # stale for pytest too
    assert rewrite_once(run) == 1
    space = {}
    exec(_read_pyc(module, pyc), space)
    space["test_it"]()                     # the new source's code
