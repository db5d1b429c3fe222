"""The robot files shipped with the package (``course_kin/robots``): their names and paths.

Only the standard library: the command line lists these names in its help (``--robot``) for
every command, and a command that reads no robot should not pay for numpy to say them. Reading a
file is :mod:`course_kin.model.robot_files`.

>>> "puma560" in shipped_robots() and robot_file("puma560").suffix == ".toml"
True
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def shipped_robots() -> tuple[str, ...]:
    """The names of the robot files shipped with the package (``robots/*.toml``):
    >>> "fanuc_lr_mate_100ib" in shipped_robots()
    True
    """
    folder = resources.files("course_kin.robots")
    return tuple(sorted(p.name.removesuffix(".toml") for p in folder.iterdir()
                        if p.name.endswith(".toml")))


def shipped_urdfs() -> tuple[str, ...]:
    """The file names of the URDFs shipped with the package (``robots/*.urdf``), each usable
    where a robot file goes: ``robot_file("course_arm6.urdf")``, ``--robot course_arm6.urdf``.

    >>> shipped_urdfs()
    ('course_arm6.urdf',)
    """
    folder = resources.files("course_kin.robots")
    return tuple(sorted(p.name for p in folder.iterdir() if p.name.endswith(".urdf")))


def robot_file(name: str) -> Path:
    """The path of a shipped robot file, e.g. ``robot_file("puma560")``, or of a shipped URDF
    by its file name, e.g. ``robot_file("course_arm6.urdf")``.

    >>> robot_file("fanuc_lr_mate_100ib").name
    'fanuc_lr_mate_100ib.toml'
    """
    folder = resources.files("course_kin.robots")
    if isinstance(name, str) and name.endswith(".urdf") and "/" not in name and "\\" not in name:
        urdfs = shipped_urdfs()
        if name in urdfs:
            return Path(str(folder / name))
        raise ValueError(f"robot: expected one of {', '.join(urdfs)}, got {name!r}")
    if name not in shipped_robots():
        raise ValueError(f"robot: expected one of {', '.join(shipped_robots())}, got {name!r}")
    return Path(str(folder / f"{name}.toml"))
