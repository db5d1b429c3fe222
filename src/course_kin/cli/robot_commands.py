"""The robot-file commands: ``robot convert FILE.urdf --tip LINK -o robot.toml`` writes the
chain of a URDF as a robot file (TOML) with named lengths, so that each can carry an error.
"""

from __future__ import annotations

import os
from pathlib import Path

from course_kin.cli.common import user_input
from course_kin.cli.parsing import UsageError, _Once, _OnceFlag, one_of


def _robot_options(p):
    p.add_argument("action", type=one_of("convert"), metavar="{convert}",
                   help="convert: a URDF's chain to a robot file (TOML)")
    p.add_argument("file", metavar="FILE.urdf", help="the URDF to read")
    p.add_argument("--tip", metavar="LINK", action=_Once,
                   help="the chain's last link (may be left out when the tree has one leaf)")
    p.add_argument("--root", metavar="LINK", action=_Once,
                   help="the chain's first link (default: the top of the tree)")
    p.add_argument("-o", "--output", required=True, metavar="FILE.toml", action=_Once,
                   help="the robot file to write (refused if it exists, unless --force)")
    p.add_argument("--force", action=_OnceFlag, help="overwrite FILE.toml if it exists")


def cmd_robot(args) -> str:
    from course_kin.model.file_limits import read_bounded
    from course_kin.model.robot_files import read_robot
    from course_kin.model.urdf_convert import urdf_to_toml

    source, path = Path(args.file), Path(args.output)
    if source.suffix.lower() != ".urdf":
        hint = (" (a xacro macro: expand it first, xacro FILE.urdf.xacro > FILE.urdf)"
                if source.suffix.lower() == ".xacro" else "")
        raise UsageError(f"FILE.urdf: expected a URDF file (.urdf){hint}, got {args.file!r}")
    if path.exists() and not args.force:
        raise UsageError(f"-o: expected a new file (or --force to overwrite), got {str(path)!r}, "
                         "which exists")
    with user_input():
        text = urdf_to_toml(read_bounded(source), source, tip=args.tip, root=args.root)
        scheme = read_robot(text, path)   # what is written reads back
    try:
        temporary = path.with_name(path.name + ".part")
        temporary.write_text(text, encoding="utf-8")
        os.replace(temporary, path)
    except OSError as exc:
        raise UsageError(f"-o: expected a writable file, got {str(path)!r} "
                         f"({exc.strerror or exc})") from None
    return (f"wrote {path}: {scheme.name}, {scheme.n_joints} joints, {scheme.n_frames} frames, "
            f"{len(scheme.lengths)} lengths")
