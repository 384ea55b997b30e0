# Paper S3 (Fig. experiments2a): the 4-DOF Kinova (j2s6s200, joints 1-4 active,
# joints 5 and 6 locked straight) trying to reach inside a window frame.
# Infeasible by design: the frame stands 0.25 m in front of the shoulder (joint 2,
# at z = 0.275 m), and every point of its four bars lies within 0.41 m of it, while
# the upper arm (link 2) is a rigid 0.45 m link pivoting about that fixed shoulder
# point. The goal threads the upper arm through the 22 x 22 cm opening (arm
# stretched through the frame, end effector beyond it). The directions in which the
# upper arm passes through the opening form a patch that is completely surrounded by
# directions in which it hits a bar, so the upper arm can never swing into (or out
# of) the opening whatever joints 3 and 4 do: the set of (joint 1, joint 2) values
# of the goal is sealed off by link-2 collisions, and the start (arm raised, clear
# of the frame) lies outside it. Moved beyond the upper arm's reach (0.6 m away),
# the same frame can be reached through by the forearm.
name: s3
description: >
  4-DOF Kinova reaching through a window frame 0.25 m in front of its shoulder; the
  frame's bars are within the upper arm's length of the shoulder, so the upper arm
  can never swing into the opening and the goal (arm through the frame) is sealed off.
robot:
  type: example_robot_data
  name: kinova
joints:
  active: [j2s6s200_joint_1, j2s6s200_joint_2, j2s6s200_joint_3, j2s6s200_joint_4]
  locked: {j2s6s200_joint_5: 3.14159, j2s6s200_joint_6: 0.0}
obstacles:
  # Window frame in the plane y = 0.25 m: opening 0.22 m x 0.22 m centred at
  # (0, 0.25, 0.39) m, bars 4 cm x 4 cm.
  - {name: frame_top,    shape: box, size: [0.30, 0.04, 0.04], position: [0.0,   0.25, 0.52]}
  - {name: frame_bottom, shape: box, size: [0.30, 0.04, 0.04], position: [0.0,   0.25, 0.26]}
  - {name: frame_left,   shape: box, size: [0.04, 0.04, 0.22], position: [-0.13, 0.25, 0.39]}
  - {name: frame_right,  shape: box, size: [0.04, 0.04, 0.22], position: [0.13,  0.25, 0.39]}
# Start: upper arm vertical, forearm bent back (away from the frame).
start: [0.0, 3.1416, 1.5708, 0.0]
# Goal: arm stretched straight through the opening, 25 deg above horizontal.
goal: [0.0, 2.0071, 3.1416, 0.0]
resolution: 36
