"""The FANUC LR Mate 100iB as in the paper "Geometric model of FANUC LR Mate 100iB considering
the dimensional and generalized coordinates errors".

Five revolute joints about z, x, x, x, y, and a fixed tool link:

====  ======  ==================  ===================
link  joint   rotation            origin of {i} in {i-1}
====  ======  ==================  ===================
T10   q1      about z             (0, 0, l0)
T21   q2      about x             (0, l1, 0)
T32   q3      about x             (0, 0, l2)
T43   q4      about x             (0, l3, 0)
T54   q5      about y             (0, 0, 0)
T65   (none)  identity            (0, l4, 0)
====  ======  ==================  ===================

Nominal lengths l0..l4 = 350, 150, 250, 220, 225 mm. The paper evaluates the model at a program
pose and with one set of errors, kept in degrees and mm as printed, as the preset "paper" of the
robot file ``fanuc_lr_mate_100ib.toml`` beside this module, from which the scheme is read.

>>> SCHEME.n_joints, SCHEME.n_frames
(5, 6)
>>> PAPER_POSE_DEG
(45.0, 12.0, 22.5, -15.0, 90.0)
>>> PAPER_DL_MM
(0.235, 0.12, -0.07, 0.115, -0.089)

Its numeric example, nominal against real, is :func:`course_kin.analysis.comparison.paper_case`.
"""

from __future__ import annotations

from course_kin.model.robot_files import load_robot, robot_file
from course_kin.model.scheme import preset

#: The paper's kinematic scheme, read from the robot file shipped beside this module.
SCHEME = load_robot(robot_file("fanuc_lr_mate_100ib"))

_PAPER = preset(SCHEME, "paper")
#: The program pose q1..q5 of the paper, degrees (the file's preset "paper").
PAPER_POSE_DEG = _PAPER.q
#: The paper's joint errors dq1..dq5, degrees.
PAPER_DQ_DEG = _PAPER.dq
#: The paper's length errors dl0..dl4, mm.
PAPER_DL_MM = _PAPER.dl

#: The paper's printed results (4 decimals): nominal T60nn, real T60nr, and dT60n = nominal - real.
PAPER_T60_NOMINAL = (
    (-0.2360, -0.6665, 0.7071, -347.4894),
    (0.2360, 0.6665, 0.7071, 347.4894),
    (-0.9426, 0.3338, 0.0, 794.2528),
    (0.0, 0.0, 0.0, 1.0),
)
PAPER_T60_REAL = (
    (-0.2475, -0.6689, 0.7010, -348.2283),
    (0.2341, 0.6607, 0.7132, 343.9996),
    (-0.9402, 0.3406, -0.0070, 797.1329),
    (0.0, 0.0, 0.0, 1.0),
)
PAPER_T60_DELTA = (
    (0.0115, 0.0023, 0.0061, 0.7389),
    (0.0019, 0.0058, -0.0061, 3.4897),
    (-0.0025, -0.0068, 0.0070, -2.8801),
    (0.0, 0.0, 0.0, 0.0),
)
