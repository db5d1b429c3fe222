"""Monte Carlo tolerance analysis: what tolerance bands on the joints and lengths do to the tool.

Each of the k error parameters (``dq1..dq5`` in degrees, ``dl0..dl4`` in mm, the order of
``scheme.error_parameters``) is drawn independently:

- ``uniform`` (default): uniform in ``[-tol, +tol]``, standard deviation ``tol / sqrt(3)``;
- ``normal``: centred normal with ``sigma = tol / 3``, so that the band ``+-tol`` is the
  3-sigma band (99.7 % of the draws inside).

For every draw the exact model gives the position error ``|p_real - p_nominal|`` (mm) and the
orientation error, the angle of the rotation from the nominal to the real orientation (deg).
:func:`monte_carlo` reports their mean, standard deviation, 95th percentile and maximum. It works
in chunks (a few MB at a time) with one seeded generator (``numpy.random.default_rng(seed)``);
the draws are the same whatever the chunk size. Only the two norms of every sample are kept
(16 bytes a sample: 160 MB for 10^7 samples, plus one temporary copy for the percentile; about
330 MB peak for the whole ``course-kin`` process), so the 95th percentile is exact.

Beside it, :func:`linear_prediction` gives the first-order answer without sampling: the
covariance ``J S J^T`` of the pose error, with ``S`` the diagonal covariance of the errors and
``J`` the Jacobians of :mod:`course_kin.sensitivity`.

>>> import numpy as np
>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME, PAPER_POSE_DEG
>>> result = monte_carlo(SCHEME, np.deg2rad(PAPER_POSE_DEG), tol_dq_deg=0.1, tol_dl_mm=0.1,
...                      samples=20_000, seed=1)
>>> result.samples, round(result.position.mean, 2), round(result.position.p95, 2)
(20000, 0.84, 1.51)
>>> round(result.linear.position_rms, 2), round(result.position.rms, 2)
(0.91, 0.91)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import product

import numpy as np

from course_kin._validate import real_array, real_scalar
from course_kin.chain import KinematicScheme
from course_kin.measures import orientation_error_norm_deg, position_error_norm

DISTRIBUTIONS = ("uniform", "normal")
#: For the normal distribution the tolerance is this many standard deviations.
NORMAL_SIGMAS = 3.0
#: Samples per chunk: small enough to stay in cache-friendly, reused buffers.
CHUNK_SIZE = 1 << 15


def tolerances(scheme: KinematicScheme, tol_dq_deg, tol_dl_mm) -> np.ndarray:
    """The half-widths of the tolerance bands in Jacobian order (degrees, mm).

    Each of ``tol_dq_deg`` and ``tol_dl_mm`` is one number for all, or one per parameter;
    all must be finite and non-negative.

    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> tolerances(SCHEME, 0.1, [0.1, 0.2, 0.3, 0.4, 0.5]).tolist()
    [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.2, 0.3, 0.4, 0.5]
    >>> tolerances(SCHEME, -0.1, 0.1)
    Traceback (most recent call last):
    ...
    ValueError: tol_dq_deg: expected non-negative tolerances, got -0.1
    """
    parts = []
    for name, value, count in (("tol_dq_deg", tol_dq_deg, len(scheme.dq)),
                               ("tol_dl_mm", tol_dl_mm, len(scheme.dl))):
        if np.ndim(value) == 0:
            arr = np.full(count, real_scalar(value, name))
        else:
            arr = real_array(value, (count,), name)
            if arr.ndim != 1:
                raise ValueError(f"{name}: expected one number or {count}, got shape {arr.shape}")
        if np.any(arr < 0):
            bad = ", ".join(f"{v:g}" for v in np.unique(arr[arr < 0]))
            raise ValueError(f"{name}: expected non-negative tolerances, got {bad}")
        parts.append(arr)
    return np.concatenate(parts)


def _distribution(distribution: str) -> str:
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
    divisor = math.sqrt(3.0) if _distribution(distribution) == "uniform" else NORMAL_SIGMAS
    return tol / divisor


#: The largest Monte Carlo run accepted: two float64 norms per sample are kept (for an exact
#: p95), so 10^8 samples hold 1.6 GB; beyond that a laptop would run out of memory.
MAX_SAMPLES = 100_000_000


def sample_errors(rng: np.random.Generator, samples: int, tol, distribution: str = "uniform"):
    """Draw ``samples`` error vectors (rows, degrees and mm) within the bands ``tol``.

    Successive calls continue the generator's stream, so drawing in chunks gives the same rows
    as one draw.

    >>> rng = np.random.default_rng(0)
    >>> errors = sample_errors(rng, 1000, [0.5, 2.0])
    >>> errors.shape, bool(np.all(np.abs(errors) <= [0.5, 2.0]))
    ((1000, 2), True)
    """
    tol = np.asarray(tol, dtype=float)
    if _distribution(distribution) == "uniform":
        u = rng.random((samples, tol.size))
        u *= 2.0
        u -= 1.0
    else:
        u = rng.standard_normal((samples, tol.size))
        u *= 1.0 / NORMAL_SIGMAS
    u *= tol
    return u


@dataclass(frozen=True)
class Statistics:
    """Mean, standard deviation, 95th percentile and maximum of a set of error norms."""

    mean: float
    std: float
    p95: float
    max: float
    rms: float

    @classmethod
    def of(cls, values) -> Statistics:
        """The statistics of a 1-D array of values.

        >>> Statistics.of(np.arange(101.0)).as_dict()
        {'mean': 50.0, 'std': 29.154759474226502, 'p95': 95.0, 'max': 100.0}
        """
        v = np.asarray(values, dtype=float)
        mean = float(v.mean())
        rms = float(np.sqrt(np.dot(v, v) / v.size))      # no temporary array
        return cls(mean=mean, std=float(v.std()), p95=float(np.percentile(v, 95)),
                   max=float(v.max()), rms=rms)

    def as_dict(self) -> dict:
        """``{"mean", "std", "p95", "max"}`` as plain floats."""
        return {"mean": self.mean, "std": self.std, "p95": self.p95, "max": self.max}


@dataclass(frozen=True)
class LinearPrediction:
    """The first-order prediction of the pose error for independent errors.

    ``position_covariance`` (mm^2) and ``orientation_covariance`` (deg^2) are ``J S J^T``;
    ``*_rms`` the predicted root mean square of the norms (square root of the trace);
    ``*_worst`` the largest linear norm over the corners of the tolerance box (the bound for the
    uniform bands; for the normal distribution the corners are the 3-sigma points).
    """

    position_covariance: np.ndarray
    orientation_covariance: np.ndarray
    position_rms: float
    orientation_rms: float
    position_worst: float
    orientation_worst: float

    def as_dict(self) -> dict:
        """Plain lists and floats (JSON-ready)."""
        return {
            "position_covariance_mm2": self.position_covariance.tolist(),
            "orientation_covariance_deg2": self.orientation_covariance.tolist(),
            "position_rms_mm": self.position_rms,
            "orientation_rms_deg": self.orientation_rms,
            "position_worst_case_mm": self.position_worst,
            "orientation_worst_case_deg": self.orientation_worst,
        }


def _corner_worst(J: np.ndarray, tol: np.ndarray) -> float:
    """max |J v| over the corners v of the box |v_k| <= tol_k (a convex maximum)."""
    active = np.flatnonzero((tol > 0) & np.any(J != 0, axis=0))
    if active.size == 0:
        return 0.0
    signs = np.array(list(product((-1.0, 1.0), repeat=active.size)))
    corners = signs * tol[active]
    return float(np.max(np.linalg.norm(corners @ J[:, active].T, axis=1)))


def linear_prediction(scheme: KinematicScheme, q, tol, distribution: str = "uniform",
                      l=None) -> LinearPrediction:  # noqa: E741
    """First-order covariance ``J S J^T`` of the pose error at joint values ``q`` (radians).

    ``tol`` in Jacobian order (see :func:`tolerances`); ``S = diag(sigma^2)`` with the sigmas of
    :func:`standard_deviations`.
    """
    from course_kin.sensitivity import error_jacobians

    Jp, Jw = error_jacobians(scheme, q, l)
    if Jp.ndim != 2:
        raise ValueError("linear_prediction: expected one pose q of shape (n,)")
    tol = real_array(tol, (Jp.shape[1],), "tol")
    var = standard_deviations(tol, distribution) ** 2
    Cp = (Jp * var) @ Jp.T
    Cw = (Jw * var) @ Jw.T
    return LinearPrediction(
        position_covariance=Cp,
        orientation_covariance=Cw,
        position_rms=float(np.sqrt(np.trace(Cp))),
        orientation_rms=float(np.sqrt(np.trace(Cw))),
        position_worst=_corner_worst(Jp, tol),
        orientation_worst=_corner_worst(Jw, tol),
    )


def _norms(fk, q, l, nominal, errors, n):  # noqa: E741
    """Position (mm) and orientation (deg) error norms of a chunk of error rows (deg, mm)."""
    T = fk(q, l, np.deg2rad(errors[:, :n]), errors[:, n:])
    return position_error_norm(nominal, T), orientation_error_norm_deg(nominal, T)


@dataclass(frozen=True)
class ToleranceResult:
    """The outcome of :func:`monte_carlo`: statistics of the error norms and the linear
    prediction. ``position_norms`` (mm) and ``orientation_norms`` (deg) hold every sample."""

    samples: int
    distribution: str
    seed: int | None
    tolerances: np.ndarray
    position: Statistics
    orientation: Statistics
    linear: LinearPrediction
    position_norms: np.ndarray = field(repr=False)
    orientation_norms: np.ndarray = field(repr=False)

    def as_dict(self) -> dict:
        """The JSON-ready summary (without the per-sample norms)."""
        return {
            "samples": self.samples,
            "distribution": self.distribution,
            "seed": self.seed,
            "position_error_mm": self.position.as_dict(),
            "orientation_error_deg": self.orientation.as_dict(),
            "linear_prediction": self.linear.as_dict(),
        }


def monte_carlo(scheme: KinematicScheme, q, tol_dq_deg, tol_dl_mm, *, l=None,  # noqa: E741
                samples: int = 100_000, seed: int | None = 0, distribution: str = "uniform",
                chunk_size: int = CHUNK_SIZE) -> ToleranceResult:
    """Monte Carlo of the pose error at joint values ``q`` (radians) for tolerance bands.

    ``tol_dq_deg`` (degrees) and ``tol_dl_mm`` (mm): one number for all joints / lengths or one
    per parameter. ``samples`` draws, seeded by ``seed`` (``None``: fresh entropy), from
    ``distribution`` ("uniform" in +-tol, or "normal" with sigma = tol/3), evaluated
    ``chunk_size`` at a time with the exact model.
    """
    from course_kin.numeric import pose_function

    if not isinstance(scheme, KinematicScheme):
        raise TypeError(f"scheme: expected a KinematicScheme, got {type(scheme).__name__}")
    for name, value in (("samples", samples), ("chunk_size", chunk_size)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
            raise ValueError(f"{name}: expected a positive integer, got {value!r}")
    if samples > MAX_SAMPLES:
        raise ValueError(
            f"samples: expected at most {MAX_SAMPLES:.0e} (16 bytes are kept per sample), "
            f"got {samples}"
        )
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int | np.integer)
                             or seed < 0):
        raise ValueError(f"seed: expected a non-negative integer or None, got {seed!r}")
    distribution = _distribution(distribution)
    tol = tolerances(scheme, tol_dq_deg, tol_dl_mm)
    n, m = scheme.n_joints, len(scheme.lengths)
    q = real_array(q, (n,), "q")
    l = real_array(scheme.nominal_lengths if l is None else l, (m,), "l")  # noqa: E741
    if q.ndim != 1 or l.ndim != 1:
        raise ValueError("monte_carlo: expected one pose (q of shape (n,), l of shape (m,))")
    linear = linear_prediction(scheme, q, tol, distribution, l)

    # the nominal pose from the same compiled model with zero errors (no second derivation)
    nominal = pose_function(scheme)(q, l, np.zeros(n), np.zeros(m))
    fk = pose_function(scheme)
    rng = np.random.default_rng(seed)
    position = np.empty(samples)
    orientation = np.empty(samples)
    for start in range(0, samples, chunk_size):
        stop = min(start + chunk_size, samples)
        errors = sample_errors(rng, stop - start, tol, distribution)
        position[start:stop], orientation[start:stop] = _norms(fk, q, l, nominal, errors, n)
    return ToleranceResult(
        samples=samples, distribution=distribution, seed=None if seed is None else int(seed),
        tolerances=tol, position=Statistics.of(position), orientation=Statistics.of(orientation),
        linear=linear, position_norms=position, orientation_norms=orientation,
    )


def tightening_gains(scheme: KinematicScheme, q, tol, distribution: str = "uniform",
                     l=None, factor: float = 0.5) -> list[dict]:  # noqa: E741
    """Which tolerance to tighten first: the linear RMS position and orientation errors when
    each band alone is multiplied by ``factor``, best (lowest position RMS) first.

    >>> import numpy as np
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME, PAPER_POSE_DEG
    >>> tol = tolerances(SCHEME, 0.05, 0.1)
    >>> tightening_gains(SCHEME, np.deg2rad(PAPER_POSE_DEG), tol)[0]["name"]
    'dq2'
    """
    from course_kin.sensitivity import parameter_names

    tol = real_array(tol, (len(scheme.error_parameters),), "tol")
    rows = []
    for k, name in enumerate(parameter_names(scheme)):
        t = tol.copy()
        t[k] *= factor
        pred = linear_prediction(scheme, q, t, distribution, l)
        rows.append({"name": name, "position_rms": pred.position_rms,
                     "orientation_rms": pred.orientation_rms})
    return sorted(rows, key=lambda r: (round(r["position_rms"], 12), r["orientation_rms"]))
