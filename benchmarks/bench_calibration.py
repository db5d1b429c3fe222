"""Benchmark: identification of 1,000 poses with the analytic Jacobian against the same
``scipy.optimize.least_squares`` with its finite-difference Jacobian (``'2-point'``).

The paper ("Geometric model of FANUC LR Mate 100iB considering the dimensional and generalized
coordinates errors") gives the error model; ``course_kin.analysis.calibration.identify`` fits it to
measurements. Because dq and dl enter only as q + dq and l + dl, the Jacobian of the residuals at
an estimate is the symbolic error Jacobian evaluated at (q + dq, l + dl): one evaluation instead of
the k + 1 = 11 residual evaluations of a forward difference per iteration.

One simulated campaign (hidden errors up to 0.5 deg and 0.8 mm, 1,000 random poses, 0.005 mm
noise, positions and orientations), then both variants, interleaved, ``--repeat`` times each;
the best time of each is kept and the ratio printed. In-process, after one warm-up call (the
derivation and compilation of the model are not counted). Exit status 1 if the two estimates
differ by more than 1e-4 (deg or mm) or the analytic one is not faster.

Usage::

    python benchmarks/bench_calibration.py [--poses 1000] [--repeat 5] [--positions-only]
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import numpy as np
import scipy

from course_kin.analysis.calibration import identify
from course_kin.analysis.campaign_design import simulate
from course_kin.analysis.campaigns import Measurements
from course_kin.robots.fanuc_lr_mate_100ib import SCHEME


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--positions-only", action="store_true")
    args = parser.parse_args(argv)

    rng = np.random.default_rng(2026)
    dq = np.deg2rad(rng.uniform(-0.5, 0.5, 5))
    dl = rng.uniform(-0.8, 0.8, 5)
    m = simulate(SCHEME, dq, dl, poses=args.poses, noise_mm=0.005, noise_deg=0.005,
                 orientation=True, seed=7)
    if args.positions_only:
        m = Measurements(m.q, m.position)
    start = time.perf_counter()
    identify(SCHEME, m)
    warm = time.perf_counter() - start

    best = {"analytic": np.inf, "2-point": np.inf}
    results = {}
    for _ in range(args.repeat):
        for kind in best:
            start = time.perf_counter()
            results[kind] = identify(SCHEME, m, jacobian=kind)
            best[kind] = min(best[kind], time.perf_counter() - start)

    print(f"course_kin calibration benchmark, {time.strftime('%Y-%m-%d %H:%M')}")
    print(f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__},"
          f" {platform.machine()}")
    print("load average " + " ".join(f"{v:.1f}" for v in os.getloadavg())
          + f"; OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}")
    what = "positions" if args.positions_only else "positions and orientations"
    print(f"{len(m)} poses ({what}), best of {args.repeat}; first call "
          f"(derivation + compilation + fit): {warm:.3f} s")
    for kind, seconds in best.items():
        r = results[kind]
        print(f"  jacobian={kind:<9} {1000 * seconds:8.1f} ms   residual evaluations "
              f"{r.solver['nfev']:>4}, jacobian evaluations {r.solver['njev']:>3}")
    ratio = best["2-point"] / best["analytic"]
    diff = float(np.max(np.abs(results["analytic"].estimate - results["2-point"].estimate)))
    print(f"finite differences / analytic: {ratio:.1f}x; largest difference of the estimates "
          f"{diff:.1e} (deg or mm)")
    return 0 if diff < 1e-4 and ratio > 1 else 1


if __name__ == "__main__":
    sys.exit(main())
