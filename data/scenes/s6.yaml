# Paper S6 (Fig. experiments2c): the 5-DOF Kinova (j2s6s200, joints 1-5 active,
# joint 6 locked) trying to reach inside a window frame from a position outside it.
# Infeasible by design: the frame stands on the robot's left, in the plane
# x = -0.24 m, and every point of its four bars lies within 0.43 m of the shoulder
# (joint 2, at z = 0.275 m), while the upper arm (link 2) is a rigid 0.45 m link
# pivoting about that fixed point. The goal threads the upper arm through the
# 22 x 24 cm opening (arm reaching through the frame, wrist bent beyond it). The
# directions in which the upper arm passes through the opening form a patch that is
# completely surrounded by directions in which it hits a bar, so the upper arm can
# never swing into the opening, whatever joints 3-5 do (the extra wrist joint does
# not help): the goal's (joint 1, joint 2) values are sealed off by link-2
# collisions, and the start (arm raised, clear of the frame) lies outside them.
name: s6
description: >
  5-DOF Kinova reaching through a window frame 0.24 m to the left of its shoulder;
  the bars are within the upper arm's length of the shoulder, so the upper arm can
  never swing into the opening and the goal (arm through the frame) is sealed off.
robot:
  type: example_robot_data
  name: kinova
joints:
  active: [j2s6s200_joint_1, j2s6s200_joint_2, j2s6s200_joint_3, j2s6s200_joint_4, j2s6s200_joint_5]
  locked: {j2s6s200_joint_6: 0.0}
obstacles:
  # Window frame in the plane x = -0.24 m: opening 0.22 m (y) x 0.24 m (z) centred
  # at (-0.24, 0, 0.41) m, bars 4 cm x 4 cm.
  - {name: frame_top,    shape: box, size: [0.04, 0.30, 0.04], position: [-0.24,  0.0,  0.55]}
  - {name: frame_bottom, shape: box, size: [0.04, 0.30, 0.04], position: [-0.24,  0.0,  0.27]}
  - {name: frame_back,   shape: box, size: [0.04, 0.04, 0.24], position: [-0.24, -0.13, 0.41]}
  - {name: frame_front,  shape: box, size: [0.04, 0.04, 0.24], position: [-0.24,  0.13, 0.41]}
# Start: upper arm vertical, forearm bent forward-right, away from the frame.
start: [0.0, 3.1416, 4.7124, 0.0, 3.1416]
# Goal: arm stretched through the opening 30 deg above horizontal, wrist bent 30 deg.
goal: [-1.5708, 2.0944, 3.1416, 0.0, 2.618]
resolution: 36
