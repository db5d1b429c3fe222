"""pytest's assertion rewriting, done once per run instead of once per xdist worker.

pytest rewrites the ``assert`` statements of every test module it imports (the rewritten code
gives the detailed failure messages) and caches the result in ``__pycache__`` as a checked-hash
pyc, *unless* ``PYTHONDONTWRITEBYTECODE`` is set, as it is on the machines that run this suite:
then every process rewrites every module again, and ``pytest -n 2`` has each worker rewrite the
80-odd test modules, about 3 s of CPU each, on every run. :func:`rewrite_once`, called by the
controller before its workers start (``tests/conftest.py``), writes the cache files that pytest
itself would write; a worker finds them valid (same source hash) and reads them. A module whose
source changed is rewritten anew, by the controller, once.

It writes only pytest's own cache files (``tests/__pycache__/*-pytest-*.pyc``, git-ignored), the
ones pytest writes wherever bytecode may be written. Anything unexpected (another pytest whose
internals moved, a read-only folder) leaves the cache as it is: each worker then rewrites, as
before; nothing fails for it.
"""

from __future__ import annotations

import fnmatch
import importlib.util
import marshal
import os
from pathlib import Path

#: PEP 552: a hash-based pyc whose hash is always checked, as pytest writes and reads them.
FLAGS = b"\x03\x00\x00\x00"


def _test_files(config) -> list[Path]:
    """The test modules (and conftest files) under the run's arguments, less ``--ignore``."""
    here = Path(config.invocation_params.dir)
    ignored = [(here / p).resolve() for p in config.getoption("ignore") or ()]
    patterns = config.getini("python_files")
    found = []
    for arg in config.args:
        path = (here / str(arg).split("::")[0]).resolve()
        candidates = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        for file in candidates:
            if file.suffix != ".py" or any(file.is_relative_to(i) for i in ignored):
                continue
            if file.name == "conftest.py" or any(fnmatch.fnmatch(file.name, p) for p in patterns):
                found.append(file)
    return found


def _write_pyc(pyc: Path, source_hash: bytes, code) -> None:
    """The checked-hash pyc pytest writes (PEP 552: flags 0b11), written atomically."""
    pyc.parent.mkdir(parents=True, exist_ok=True)
    partial = pyc.with_name(f"{pyc.name}.{os.getpid()}")
    with open(partial, "wb") as f:
        f.write(importlib.util.MAGIC_NUMBER + FLAGS + source_hash[:8])
        f.write(marshal.dumps(code))
    os.replace(partial, pyc)


def rewrite_once(config) -> int:
    """Rewrite and cache the run's test modules whose cache is missing or stale; how many."""
    try:
        from _pytest.assertion.rewrite import PYC_TAIL, get_cache_dir, rewrite_asserts
    except ImportError:
        return 0
    import ast

    done = 0
    for file in _test_files(config):
        pyc = get_cache_dir(file) / (file.name[:-3] + PYC_TAIL)
        try:
            source = file.read_bytes()
        except OSError:
            continue
        source_hash = importlib.util.source_hash(source)
        try:
            with open(pyc, "rb") as f:
                if f.read(16) == importlib.util.MAGIC_NUMBER + FLAGS + source_hash[:8]:
                    continue
        except OSError:
            pass
        try:
            tree = ast.parse(source, filename=str(file))
            rewrite_asserts(tree, source, str(file), config)
            _write_pyc(pyc, source_hash, compile(tree, str(file), "exec", dont_inherit=True))
            done += 1
        except (OSError, SyntaxError, TypeError, ValueError):
            continue   # pytest reports a broken module itself, when a worker imports it
    return done
