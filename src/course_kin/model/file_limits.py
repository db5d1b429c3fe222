"""What a robot file (TOML or URDF) may hold, and its one-line error.

A robot file comes from anywhere: the caps below keep a bad or hostile one from running for
minutes or printing 300-digit numbers, and each refusal says the cap.

- the file: at most :data:`MAX_FILE_BYTES` bytes, and only that many are ever read;
- the chain: at most :data:`MAX_FRAMES` frames (links after the base) and :data:`MAX_JOINTS`
  joints, the sizes at which the first, cold pose stays within a few seconds;
- every length and offset: ``|value| <=`` :data:`MAX_LENGTH_MM` (100 m); every angle of a fixed
  rotation or a joint limit: ``|value| <=`` :data:`MAX_ANGLE_DEG` (two turns).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

#: The largest robot file read (bytes): a vendor's URDF without meshes is some 10-100 kB.
MAX_FILE_BYTES = 2_000_000
#: The most frames (links after the base) of a robot's chain.
MAX_FRAMES = 16
#: The most joints of a robot's chain.
MAX_JOINTS = 8
#: The largest length, offset or prismatic limit (mm).
MAX_LENGTH_MM = 1e5
#: The largest fixed angle or revolute limit (degrees).
MAX_ANGLE_DEG = 720.0
#: The most elements of a URDF (links, joints and all they hold) looked at.
MAX_URDF_ELEMENTS = 20_000


class RobotFileError(ValueError):
    """A robot file that cannot be read: one line naming the file, the link and the field.

    >>> str(RobotFileError("/some/where/arm.toml", "link 2", "offset", "expected 3 numbers"))
    "arm.toml, link 2, 'offset': expected 3 numbers"
    """

    def __init__(self, path, where: str, field: str, message: str):
        self.path, self.where, self.field = str(path), where, field
        place = ", ".join(part for part in (Path(path).name, where, field and f"'{field}'") if part)
        super().__init__(f"{place}: {message}".replace("\n", " "))


def describe(value) -> str:
    """A short repr of a value for an error message (40 characters at most).

    >>> describe("x" * 50)
    "'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx..."
    """
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def read_bounded(path) -> bytes:
    """The bytes of the file at ``path``, refused (RobotFileError) past :data:`MAX_FILE_BYTES`
    without reading more than that.

    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "arm.toml")
    >>> with open(path, "wb") as handle:
    ...     _ = handle.write(b'name = "arm"')
    >>> read_bounded(path)
    b'name = "arm"'
    >>> read_bounded(path + ".missing")            # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    course_kin.model.file_limits.RobotFileError: arm.toml.missing: cannot be read ...
    """
    if not isinstance(path, str | os.PathLike):
        raise TypeError(f"path: expected a file path, got {describe(path)}")
    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise RobotFileError(path, "", "", f"cannot be read ({exc.__class__.__name__}: "
                                           f"{exc.strerror or exc})") from None
    if len(data) > MAX_FILE_BYTES:
        raise RobotFileError(path, "", "", f"expected a file of at most {MAX_FILE_BYTES} bytes "
                                           f"(a robot description), got more")
    return data


def check_counts(path, n_frames: int, n_joints: int) -> None:
    """Refuse a chain past :data:`MAX_FRAMES` frames or :data:`MAX_JOINTS` joints.

    >>> check_counts("arm.toml", 6, 6)             # within the limits: nothing said
    >>> check_counts("arm.toml", MAX_FRAMES + 1, 6)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    course_kin.model.file_limits.RobotFileError: arm.toml: expected at most ... frames ...
    """
    if n_frames > MAX_FRAMES:
        raise RobotFileError(path, "", "", f"expected at most {MAX_FRAMES} frames (links after "
                                           f"the base), got {n_frames}")
    if n_joints > MAX_JOINTS:
        raise RobotFileError(path, "", "", f"expected at most {MAX_JOINTS} joints, got "
                                           f"{n_joints}")


def length_ok(value) -> bool:
    """Whether a length (mm) is finite and at most :data:`MAX_LENGTH_MM` in size.

    >>> length_ok(350.0), length_ok(float("inf")), length_ok(10 * MAX_LENGTH_MM)
    (True, False, False)
    """
    return math.isfinite(value) and abs(value) <= MAX_LENGTH_MM


def angle_ok(value_deg) -> bool:
    """Whether an angle (degrees) is finite and at most :data:`MAX_ANGLE_DEG` in size.

    >>> angle_ok(-90.0), angle_ok(float("nan"))
    (True, False)
    """
    return math.isfinite(value_deg) and abs(value_deg) <= MAX_ANGLE_DEG
