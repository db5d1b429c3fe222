"""The paper's and the complete error model on a real campaign: the Meca500 of the public
Kalibrot fork (github.com/hanbyeolyoonucla/Kalibrot, RealRobotsData/MECA500/"Robot
calibration-Calibration.csv": 80 tracker positions, joints in deg, positions in mm), beside an
independent complete fit by scipy (the numpy model of tests/test_calibration_complete.py).

The data has no licence that allows copying it: it is not in this repository. Fetch the
repository and pass the CSV's path:

    python benchmarks/meca500_complete.py PATH/TO/Robot\\ calibration-Calibration.csv

Every fourth pose (3, 7, ...; 20) is kept for validation, the other 60 are fitted, with the
measuring frame and the reflector (positions only). The robot: the standard DH table of the
fork's tests/Calibration_Meca.m, in mm (written below as a robot file).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

HERE = Path(__file__).resolve().parent
ROBOT = """name = "Meca500"
source = "standard DH of tests/Calibration_Meca.m in hanbyeolyoonucla/Kalibrot, in mm"
lengths = { d1 = 135.0, a2 = 135.0, a3 = 38.0, d4 = 120.0, d6 = 70.0 }
convention = "standard"
""" + "".join(
    f'\n[[dh]]\njoint = "revolute"\ntheta = {t}\nd = {d}\na = {a}\nalpha = {al}\n'
    for t, d, a, al in ((0, '"d1"', 0, -90), (-90, 0, '"a2"', 0), (0, 0, '"a3"', -90),
                        (-180, '"d4"', 0, -90), (-180, 0, 0, -90), (-180, '"d6"', 0, 0)))


def _split(path):
    rows = [r for r in Path(path).read_text().split() if r]
    head = "q1,q2,q3,q4,q5,q6,x,y,z\n"
    keep = [",".join(r.split(",")[:9]) for r in rows]
    return (head + "\n".join(r for i, r in enumerate(keep) if i % 4 != 3) + "\n",
            head + "\n".join(r for i, r in enumerate(keep) if i % 4 == 3) + "\n")


def _scipy_complete(tests, scheme, names, fit, fresh, start):
    """Every named error, the frame and the reflector by scipy from the package's registered
    start: (fit RMS, validation RMS), mm."""
    k = len(names)

    def points(x, q):
        R = Rotation.from_rotvec(x[k:k + 3]).as_matrix()
        return tests.measured(scheme, q, dict(zip(names, x[:k], strict=True)), R,
                              x[k + 3:k + 6], x[k + 6:])

    R0, t0, u0 = start
    x0 = np.concatenate([np.zeros(k), Rotation.from_matrix(R0).as_rotvec(), t0, u0])
    out = least_squares(lambda x: (points(x, fit.q) - fit.position).ravel(), x0,
                        method="trf", x_scale="jac", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    return (tests._rms(out.fun.reshape(-1, 3)),
            tests._rms(points(out.x, fresh.q) - fresh.position))


def main(path):
    sys.path.insert(0, str(HERE.parent / "tests"))
    import test_calibration_complete as tests
    from course_kin import load_robot
    from course_kin.analysis.calibration import identify, read_measurements, validate

    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        (folder / "meca500.toml").write_text(ROBOT)
        fit_text, val_text = _split(path)
        (folder / "fit.csv").write_text(fit_text)
        (folder / "val.csv").write_text(val_text)
        scheme = load_robot(folder / "meca500.toml")
        fit = read_measurements(folder / "fit.csv", scheme)
        fresh = read_measurements(folder / "val.csv", scheme)
    print(f"{len(fit)} poses fitted, {len(fresh)} validation poses")
    for model in ("paper", "complete"):
        r = identify(scheme, fit, base=True, tool=True, model=model)
        v = validate(scheme, r, fresh)
        print(f"--model {model:8s}: fit {r.rms_after:.6f} mm, validation {v['rms_mm']:.6f} mm "
              f"(before {v['before']['rms_mm']:.4f}), rank {r.identifiability.rank} of "
              f"{len(r.identifiability.parameters)}")
    rms, val = _scipy_complete(tests, scheme, list(r.parameters), fit, fresh,
                               (r.registered_base_rotation, r.registered_base_translation,
                                r.registered_tool_offset))
    print(f"scipy complete  : fit {rms:.6f} mm, validation {val:.6f} mm")


if __name__ == "__main__":
    main(sys.argv[1])
