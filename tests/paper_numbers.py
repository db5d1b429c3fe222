"""The paper's printed numbers, typed here from the paper (section 7 and its MATLAB listing), so
that the tests compare the package with the paper itself, never with the package's own constants.

Detesan and Crisan, "Geometric model of FANUC LR Mate 100iB considering the dimensional and
generalized coordinates errors", Acta Technica Napocensis, vol. 62, issue I, 2019.
"""

#: The program pose q1..q5 (deg), the joint errors dq1..dq5 (deg), the length errors dl0..dl4 (mm).
PAPER_POSE_DEG = (45.0, 12.0, 22.5, -15.0, 90.0)
PAPER_DQ_DEG = (0.35, 0.151, 0.255, 0.009, 0.425)
PAPER_DL_MM = (0.235, 0.12, -0.07, 0.115, -0.089)
#: The nominal lengths l0..l4 (mm).
PAPER_LENGTHS_MM = (350.0, 150.0, 250.0, 220.0, 225.0)

#: T60nn, T60nr and dT60n = T60nn - T60nr as printed (4 decimals).
PAPER_T60_NOMINAL = ((-0.2360, -0.6665, 0.7071, -347.4894), (0.2360, 0.6665, 0.7071, 347.4894),
                     (-0.9426, 0.3338, 0.0, 794.2528), (0.0, 0.0, 0.0, 1.0))
PAPER_T60_REAL = ((-0.2475, -0.6689, 0.7010, -348.2283), (0.2341, 0.6607, 0.7132, 343.9996),
                  (-0.9402, 0.3406, -0.0070, 797.1329), (0.0, 0.0, 0.0, 1.0))
PAPER_T60_DELTA = ((0.0115, 0.0023, 0.0061, 0.7389), (0.0019, 0.0058, -0.0061, 3.4897),
                   (-0.0025, -0.0068, 0.0070, -2.8801), (0.0, 0.0, 0.0, 0.0))
