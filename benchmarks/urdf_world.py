"""The world's URDFs: every file of a folder read as ``course-kin`` reads it, against pinocchio.

For each ``*.urdf`` under the folders given: the structure is read
(:func:`course_kin.model.urdf_parse.parse_urdf`; a refusal is one line, recorded), the arm rule
picks the chain (:func:`course_kin.model.urdf_parse.arm_tip`: the longest moving chain, when no
other limb, leg or wheel leaves it near the base), the chain is loaded
(:func:`course_kin.model.robot_files.load_robot`) and its pose at 20 random joint values inside
the limits is compared with pinocchio's (``pin.buildModelFromUrdf`` and
``framesForwardKinematics``, every other joint at its neutral value): the worst difference,
position in mm and rotation entries times 1000 mm. Files without a moving joint (objects,
props) are counted, not listed.

Writes a Markdown table (robot, source, result, why, joints, worst error). Usage::

    python benchmarks/urdf_world.py LABEL=FOLDER [LABEL=FOLDER ...] [-o benchmarks/urdf_world.md]

``LABEL`` names the source in the table (``Daniella1/urdf_files_dataset@81f4cda``); the path of
each file is given relative to its folder. Nothing is copied: only figures are recorded.
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from pathlib import Path

import numpy as np

from course_kin.analysis.comparison import compare
from course_kin.model.file_limits import RobotFileError, read_bounded
from course_kin.model.robot_files import load_robot
from course_kin.model.urdf_parse import arm_tip, parse_urdf


def _random_q(scheme, rng):
    out = []
    limits = scheme.joint_limits or [(-math.inf, math.inf)] * scheme.n_joints
    for (low, high), unit in zip(limits, scheme.joint_units, strict=True):
        span = (-math.pi, math.pi) if unit == "deg" else (-200.0, 200.0)
        out.append(rng.uniform(max(low, span[0]), min(high, span[1])))
    return np.array(out)


def _pinocchio_worst(path: Path, tip: str, scheme) -> str:
    """The worst difference (mm) to pinocchio over 20 random poses, or why it was not taken."""
    import pinocchio as pin

    try:
        model = pin.buildModelFromUrdf(str(path))
    except Exception as exc:   # noqa: BLE001 - pinocchio's own refusal, recorded as is
        return f"pinocchio cannot read it ({type(exc).__name__})"
    data = model.createData()
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(20):
        q = _random_q(scheme, rng)
        x = pin.neutral(model)
        for jid in range(1, model.njoints):
            j = model.joints[jid]
            low, high = model.lowerPositionLimit, model.upperPositionLimit
            if j.nq == 1 and low[j.idx_q] == high[j.idx_q]:
                x[j.idx_q] = low[j.idx_q]           # locked: at its value
        for name, value in zip(scheme.joint_labels, q, strict=True):
            j = model.joints[model.getJointId(name)]
            if j.nq == 2:
                x[j.idx_q:j.idx_q + 2] = math.cos(value), math.sin(value)
            else:
                x[j.idx_q] = value / 1000 if j.shortname().startswith("JointModelP") else value
        pin.framesForwardKinematics(model, data, x)
        T = data.oMf[model.getFrameId(tip)].homogeneous
        ours = compare(scheme, q).nominal
        worst = max(worst, np.abs(ours[:3, 3] - 1000 * T[:3, 3]).max(),
                    1000 * np.abs(ours[:3, :3] - T[:3, :3]).max())
    return f"{worst:.1e}"


def survey(path: Path):
    """``(robot, result, why, joints, worst)`` of one file, or None for a file with no moving
    joint (an object)."""
    try:
        tree = parse_urdf(read_bounded(path), path)
    except RobotFileError as error:
        return "?", "refused", str(error).split(": ", 1)[-1], "", ""
    tip, reason = arm_tip(tree)
    if tip is None:
        if reason.startswith("no "):
            return None
        return tree.name, "not an arm", reason, "", ""
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            scheme = load_robot(path, tip=tip)
    except RobotFileError as error:
        return tree.name, "refused", str(error).split(": ", 1)[-1], "", ""
    why = f"--tip {tip}" + "".join(f"; {w.message}" for w in caught)
    return tree.name, "read", why, str(scheme.n_joints), _pinocchio_worst(path, tip, scheme)


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sources", nargs="+", metavar="LABEL=FOLDER")
    parser.add_argument("-o", "--output", default=None, help="the Markdown file (default stdout)")
    args = parser.parse_args(argv)
    rows, objects = [], 0
    for source in args.sources:
        label, _, folder = source.partition("=")
        for path in sorted(Path(folder).rglob("*.urdf")):
            row = survey(path)
            if row is None:
                objects += 1
                continue
            rows.append((row[0], f"{label}: {path.relative_to(folder)}", *row[1:]))
    counts = {kind: sum(r[2] == kind for r in rows) for kind in ("read", "not an arm", "refused")}
    worst = [float(r[5]) for r in rows if r[2] == "read" and r[5][:1].isdigit()]
    lines = ["| robot | source (repository: path) | result | why | joints | worst error (mm) |",
             "|---|---|---|---|---|---|"]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    summary = (f"{len(rows)} files with a moving joint: {counts['read']} arms read, "
               f"{counts['not an arm']} other robots (legged, multi-limbed, mobile), "
               f"{counts['refused']} refused; {objects} files without a moving joint (objects) "
               f"not listed. Worst difference to pinocchio over the arms read: "
               f"{max(worst) if worst else float('nan'):.1e} mm.")
    text = summary + "\n\n" + "\n".join(lines) + "\n"
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    print(summary, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
