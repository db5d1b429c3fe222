"""Nominal against real: one pose evaluated with and without errors, for any robot's preset.

>>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
>>> case = preset_case(SCHEME, "paper")
>>> case.nominal[:3, 3].round(4).tolist()
[-347.4894, 347.4894, 794.2528]
>>> case.delta[:3, 3].round(4).tolist()
[0.7389, 3.4897, -2.8801]
>>> round(case.position_error_mm, 4)
4.5847
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from course_kin.model.scheme import KinematicScheme, check_scheme, preset_values
from course_kin.numeric.pose import pose_function
from course_kin.numeric.pose_error import orientation_error, position_error


@dataclass(frozen=True)
class PoseComparison:
    """The nominal and the real T_0_n of one pose, and what separates them.

    ``delta`` is nominal minus real, the paper's sign (dT60n = T60nn - T60nr). The error
    vectors point from nominal to real: ``position_error = p_real - p_nominal`` (mm) and the
    base-frame rotation vector ``orientation_error`` (radians,
    :mod:`course_kin.numeric.pose_error`). The
    properties ending ``_mm`` and ``_deg`` are what a person reads: the distance in mm, the rotation
    vector and its angle in degrees.
    """

    nominal: np.ndarray
    real: np.ndarray
    #: The number of the frame compared (``n_frames`` for the tool), when known: for labels.
    frame: int | None = None

    @property
    def delta(self) -> np.ndarray:
        """``nominal - real`` (the paper's dT60n)."""
        return self.nominal - self.real

    @property
    def position_error(self) -> np.ndarray:
        """``p_real - p_nominal``, mm."""
        return position_error(self.nominal, self.real)

    @property
    def position_error_mm(self) -> float:
        """Distance between the real and the nominal tool point, mm."""
        return float(np.linalg.norm(self.position_error))

    @property
    def orientation_error(self) -> np.ndarray:
        """Rotation vector from nominal to real orientation, radians, base frame."""
        return orientation_error(self.nominal, self.real)

    @property
    def orientation_error_vector_deg(self) -> np.ndarray:
        """The rotation vector :attr:`orientation_error` in degrees (axis times angle in deg)."""
        return np.rad2deg(self.orientation_error)

    @property
    def orientation_error_deg(self) -> float:
        """Angle between the real and the nominal orientation, degrees (a scalar)."""
        return float(np.rad2deg(np.linalg.norm(self.orientation_error)))


def compare(scheme: KinematicScheme, q, l=None, dq=None, dl=None) -> PoseComparison:  # noqa: E741
    """Evaluate the end-effector pose without and with errors (radians and mm).

    ``l`` defaults to the nominal lengths; the real lengths are ``l + dl``.

    >>> import numpy as np
    >>> from course_kin.robots.fanuc_lr_mate_100ib import SCHEME
    >>> c = compare(SCHEME, np.zeros(5), dl=[1.0, 0, 0, 0, 0])     # l0 one mm too long
    >>> (c.position_error + 0.0).round(12).tolist(), round(c.position_error_mm, 12)
    ([0.0, 0.0, 1.0], 1.0)
    >>> float(c.delta[2, 3].round(12))                 # nominal - real, the paper's sign
    -1.0
    """
    fk = pose_function(check_scheme(scheme))
    return PoseComparison(nominal=fk(q, l), real=fk(q, l, dq, dl), frame=scheme.n_frames)


def preset_case(scheme: KinematicScheme, name: str) -> PoseComparison:
    """The nominal and real pose of the preset ``name`` of ``scheme`` (its pose and errors).

    The preset's values are in the robot file's units (degrees or mm per joint kind); they are
    converted to radians and mm by :func:`course_kin.model.chain.preset_values`.
    """
    q, dq, dl = preset_values(check_scheme(scheme), name)
    return compare(scheme, q, scheme.nominal_lengths, dq, dl)


def paper_case() -> PoseComparison:
    """The paper's numeric example: the FANUC LR Mate 100iB at the program pose with the paper's
    dimensional and joint errors (the preset "paper" of its robot file).

    The robot is read only when this is called.

    >>> case = paper_case()
    >>> case.delta[:3, 3].round(4).tolist()        # the paper prints 0.7389, 3.4897, -2.8801
    [0.7389, 3.4897, -2.8801]
    """
    from course_kin.robots.fanuc_lr_mate_100ib import SCHEME

    return preset_case(SCHEME, "paper")
