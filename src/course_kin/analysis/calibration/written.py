"""The calibrated robot as a robot file (TOML) that ``pose --robot`` and every command read.

The robot's own file is read back as data and corrected in place, so that its names, limits,
frames and comments-as-data (``source``) stay: each length takes its identified value
(nominal + dl); each joint error goes where the file can hold it exactly: a DH row's ``theta``
(revolute) or ``d`` (prismatic); a link's ``origin_rotation`` (revolute: the rotation before
the motion, times ``Rot(axis, dq)``, so ``Rot(axis, q + dq)`` is what the link turns by) or its
``offset`` (prismatic: moved by ``dq`` along the axis); the identified measuring frame
(``--base``) goes before the file's ``[base]`` and the reflector offset (``--tool``) after its
``[tool]``. Presets keep their poses, not their errors (the errors are now in the file).

A URDF is written as this TOML too (its chain as ``robot convert`` writes it): a URDF has no
field for a joint's zero offset and no place for the measuring frame or a measured point
without new links and a new tip name; the TOML reproduces the calibrated model exactly.

>>> import numpy as np, tomllib
>>> from course_kin.analysis.calibration.result import CalibrationResult
>>> from course_kin.model.robot_files import robot_file, load_robot
>>> scheme = load_robot(robot_file("fanuc_lr_mate_100ib"))
>>> fake = CalibrationResult((), (), None, np.zeros(0), np.zeros(0),
...     dq=np.radians([0.35, 0, 0, 0, 0]), dl=np.array([0.25, 0, 0, 0, 0]),
...     rms_before=1.0, rms_after=0.0, rms_deg_before=None, rms_deg_after=None, poses=40,
...     used_orientation=False)
>>> data = tomllib.loads(calibrated_robot_text(robot_file("fanuc_lr_mate_100ib"), scheme, fake))
>>> data["lengths"]["l0"], data["links"][0]["origin_rotation"]
(350.25, {'axis': 'z', 'deg': 0.35})
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np

from course_kin.model.chain import chain_numeric
from course_kin.model.file_limits import read_bounded
from course_kin.model.robot_files import read_robot
from course_kin.model.steps import turn_float, unit_float
from course_kin.model.toml_text import toml_text

__all__ = ["calibrated_robot_text"]


def _matrix(lengths: dict, place: dict) -> np.ndarray:
    """The 4 x 4 transform of a ``[base]``-like table (offset, rotation) at ``lengths``."""
    probe = {"name": "probe", "lengths": lengths, "base": place,
             "links": [{"joint": "fixed", "offset": [0, 0, 0]}]}
    return chain_numeric(read_robot(toml_text(probe)), np.zeros(0))[-1]


def _rows(R) -> list:
    return [[float(v) for v in row] for row in R]


def _number(entry, lengths: dict) -> float:
    if isinstance(entry, str):
        name = entry.removeprefix("-")
        return -lengths[name] if entry.startswith("-") else lengths[name]
    return float(entry)


def _link_error(row: dict, dq: float, lengths: dict) -> None:
    """Put the joint error ``dq`` (rad or mm) into a ``[[links]]`` row."""
    axis = row["axis"]
    turn = row.get("origin_rotation")
    R0 = np.eye(3) if turn is None else _matrix(lengths, {"rotation": turn})[:3, :3]
    if row["joint"] == "revolute":
        if turn is None and isinstance(axis, str):
            row["origin_rotation"] = {"axis": axis, "deg": math.degrees(dq)}
        else:
            row["origin_rotation"] = {"matrix": _rows(R0 @ turn_float(tuple(axis) if
                                                      isinstance(axis, list) else axis, dq))}
    else:
        shift = R0 @ unit_float(tuple(axis) if isinstance(axis, list) else axis) * dq
        row["offset"] = [_number(e, lengths) + float(s)
                         for e, s in zip(row["offset"], shift, strict=True)]


def _dh_error(row: dict, dq: float, lengths: dict) -> None:
    if row["joint"] == "revolute":
        row["theta"] = float(row["theta"]) + math.degrees(dq)
    else:
        row["d"] = _number(row["d"], lengths) + dq


def _places(data: dict, lengths: dict, result) -> None:
    """The identified measuring frame before ``[base]``, the measured point after ``[tool]``."""
    if result.base_rotation is not None:
        B = np.eye(4)
        B[:3, :3], B[:3, 3] = result.base_rotation, result.base_translation
        if "base" in data:
            B = B @ _matrix(lengths, data["base"])
        data["base"] = {"offset": [float(v) for v in B[:3, 3]],
                        "rotation": {"matrix": _rows(B[:3, :3])}}
    if result.tool_offset is not None:
        u = np.asarray(result.tool_offset, dtype=float)
        tool = data.get("tool", {})
        T = _matrix(lengths, tool) if tool else np.eye(4)
        data["tool"] = {**tool, "offset": [float(v) for v in T[:3, :3] @ u + T[:3, 3]]}


def calibrated_robot_text(path, scheme, result, tip=None, root=None) -> str:
    """The robot file (TOML text) of ``scheme``, read from ``path`` (its TOML or URDF; ``tip``
    and ``root`` for a URDF), with the errors, base and tool that ``result`` identified; read
    back, it reproduces ``result.predict`` (see the module's docstring for where each goes)."""
    name = Path(str(path)).name
    if Path(str(path)).suffix.lower() == ".urdf":
        from course_kin.model.urdf_convert import urdf_to_toml

        data = tomllib.loads(urdf_to_toml(read_bounded(path), path, tip=tip, root=root))
    else:
        data = tomllib.loads(read_bounded(path).decode("utf-8"))
    lengths = {k: float(v) + float(d)
               for k, v, d in zip(scheme.lengths, scheme.nominal_lengths, result.dl, strict=True)}
    data["lengths"] = lengths
    key, put = ("links", _link_error) if "links" in data else ("dh", _dh_error)
    joints = [row for row in data[key] if row["joint"] != "fixed"]
    for row, dq in zip(joints, np.asarray(result.dq, dtype=float), strict=True):
        if dq != 0:
            put(row, float(dq), lengths)
    _places(data, lengths, result)
    for preset in data.get("presets", []):
        preset.pop("dq", None)
        preset.pop("dl", None)
    data["name"] = f"{data['name']} (calibrated)"
    data["source"] = (f"course-kin calibrate from {name} ({result.poses} poses, RMS "
                      f"{result.rms_after:.4g} mm after)" + (f"; {data['source']}"
                                                              if "source" in data else ""))
    text = toml_text(data, (f"The calibrated {scheme.name}, from {name}, written by "
                            "course-kin calibrate --write-robot:",
                            "lengths, joint offsets, base and tool as identified; units as in "
                            "any robot file."))
    read_robot(text, "the written robot")   # what is written is a robot file
    return text
