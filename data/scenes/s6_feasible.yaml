# S6, feasible variant (paper, Section "Feasible plan experiments"): the same window
# frame moved away from the base, to x = -0.6 m, beyond the upper arm's reach, and
# raised so that the stretched arm passes through its opening. The passage is wider
# than in S3's feasible variant, as in the paper.
name: s6_feasible
description: >
  5-DOF Kinova reaching through a window frame 0.6 m to its left, beyond the upper
  arm's reach: feasible.
robot:
  type: example_robot_data
  name: kinova
joints:
  active: [j2s6s200_joint_1, j2s6s200_joint_2, j2s6s200_joint_3, j2s6s200_joint_4, j2s6s200_joint_5]
  locked: {j2s6s200_joint_6: 0.0}
obstacles:
  # Window frame in the plane x = -0.6 m: opening 0.22 m (y) x 0.24 m (z) centred
  # at (-0.6, 0.01, 0.622) m, bars 4 cm x 4 cm.
  - {name: frame_top,    shape: box, size: [0.04, 0.30, 0.04], position: [-0.6,   0.01, 0.762]}
  - {name: frame_bottom, shape: box, size: [0.04, 0.30, 0.04], position: [-0.6,   0.01, 0.482]}
  - {name: frame_back,   shape: box, size: [0.04, 0.04, 0.24], position: [-0.6,  -0.12, 0.622]}
  - {name: frame_front,  shape: box, size: [0.04, 0.04, 0.24], position: [-0.6,   0.14, 0.622]}
# Start: upper arm vertical, forearm bent forward-right, away from the frame.
start: [0.0, 3.1416, 4.7124, 0.0, 3.1416]
# Goal: arm stretched through the opening 30 deg above horizontal, wrist bent 30 deg.
goal: [-1.5708, 2.0944, 3.1416, 0.0, 2.618]
resolution: 36
