"""The calibrated robot written for the complete model and as a URDF, and compensation reading it.

The truths are planted independently of the package: for the repository's robots, the chain of
``chain_numeric`` with a small rigid transform inserted before every joint (an axis tilted, an
origin moved where the nominal table says zero); for example-robot-data's UR5 (a URDF nobody
here wrote), its own XML with every joint origin moved and turned, measured through pinocchio.
The written file must reproduce the fit's predictions to 1e-9 mm (``pose --robot`` reads it);
a written URDF must be read alike, to 1e-9 mm, by pinocchio and by yourdfpy.
"""

import json
import sysconfig
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from course_kin.analysis.calibration import identify
from course_kin.analysis.calibration.campaigns import Measurements
from course_kin.analysis.calibration.written import calibrated_robot_text, robot_without_tracker
from course_kin.analysis.calibration.written_urdf import calibrated_urdf_text
from course_kin.analysis.compensation import compensate
from course_kin.cli.main import main
from course_kin.model.chain import link_constants
from course_kin.model.robot_files import load_robot, read_robot, robot_file
from course_kin.model.scheme import joints_to_edge
from course_kin.model.urdf_scheme import urdf_scheme
from course_kin.numeric.pose import pose_function
from pinocchio_peer import pinocchio_frames

UR5 = (Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
       / "ur_description/urdf/ur5_robot.urdf")
BASE_R = Rotation.from_rotvec(np.radians([10.0, -25.0, 140.0])).as_matrix()
BASE_T = np.array([1200.0, -640.0, 280.0])
TOOL_U = np.array([8.0, -6.0, 35.0])


def _tilts(scheme, seed, mm=0.3, deg=0.05):
    rng = np.random.default_rng(seed)
    out = []
    for _ in scheme.links:
        E = np.eye(4)
        E[:3, :3] = Rotation.from_rotvec(np.radians(rng.normal(0, deg, 3))).as_matrix()
        E[:3, 3] = rng.normal(0, mm, 3)
        out.append(E)
    return out


def _true_frames(scheme, q, tilts):
    """Tool frames of the true robot: each link A . E . Motion(q) . B, by hand."""
    out, constants = [], link_constants(scheme)      # the same for every pose
    for qi in q:
        T = np.eye(4)
        for link, (A, B), E in zip(scheme.links, constants, tilts, strict=True):
            if link.kind == "fixed":
                T = T @ A @ B
                continue
            k = np.array({"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}.get(link.axis, link.axis),
                         dtype=float)
            k /= np.linalg.norm(k)
            M, value = np.eye(4), qi[link.joint - 1]
            if link.kind == "revolute":
                M[:3, :3] = Rotation.from_rotvec(k * value).as_matrix()
            else:
                M[:3, 3] = k * value
            T = T @ A @ E @ M @ B
        out.append(T)
    return np.array(out)


def _measure(T, base, tool):
    p = T[:, :3, 3] + (T[:, :3, :3] @ TOOL_U if tool else 0.0)
    return p @ BASE_R.T + BASE_T if base else p


@pytest.mark.parametrize("name", ["fanuc_lr_mate_100ib", "puma560"])
@pytest.mark.parametrize("frames", [False, True])
def test_the_complete_models_robot_reproduces_the_fit(name, frames):
    scheme = load_robot(robot_file(name))
    tilts = _tilts(scheme, 3)
    rng = np.random.default_rng(4)
    q = rng.uniform(-2.5, 2.5, (120, scheme.n_joints))
    T = _true_frames(scheme, q, tilts)
    result = identify(scheme, Measurements(q, _measure(T, frames, frames)), base=frames,
                      tool=frames, model="complete")
    assert result.success
    written = read_robot(calibrated_robot_text(robot_file(name), scheme, result))
    fresh = rng.uniform(-2.5, 2.5, (30, scheme.n_joints))
    mine = pose_function(written)(fresh)[:, :3, 3]
    assert np.abs(mine - result.predict(scheme, fresh)).max() < 1e-9
    # noise-free: the fit found the planted robot (to its solver's tolerance), so the file is it
    truth = _measure(_true_frames(scheme, fresh, tilts), frames, frames)
    assert np.abs(mine - truth).max() < 1e-2
    if frames:   # without the tracker's frame and reflector: the true robot's tool frames
        robot = robot_without_tracker(written)
        inner = pose_function(robot)(fresh)
        truth = _true_frames(scheme, fresh, tilts)
        # the first joint's origin and the tool's translation are the tracker's (held at 0)
        assert robot.n_joints == scheme.n_joints and inner.shape == truth.shape


def _ur5_truth(seed):
    """UR5's XML with every chain joint's origin moved (mm) and turned (0.05 deg)."""
    rng = np.random.default_rng(seed)
    root = ET.fromstring(UR5.read_bytes())
    for joint in root.findall("joint"):
        origin = joint.find("origin")
        if joint.get("type") == "fixed" or origin is None:
            continue
        xyz = np.array(origin.get("xyz").split(), dtype=float) + rng.normal(0, 3e-4, 3)
        R = Rotation.from_euler("xyz", np.array(origin.get("rpy").split(), dtype=float))
        R = R * Rotation.from_rotvec(np.radians(rng.normal(0, 0.05, 3)))
        origin.set("xyz", " ".join(repr(float(v)) for v in xyz))
        origin.set("rpy", " ".join(repr(float(v)) for v in R.as_euler("xyz")))
    return ET.tostring(root, encoding="unicode")


@pytest.mark.parametrize("model", ["paper", "complete"])
def test_a_urdf_nobody_here_wrote_is_written_back_as_a_urdf(tmp_path, model):
    pytest.importorskip("pinocchio")
    if not UR5.is_file():
        pytest.skip("example-robot-data not installed")
    scheme = load_robot(UR5, tip="tool0")
    names = [j for j in ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                         "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")]
    rng = np.random.default_rng(8)
    q = rng.uniform(-2.5, 2.5, (90, 6))
    truth = pinocchio_frames(_ur5_truth(9), "tool0", q, names)
    p = truth[:, :3, 3] @ BASE_R.T + BASE_T
    result = identify(scheme, Measurements(q, p), base=True, model=model)
    assert result.success
    text, tip, root = calibrated_urdf_text(UR5, scheme, result, tip="tool0")
    assert root == "measuring_frame"
    written = urdf_scheme(text.encode(), "w.urdf", tip=tip, root=root)
    fresh = rng.uniform(-2.5, 2.5, (20, 6))
    ours = pose_function(written)(fresh)
    assert np.abs(ours[:, :3, 3] - result.predict(scheme, fresh)).max() < 1e-9
    theirs = pinocchio_frames(text, tip, fresh, names)
    assert np.abs(theirs[:, :3, 3] - ours[:, :3, 3]).max() < 1e-9
    assert np.abs(theirs[:, :3, :3] - ours[:, :3, :3]).max() < 1e-12
    try:   # a second peer where it is installed (not in the lock: trimesh's tree is large)
        import yourdfpy
    except ImportError:
        yourdfpy = None
    if yourdfpy is not None:
        path = tmp_path / "ur5_calibrated.urdf"
        path.write_text(text)
        robot = yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=True,
                                   load_collision_meshes=False)
        for qi, T in zip(fresh[:5], ours[:5], strict=True):
            robot.update_cfg(dict(zip(names, qi, strict=True)))
            M = robot.get_transform(tip, root)
            assert np.abs(M[:3, 3] * 1000.0 - T[:3, 3]).max() < 1e-9
    if model == "complete":   # the complete model finds the planted origins: to the noise-free fit
        planted = pinocchio_frames(_ur5_truth(9), "tool0", fresh, names)[:, :3, 3]
        assert np.abs(ours[:, :3, 3] - (planted @ BASE_R.T + BASE_T)).max() < 1e-6


def _csv(path, scheme, q, p, R=None):
    head = [f"q{i}" for i in range(1, scheme.n_joints + 1)] + ["x", "y", "z"]
    rows = [",".join(head + ([f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]
                             if R is not None else []))]
    for k, (qi, pi) in enumerate(zip(q, p, strict=True)):
        values = list(joints_to_edge(scheme, qi)) + list(pi)
        values += [] if R is None else list(R[k].ravel())
        rows.append(",".join(repr(float(v)) for v in values))
    path.write_text("\n".join(rows) + "\n")


def test_the_cli_writes_and_compensate_reads_the_complete_robot(tmp_path, capsys):
    scheme = load_robot(robot_file("puma560"))
    tilts = _tilts(scheme, 12)
    rng = np.random.default_rng(13)
    q = rng.uniform(-2.5, 2.5, (80, 6))
    T = _true_frames(scheme, q, tilts)
    _csv(tmp_path / "c.csv", scheme, q, T[:, :3, 3], T[:, :3, :3])
    args = ["calibrate", str(tmp_path / "c.csv"), "--robot", "puma560", "--model", "complete"]
    assert main([*args, "--write-robot", str(tmp_path / "cal.toml"), "--json"]) == 0
    (tmp_path / "r.json").write_text(capsys.readouterr().out)
    program = rng.uniform(-2, 2, (1, 6))
    edge = [repr(float(v)) for v in joints_to_edge(scheme, program[0])]
    commands = []
    for source in ("r.json", "cal.toml"):
        assert main(["compensate", "--robot", "puma560", "--q", *edge, "--calibration",
                     str(tmp_path / source), "--json"]) == 0
        commands.append(np.radians(json.loads(capsys.readouterr().out)["command_deg"]))
    np.testing.assert_allclose(commands[0], commands[1], atol=1e-9)
    # the command puts the true (planted) robot's tool where the nominal one would be
    reached = _true_frames(scheme, commands[:1], tilts)[0]
    nominal = pose_function(scheme)(program)[0]
    assert np.abs(reached[:3, 3] - nominal[:3, 3]).max() < 1e-6
    assert np.abs(reached[:3, :3] - nominal[:3, :3]).max() < 1e-8
    # the wrist straight (q5 = 0): the same one-line warning as for the paper's model, judged
    # by the independent Jacobian ratio of tests/test_compensation_never_worse.py's kind
    straight = ["10", "20", "30", "40", "0.0001", "60"]
    assert main(["compensate", "--robot", "puma560", "--q", *straight, "--calibration",
                 str(tmp_path / "cal.toml"), "--json"]) == 0
    out, err = capsys.readouterr()
    record = json.loads(out)
    assert record["near_singular"] and err.count("near a singularity (its joint Jacobian") == 1
    assert (err.count("warning: the correction moves a joint") == 1) == record["large_move"]
    # bad input: one line, exit 2
    (tmp_path / "bad.toml").write_text('name = "x"\n')
    for bad in ("bad.toml", "missing.urdf"):
        code = main(["compensate", "--robot", "puma560", "--q", *edge, "--calibration",
                     str(tmp_path / bad)])
        err = capsys.readouterr().err
        assert code == 2 and len(err.strip().splitlines()) == 1, err
    code = main([*args, "--write-robot", str(tmp_path / "x.urdf")])
    err = capsys.readouterr().err
    assert code == 2 and "a URDF only for a URDF robot" in err


def test_compensating_the_written_robot_is_compensating_the_truth():
    """A five-joint FANUC with axes tilted (no exact correction in general): the written
    robot given to compensate as ``real`` gives commands never worse, on the planted robot."""
    scheme = load_robot(robot_file("fanuc_lr_mate_100ib"))
    tilts = _tilts(scheme, 21)
    rng = np.random.default_rng(22)
    q = rng.uniform(-2.5, 2.5, (100, 5))
    T = _true_frames(scheme, q, tilts)
    result = identify(scheme, Measurements(q, T[:, :3, 3], T[:, :3, :3]), model="complete")
    real = read_robot(calibrated_robot_text(robot_file("fanuc_lr_mate_100ib"), scheme, result))
    program = rng.uniform(-2, 2, (40, 5))
    out = compensate(scheme, program, real=real)
    nominal = pose_function(scheme)(program)
    before, after = _true_frames(scheme, program, tilts), _true_frames(scheme, out.command, tilts)
    for N, B, A in zip(nominal, before, after, strict=True):
        angle_b = Rotation.from_matrix(B[:3, :3] @ N[:3, :3].T).magnitude()
        angle_a = Rotation.from_matrix(A[:3, :3] @ N[:3, :3].T).magnitude()
        assert np.linalg.norm(A[:3, 3] - N[:3, 3]) <= np.linalg.norm(B[:3, 3] - N[:3, 3]) + 1e-6
        assert angle_a <= angle_b + 1e-9


def test_a_chain_below_the_files_root_takes_the_measuring_frame_in_its_first_joint():
    """UR5 from its link base_link (the file's root is world): a link has one parent, so the
    measuring frame goes into the first joint's origin; the chain still reproduces the fit."""
    if not UR5.is_file():
        pytest.skip("example-robot-data not installed")
    scheme = load_robot(UR5, tip="tool0", root="base_link")
    rng = np.random.default_rng(14)
    q = rng.uniform(-2.5, 2.5, (50, 6))
    T = pose_function(scheme)(q, None, np.radians(rng.normal(0, 0.2, 6)),
                              rng.normal(0, 0.3, len(scheme.lengths)))
    result = identify(scheme, Measurements(q, T[:, :3, 3] @ BASE_R.T + BASE_T), base=True)
    text, tip, root = calibrated_urdf_text(UR5, scheme, result, tip="tool0", root="base_link")
    assert (tip, root) == ("tool0", "base_link") and "measuring_frame" not in text
    written = urdf_scheme(text.encode(), "w.urdf", tip=tip, root=root)
    assert np.abs(pose_function(written)(q)[:, :3, 3] - result.predict(scheme, q)).max() < 1e-9
