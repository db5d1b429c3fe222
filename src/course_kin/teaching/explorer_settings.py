"""What the explorer starts from: slider ranges, the default robot, its reach and its presets.

The explorer (:mod:`course_kin.teaching.widgets`) builds its sliders from these.
"""

from __future__ import annotations

import math

from course_kin.model.scheme import KinematicScheme, check_scheme

#: Slider ranges: (min, max, step, readout format) for revolute joints (deg), joint errors (deg
#: or mm), length errors (mm) and the magnification factor. A prismatic joint's slider spans
#: the robot's reach (:func:`reach_mm`) in 1 mm steps.
JOINT_RANGE = (-180.0, 180.0, 0.5, ".1f")
JOINT_ERROR_RANGE = (-1.0, 1.0, 0.001, ".3f")
LENGTH_ERROR_RANGE = (-1.0, 1.0, 0.001, ".3f")
MAGNIFICATION_RANGE = (1.0, 200.0, 1.0, ".0f")

#: The robot an explorer shows when given none: a shipped robot file, read when first needed.
DEFAULT_ROBOT = "fanuc_lr_mate_100ib"


def default_scheme() -> KinematicScheme:
    """The scheme of :data:`DEFAULT_ROBOT` (the paper's FANUC), read from its robot file."""
    from course_kin.model.robot_files import load_robot, robot_file

    return load_robot(robot_file(DEFAULT_ROBOT))


def reach_mm(scheme: KinematicScheme) -> float:
    """A generous reach of the robot (mm): the sum of the nominal sizes of all its offsets.

    The range of a prismatic joint's slider is ``[-reach, reach]``.

    >>> reach_mm(default_scheme())        # l0 + l1 + l2 + l3 + l4 of the FANUC
    1195.0
    """
    lengths = dict(zip(scheme.lengths, scheme.nominal_lengths, strict=True))
    total = 0.0
    for link in scheme.links:
        steps = [link.offset] + [s[1] for s in link.before + link.after if s[0] == "trans"]
        for entries in steps:
            offset = [lengths[e.removeprefix("-")] if isinstance(e, str) else float(e)
                      for e in entries]
            total += math.hypot(*offset)
    return round(total, 6) if total > 0 else 1000.0


def joint_ranges(scheme: KinematicScheme) -> list[tuple[float, float, float, str]]:
    """One slider range ``(min, max, step, format)`` per joint, in its edge unit: the robot's
    ``joint_limits`` where it has them (degrees or mm), else :data:`JOINT_RANGE` for a revolute
    joint and ``[-reach, reach]`` (:func:`reach_mm`) for a prismatic one.

    >>> from course_kin.model.scheme import KinematicScheme, Link
    >>> arm = KinematicScheme("RP", (Link("z", 1, (0, 0, 0)), Link("x", 2, (0, 0, 0),
    ...     kind="prismatic")), (), (), joint_limits=((-math.pi / 2, math.pi / 2), (300, 1200)))
    >>> joint_ranges(arm)
    [(-90.0, 90.0, 0.5, '.1f'), (300.0, 1200.0, 1.0, '.1f')]
    """
    check_scheme(scheme)
    reach = reach_mm(scheme)
    limits = scheme.joint_limits or ((-math.inf, math.inf),) * scheme.n_joints
    out = []
    for unit, (low, high) in zip(scheme.joint_units, limits, strict=True):
        if unit == "deg":
            lo, hi, step, fmt = JOINT_RANGE
            low, high = math.degrees(low), math.degrees(high)
        else:
            lo, hi, step, fmt = -reach, reach, 1.0, ".1f"
        out.append((round(low, 6) if math.isfinite(low) else lo,
                    round(high, 6) if math.isfinite(high) else hi, step, fmt))
    return out


def paper_presets(scheme: KinematicScheme | None = None) -> dict[str, dict[str, float]]:
    """Named sets of slider values from the presets of the robot file (``scheme.presets``).

    Values are in the sliders' units (degrees for a revolute joint, mm for a prismatic one and
    for lengths). Every scheme gets ``"zero pose, zero errors"``; a file's preset ``NAME`` gives
    ``"NAME pose, zero errors"`` and, if it has errors, ``"NAME pose and errors"``. Presets that
    would set the same values as an earlier one are left out. Default scheme: the FANUC.

    >>> presets = paper_presets()
    >>> sorted(presets)
    ['paper pose and errors', 'paper pose, zero errors', 'zero pose, zero errors']
    >>> presets["paper pose and errors"]["dl0"]
    0.235
    """
    scheme = default_scheme() if scheme is None else check_scheme(scheme)
    q_names = [f"q{i}" for i in range(1, scheme.n_joints + 1)]
    dq_names = [f"dq{i}" for i in range(1, scheme.n_joints + 1)]
    dl_names = [f"d{name}" for name in scheme.lengths]
    zero_errors = {name: 0.0 for name in dq_names + dl_names}
    candidates = [("zero pose, zero errors", {**{n: 0.0 for n in q_names}, **zero_errors})]
    for preset in getattr(scheme, "presets", ()):
        pose = dict(zip(q_names, preset.q, strict=True))
        errors = {**dict(zip(dq_names, preset.dq, strict=True)),
                  **dict(zip(dl_names, preset.dl, strict=True))}
        if any(v != 0 for v in errors.values()):
            candidates.append((f"{preset.name} pose and errors", {**pose, **errors}))
        candidates.append((f"{preset.name} pose, zero errors", {**pose, **zero_errors}))
    presets: dict[str, dict[str, float]] = {}
    for name, values in candidates:
        if name not in presets and values not in presets.values():
            presets[name] = {k: float(v) for k, v in values.items()}
    return presets
