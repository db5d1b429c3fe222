"""Monte Carlo tolerance analysis: what tolerance bands on the joints and lengths do to the tool.

Units: radians and mm, like the whole package. Each of the k error parameters (``dq1..dqn`` in
radians for a revolute joint or mm for a prismatic one, ``dl0..`` in mm, the order of
``scheme.error_parameters``) is drawn independently:

- ``uniform`` (default): uniform in ``[-tol, +tol]``, standard deviation ``tol / sqrt(3)``;
- ``normal``: centred normal with ``sigma = tol / 3``, so that the band ``+-tol`` is the
  3-sigma band (99.7 % of the draws inside).

For every draw the exact model gives the position error ``|p_real - p_nominal|`` (mm) and the
orientation error, the angle of the rotation from the nominal to the real orientation (rad),
both from :func:`course_kin.numeric.pose_error.error_norms`. :func:`monte_carlo` reports their mean,
standard deviation, 95th percentile, maximum and root mean square. It works in chunks with one
seeded generator (``numpy.random.default_rng(seed)``); the draws are the same whatever the chunk
size. Only the two norms of every sample are kept (16 bytes a sample: 160 MB for 10^7 samples,
plus one temporary copy for the percentile), so the 95th percentile is exact.

The first-order prediction (no sampling, ``J S J^T``) is a separate call,
:func:`course_kin.analysis.linear_tolerance.linear_prediction`;
:func:`course_kin.analysis.linear_tolerance.analyse`
runs both, as the command line does. This module derives no Jacobian.

>>> import numpy as np
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> result = monte_carlo(SCHEME, np.zeros(5), tol_dq=[0.001, 0, 0, 0, 0], tol_dl=0.0,
...                      samples=1000, seed=1)
>>> # only q1 errs, uniform in +-1 mrad, on a 595 mm lever: |dp| = 595 |dq1| <= 0.595 mm
>>> result.samples, bool(result.position.max <= 0.595), bool(result.position.max > 0.59)
(1000, True, True)
>>> # and the tool turns by |dq1| about z: the angles lie in [0, 0.001] rad
>>> bool(0.00099 < result.orientation.max <= 0.001)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from course_kin._validate import real_array
from course_kin.model.scheme import KinematicScheme, check_scheme, lengths_or_nominal
from course_kin.numeric.pose_error import error_norms_operator, trusted_error_norms

DISTRIBUTIONS = ("uniform", "normal")
#: For the normal distribution the tolerance is this many standard deviations.
NORMAL_SIGMAS = 3.0
#: Samples per chunk: small enough to stay in cache-friendly, reused buffers.
CHUNK_SIZE = 1 << 15


def tolerances(scheme: KinematicScheme, tol_dq, tol_dl) -> np.ndarray:
    """The half-widths of the tolerance bands in Jacobian order (radians, mm).

    Each of ``tol_dq`` (radians for a revolute joint, mm for a prismatic one) and ``tol_dl``
    (mm) is one number for all, or one per parameter; all must be finite and non-negative real
    numbers.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> tolerances(SCHEME, 0.001, [0.1, 0.2, 0.3, 0.4, 0.5]).tolist()
    [0.001, 0.001, 0.001, 0.001, 0.001, 0.1, 0.2, 0.3, 0.4, 0.5]
    >>> tolerances(SCHEME, -0.1, 0.1)
    Traceback (most recent call last):
    ...
    ValueError: tol_dq: expected non-negative tolerances, got -0.1
    """
    return _tolerances(check_scheme(scheme), tol_dq, tol_dl)


def _tolerances(scheme: KinematicScheme, tol_dq, tol_dl) -> np.ndarray:
    parts = []
    for name, value, count in (("tol_dq", tol_dq, scheme.n_joints),
                               ("tol_dl", tol_dl, len(scheme.lengths))):
        arr = real_array(value, (), name)      # refuses sympy, text, NaN and infinity
        if arr.ndim == 0:
            arr = np.full(count, float(arr))
        elif arr.shape != (count,):
            raise ValueError(f"{name}: expected one number or {count}, got shape {arr.shape}")
        if np.any(arr < 0):
            bad = ", ".join(f"{v:g}" for v in np.unique(arr[arr < 0]))
            raise ValueError(f"{name}: expected non-negative tolerances, got {bad}")
        parts.append(arr)
    return np.concatenate(parts)


def checked_distribution(distribution: str) -> str:
    """``distribution`` if it is one of :data:`DISTRIBUTIONS`, else a one-line ValueError.

    >>> checked_distribution("normal")
    'normal'
    """
    if distribution not in DISTRIBUTIONS:
        raise ValueError(f"distribution: expected one of {', '.join(DISTRIBUTIONS)}, "
                         f"got {distribution!r}")
    return distribution


def standard_deviations(tol, distribution: str = "uniform") -> np.ndarray:
    """The standard deviation of each error: ``tol / sqrt(3)`` (uniform) or ``tol / 3`` (normal).

    >>> standard_deviations([3.0], "normal").tolist()
    [1.0]
    """
    tol = real_array(tol, (len(np.atleast_1d(tol)),), "tol")
    divisor = math.sqrt(3.0) if checked_distribution(distribution) == "uniform" else NORMAL_SIGMAS
    return tol / divisor


#: The largest Monte Carlo run accepted: two float64 norms per sample are kept (for an exact
#: p95), so 10^8 samples hold 1.6 GB; beyond that a laptop would run out of memory.
MAX_SAMPLES = 100_000_000


def sample_errors(rng: np.random.Generator, samples: int, tol, distribution: str = "uniform",
                  out: np.ndarray | None = None):
    """Draw ``samples`` error vectors (rows, in the units of ``tol``: radians and mm) within the
    bands ``tol``.

    Successive calls continue the generator's stream, so drawing in chunks gives the same rows
    as one draw. ``out`` (shape (samples, k)) is filled and returned instead of a new array.

    >>> rng = np.random.default_rng(0)
    >>> errors = sample_errors(rng, 1000, [0.5, 2.0])
    >>> errors.shape, bool(np.all(np.abs(errors) <= [0.5, 2.0]))
    ((1000, 2), True)
    """
    tol = np.asarray(tol, dtype=float)
    shape = (samples, tol.size)
    u = np.empty(shape) if out is None else out
    if checked_distribution(distribution) == "uniform":
        rng.random(out=u)
        u *= 2.0
        u -= 1.0
    else:
        rng.standard_normal(out=u)
        u *= 1.0 / NORMAL_SIGMAS
    u *= tol
    return u


@dataclass(frozen=True)
class Statistics:
    """Mean, standard deviation, 95th percentile, maximum and root mean square of error norms."""

    mean: float
    std: float
    p95: float
    max: float
    rms: float

    @classmethod
    def of(cls, values) -> Statistics:
        """The statistics of a 1-D array of values; ValueError if any of them is not finite.

        >>> Statistics.of(np.arange(101.0)).as_dict()["p95"]       # the 95th of 0, 1, .., 100
        95.0
        >>> round(Statistics.of([3.0, 4.0]).rms ** 2, 12)            # (9 + 16) / 2
        12.5
        """
        v = np.asarray(values, dtype=float)
        with np.errstate(all="ignore"):
            mean = float(v.mean())
            rms = float(np.sqrt(np.dot(v, v) / v.size))      # no temporary array
            std = float(v.std())
            stats = cls(mean=mean, std=std, p95=float(np.percentile(v, 95)),
                        max=float(v.max()), rms=rms)
        if not all(math.isfinite(x) for x in (mean, rms, std, stats.max)):
            raise ValueError("statistics: expected finite values, got an overflow (inf or NaN): "
                             "are the tolerances far too large?")
        return stats

    def scaled(self, factor: float) -> Statistics:
        """The same statistics of ``factor`` times the values (e.g. ``180 / pi``: rad -> deg)."""
        return Statistics(mean=self.mean * factor, std=self.std * factor, p95=self.p95 * factor,
                          max=self.max * factor, rms=self.rms * factor)

    def as_dict(self) -> dict:
        """``{"mean", "std", "p95", "max", "rms"}`` as plain floats."""
        return {"mean": self.mean, "std": self.std, "p95": self.p95, "max": self.max,
                "rms": self.rms}


@dataclass(frozen=True)
class ToleranceResult:
    """The outcome of :func:`monte_carlo`: statistics of the error norms.

    ``tolerances`` (rad, mm) as drawn; ``position`` (mm) and ``orientation`` (rad) the
    statistics, ``orientation_deg`` the latter in degrees; ``position_norms`` (mm) and
    ``orientation_norms`` (rad) hold every sample.
    """

    samples: int
    distribution: str
    seed: int | None
    tolerances: np.ndarray
    position: Statistics
    orientation: Statistics
    position_norms: np.ndarray = field(repr=False)
    orientation_norms: np.ndarray = field(repr=False)

    @property
    def orientation_deg(self) -> Statistics:
        """The orientation statistics in degrees."""
        return self.orientation.scaled(180.0 / math.pi)

    def as_dict(self) -> dict:
        """The JSON-ready summary (without the per-sample norms), at the edge: the keys
        ``position_error_mm`` (mm) and ``orientation_error_deg`` (degrees)."""
        return {
            "samples": self.samples,
            "distribution": self.distribution,
            "seed": self.seed,
            "position_error_mm": self.position.as_dict(),
            "orientation_error_deg": self.orientation_deg.as_dict(),
        }


def _check_count(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ValueError(f"{name}: expected a positive integer, got {value!r}")
    return int(value)


def monte_carlo(scheme: KinematicScheme, q, tol_dq, tol_dl, *, l=None,  # noqa: E741
                samples: int = 100_000, seed: int | None = 0, distribution: str = "uniform",
                chunk_size: int = CHUNK_SIZE) -> ToleranceResult:
    """Monte Carlo of the pose error at joint values ``q`` (radians or mm) for tolerance bands.

    ``tol_dq`` (radians for a revolute joint, mm for a prismatic one) and ``tol_dl`` (mm): one
    number for all joints / lengths or one per parameter (see :func:`tolerances`). ``samples``
    draws, seeded by ``seed`` (``None``: fresh entropy), from ``distribution`` ("uniform" in
    +-tol, or "normal" with sigma = tol/3), evaluated ``chunk_size`` at a time with the exact
    model. Refuses (ValueError) a run whose errors are not finite numbers (an overflow from
    absurd tolerances).
    """
    return trusted_monte_carlo(*monte_carlo_arguments(scheme, q, tol_dq, tol_dl, l, samples,
                                                      seed, distribution, chunk_size))


def monte_carlo_arguments(scheme, q, tol_dq, tol_dl, l, samples, seed, distribution,  # noqa: E741
                          chunk_size=CHUNK_SIZE) -> tuple:
    """The arguments of :func:`monte_carlo`, each checked once (one-line errors), in the order
    of :func:`trusted_monte_carlo`: ``(scheme, q, l, tol, samples, seed, distribution,
    chunk_size)``."""
    check_scheme(scheme)
    samples, chunk_size = _check_count("samples", samples), _check_count("chunk_size", chunk_size)
    if samples > MAX_SAMPLES:
        raise ValueError(
            f"samples: expected at most {MAX_SAMPLES:.0e} (16 bytes are kept per sample), "
            f"got {samples}"
        )
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int | np.integer)
                             or seed < 0):
        raise ValueError(f"seed: expected a non-negative integer or None, got {seed!r}")
    distribution = checked_distribution(distribution)
    tol = _tolerances(scheme, tol_dq, tol_dl)
    q = real_array(q, (scheme.n_joints,), "q")
    l = lengths_or_nominal(scheme, l)  # noqa: E741
    if q.ndim != 1 or l.ndim != 1:
        raise ValueError("monte_carlo: expected one pose (q of shape (n,), l of shape (m,))")
    return scheme, q, l, tol, samples, seed, distribution, chunk_size


def trusted_monte_carlo(scheme: KinematicScheme, q: np.ndarray, l: np.ndarray,  # noqa: E741
                        tol: np.ndarray, samples: int, seed: int | None, distribution: str,
                        chunk_size: int = CHUNK_SIZE) -> ToleranceResult:
    """:func:`monte_carlo` for callers that checked every argument already (``q`` (n,), ``l``
    (m,), ``tol`` (k,) float64 arrays, radians and mm): nothing is checked again, down to the
    pose code (:func:`course_kin.numeric.pose.trusted_pose_function`)."""
    from course_kin.numeric.pose import trusted_pose_function

    n = scheme.n_joints
    fk = trusted_pose_function(scheme)
    k = tol.size
    # the nominal pose from the same compiled model with zero errors (no second derivation)
    operator = error_norms_operator(fk(q, l, np.zeros(n), np.zeros(k - n)))
    rng = np.random.default_rng(seed)
    position = np.empty(samples)
    orientation = np.empty(samples)
    buffer = np.empty((min(chunk_size, samples), k))
    with np.errstate(over="ignore", invalid="ignore"):
        for start in range(0, samples, chunk_size):
            stop = min(start + chunk_size, samples)
            errors = sample_errors(rng, stop - start, tol, distribution, out=buffer[:stop - start])
            T = fk(q, l, errors[:, :n], errors[:, n:])
            position[start:stop], orientation[start:stop] = trusted_error_norms(operator, T)
    for what, values in (("position", position), ("orientation", orientation)):
        if not np.all(np.isfinite(values)):
            raise ValueError(f"monte_carlo: expected finite {what} errors, got inf or NaN "
                             "(an overflow: the tolerances are far too large)")
    return ToleranceResult(
        samples=samples, distribution=distribution, seed=None if seed is None else int(seed),
        tolerances=tol, position=Statistics.of(position), orientation=Statistics.of(orientation),
        position_norms=position, orientation_norms=orientation,
    )
