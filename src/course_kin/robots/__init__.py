"""Robots described as data (kinematic schemes) for the generic chain code.

The robot files (TOML) shipped here are read by :mod:`course_kin.model.robot_files`
(``load_robot(robot_file("puma560"))``); :mod:`course_kin.robots.fanuc_lr_mate_100ib` reads the
paper's robot from its file and keeps the paper's pose, errors and printed results beside it.
"""
