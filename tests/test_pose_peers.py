"""pose_function on the shipped robots and on URDFs nobody here wrote (example-robot-data's),
against a plain numpy product of the link matrices (``model.chain.chain_numeric``, one pose at
a time) and against pinocchio (``pin``), to 1e-9 mm, with and without errors, on batches large
enough to be filled in several blocks (``numeric.blocks``)."""

import sysconfig
from pathlib import Path

import numpy as np
import pytest

from course_kin.model.chain import chain_numeric
from course_kin.model.robot_files import load_robot, robot_file
from course_kin.numeric.blocks import BLOCK
from course_kin.numeric.pose import pose_function

ERD = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
#: (file, tip) of the example-robot-data URDFs read here (plain URDFs; several others of the
#: collection carry a xacro namespace and are refused as macros).
URDFS = [("z1_description/urdf/z1.urdf", "gripperMover"),
         ("xarm_description/urdf/xarm7.urdf", "link_eef"),
         ("so_arm_description/urdf/so101.urdf", "gripper_frame_link"),
         ("double_pendulum_description/urdf/double_pendulum.urdf", "link2")]
SHIPPED = ["fanuc_lr_mate_100ib", "fanuc_lr_mate_200id", "puma560", "course_arm6.urdf"]
N = 2 * BLOCK + 123
ROWS = [0, 1, BLOCK - 1, BLOCK, BLOCK + 1, 2 * BLOCK - 1, 2 * BLOCK, N - 1]


def _urdf(name, tip):
    path = ERD / name
    if not path.exists():
        pytest.skip(f"example-robot-data not installed ({path})")
    return load_robot(path, tip=tip), path


def _shipped(name):
    path = robot_file(name)
    tip = None
    if name.endswith(".urdf"):
        from course_kin.model.urdf_parse import leaves, parse_urdf

        tip = leaves(parse_urdf(path.read_bytes(), path))[0]
    return load_robot(path, tip=tip) if tip else load_robot(path), path, tip


def _poses(scheme, seed):
    rng = np.random.default_rng(seed)
    n, m = scheme.n_joints, len(scheme.lengths)
    q = rng.uniform(-np.pi, np.pi, (N, n))
    q[:, list(scheme.prismatic)] *= 30.0        # mm for a prismatic joint
    return q, rng.normal(0, 0.01, (N, n)), rng.normal(0, 0.2, (N, m))


def _check_against_products(scheme, seed=0):
    fk = pose_function(scheme)
    l = np.asarray(scheme.nominal_lengths)  # noqa: E741
    q, dq, dl = _poses(scheme, seed)
    rows = ROWS + list(np.random.default_rng(seed + 1).integers(0, N, 20))
    for T, errors in ((fk(q), False), (fk(q, l, dq, dl), True)):
        assert T.shape == (N, 4, 4)
        for i in rows:
            extra = (dq[i], dl[i]) if errors else (None, None)
            plain = chain_numeric(scheme, q[i], l, *extra)[-1]
            assert np.abs(T[i] - plain).max() < 1e-9, (scheme.name, i, errors)
    one = fk(q[BLOCK + 5])                       # a pose alone is the pose in the batch
    assert np.array_equal(one, fk(q)[BLOCK + 5])


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_robots_equal_the_plain_product(name):
    scheme, _, _ = _shipped(name)
    _check_against_products(scheme)


@pytest.mark.parametrize("name, tip", URDFS, ids=[u[1] for u in URDFS])
def test_example_robot_data_equal_the_plain_product(name, tip):
    scheme, _ = _urdf(name, tip)
    _check_against_products(scheme, seed=3)


def _pinocchio_poses(path, scheme, tip, q):
    """T_0_tip by pinocchio (metres made mm), each of our joints set through the pinocchio joint
    that moves its child link (a continuous joint as its cosine and sine, a slide in metres)."""
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    moving = [name for link, name in zip(scheme.links, scheme.frame_names, strict=True)
              if link.joint is not None]
    joints = [model.joints[model.frames[model.getFrameId(child)].parentJoint] for child in moving]
    tip_id = model.getFrameId(tip)
    out = []
    for row in q:
        x = pin.neutral(model)
        for joint, value, slides in zip(joints, row, scheme.prismatic, strict=True):
            if slides:
                value = value / 1000.0
            if joint.nq == 2:
                x[joint.idx_q:joint.idx_q + 2] = np.cos(value), np.sin(value)
            else:
                x[joint.idx_q] = value
        pin.framesForwardKinematics(model, data, x)
        T = data.oMf[tip_id].homogeneous.copy()
        T[:3, 3] *= 1000.0
        out.append(T)
    return np.array(out)


@pytest.mark.parametrize("name, tip", URDFS, ids=[u[1] for u in URDFS])
def test_urdf_poses_equal_pinocchio(name, tip):
    scheme, path = _urdf(name, tip)
    q = _poses(scheme, 5)[0][:40]
    theirs = _pinocchio_poses(path, scheme, tip, q)
    assert np.abs(pose_function(scheme)(q) - theirs).max() < 1e-9


def test_the_shipped_urdf_equals_pinocchio():
    scheme, path, tip = _shipped("course_arm6.urdf")
    q = _poses(scheme, 7)[0][:40]
    theirs = _pinocchio_poses(path, scheme, tip, q)
    assert np.abs(pose_function(scheme)(q) - theirs).max() < 1e-9
