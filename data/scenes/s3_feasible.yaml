# S3, feasible variant (paper, Section "Feasible plan experiments"): the same window
# frame translated away from the base, to y = 0.6 m, beyond the upper arm's reach
# (0.45 m), and raised so that the stretched arm's forearm passes through its
# opening. The upper arm no longer meets the bars; the forearm and hand can thread
# through the opening, through a narrow passage in C-space.
name: s3_feasible
description: >
  4-DOF Kinova reaching through a window frame 0.6 m in front of it, beyond the
  upper arm's reach: feasible through a narrow passage.
robot:
  type: example_robot_data
  name: kinova
joints:
  active: [j2s6s200_joint_1, j2s6s200_joint_2, j2s6s200_joint_3, j2s6s200_joint_4]
  locked: {j2s6s200_joint_5: 3.14159, j2s6s200_joint_6: 0.0}
obstacles:
  # Window frame in the plane y = 0.6 m: opening 0.22 m x 0.22 m centred at
  # (0.01, 0.6, 0.555) m, bars 4 cm x 4 cm.
  - {name: frame_top,    shape: box, size: [0.30, 0.04, 0.04], position: [0.01,  0.6,  0.685]}
  - {name: frame_bottom, shape: box, size: [0.30, 0.04, 0.04], position: [0.01,  0.6,  0.425]}
  - {name: frame_left,   shape: box, size: [0.04, 0.04, 0.22], position: [-0.12, 0.6,  0.555]}
  - {name: frame_right,  shape: box, size: [0.04, 0.04, 0.22], position: [0.14,  0.6,  0.555]}
# Start: upper arm vertical, forearm bent back (away from the frame).
start: [0.0, 3.1416, 1.5708, 0.0]
# Goal: arm stretched straight through the opening, 25 deg above horizontal.
goal: [0.0, 2.0071, 3.1416, 0.0]
resolution: 36
