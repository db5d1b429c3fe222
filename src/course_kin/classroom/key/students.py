"""A student's numbers: the seed (``$COURSE_KIN_SEED`` or ``student.toml``) and the pose and
errors drawn from it; the paper's numbers without a seed.

>>> student_numbers(None)["q_deg"]
(45.0, 12.0, 22.5, -15.0, 90.0)
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path

import numpy as np

from course_kin.robots.fanuc_lr_mate_100ib import PAPER_DL_MM, PAPER_DQ_DEG, PAPER_POSE_DEG

SEED_ENV = "COURSE_KIN_SEED"


class SeedError(ValueError):
    """A seed that is not a non-negative integer; the message names where it came from."""


def _valid_seed(value, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise SeedError(f"the seed in {where} must be a whole number >= 0, like 1234; got "
                        f"{value!r}. Ask your instructor for your seed (or remove it to work "
                        "with the paper's numbers)")
    return value


def seed(folder: str | os.PathLike | None = None) -> int | None:
    """The student's seed: ``$COURSE_KIN_SEED``, else ``student.toml`` in ``folder`` (default
    the working folder), else None (the paper's numbers).

    A seed that is not a whole number >= 0 raises :class:`SeedError`, whose one-line message
    names where it came from (the variable, or the file's path).
    """
    text = os.environ.get(SEED_ENV, "").strip()
    if text:
        try:
            value = int(text, 10)
        except ValueError:
            value = text
        return _valid_seed(value, f"the environment variable {SEED_ENV}")
    path = Path(folder or ".") / "student.toml"
    if path.is_file():
        where = f"{path.resolve()}"
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
            raise SeedError(f"{where} could not be read as TOML ({exc}); it should hold one "
                            "line: seed = 1234") from None
        if "seed" not in data:
            raise SeedError(f"{where} has no seed; it should hold one line: seed = 1234")
        return _valid_seed(data["seed"], where)
    return None


def student_numbers(seed: int | None) -> dict[str, tuple[float, ...]]:
    """A student's pose (deg) and errors (deg, mm); the paper's for ``seed=None``.

    The pose moves each joint of the paper's by up to 20 degrees (0.5 degree steps); the errors
    keep the paper's sizes' order (0.01 to 0.5 degree, 0.05 to 0.25 mm) with random signs.
    """
    if seed is None:
        return {"q_deg": tuple(PAPER_POSE_DEG), "dq_deg": tuple(PAPER_DQ_DEG),
                "dl_mm": tuple(PAPER_DL_MM)}
    rng = np.random.default_rng([20190301, int(seed)])
    q = np.round((np.array(PAPER_POSE_DEG) + rng.uniform(-20, 20, 5)) * 2) / 2
    dq = np.round(rng.uniform(0.01, 0.5, 5) * rng.choice([-1, 1], 5), 3)
    dl = np.round(rng.uniform(0.05, 0.25, 5) * rng.choice([-1, 1], 5), 3)
    return {"q_deg": tuple(float(x) for x in q), "dq_deg": tuple(float(x) for x in dq),
            "dl_mm": tuple(float(x) for x in dl)}
