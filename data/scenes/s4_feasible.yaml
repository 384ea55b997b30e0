# Feasible counterpart of s4.yaml: the same shelf, cyan block, robot, start and goal,
# with red_right removed. The gripper, locked at 90 deg to the forearm (a hook that
# points +x), can now pass the opening to the right of the forearm, where red_right
# stood, and reach the cyan block: at 36 cells per joint the detector returns
# feasible with a 24-cell witness (every cell checked, about 90 s).
name: s4_feasible
description: >
  s4 without red_right: the gripper (a 90 deg hook) passes the opening to the right
  of the slot, so the cyan block can be reached.
robot:
  type: example_robot_data
  name: kinova
joints:
  active: [j2s6s200_joint_1, j2s6s200_joint_2, j2s6s200_joint_3, j2s6s200_joint_4]
  locked: {j2s6s200_joint_5: 1.5708, j2s6s200_joint_6: 1.5708}
obstacles:
  # Shelf: inside 0.84 m wide (x), 0.42 m deep (y = 0.20 .. 0.62), 0.24 m high
  # (z = 0.54 .. 0.78); 2 cm boards.
  - {name: shelf_bottom, shape: box, size: [0.88, 0.44, 0.02], position: [0, 0.42, 0.53]}
  - {name: shelf_top, shape: box, size: [0.88, 0.44, 0.02], position: [0, 0.42, 0.79]}
  - {name: shelf_back, shape: box, size: [0.88, 0.02, 0.28], position: [0, 0.63, 0.66]}
  - {name: shelf_left, shape: box, size: [0.02, 0.44, 0.28], position: [-0.43, 0.42, 0.66]}
  - {name: shelf_right, shape: box, size: [0.02, 0.44, 0.28], position: [0.43, 0.42, 0.66]}
  # The target: a 5 x 5 x 12 cm block standing on the bottom board.
  - {name: cyan_block, shape: box, size: [0.05, 0.05, 0.12], position: [0.315, 0.45, 0.6]}
  # Red block: 6 x 6 cm, the full opening height, just inside the opening, left of
  # the 19 cm slot (x = -0.095 .. 0.095); s4's red_right is removed.
  - {name: red_left, shape: box, size: [0.06, 0.06, 0.24], position: [-0.125, 0.23, 0.66]}
# Start: upper arm vertical, forearm pointing back (-y), well outside the shelf.
start: [0.0, 3.1416, 1.5708, 0.0]
# Goal: upper arm 18 deg forward, forearm horizontal through the slot, gripper
# pointing +x, open, its fingers either side of the cyan block 5 cm short of it.
goal: [-0.0873, 2.8193, 4.3901, 1.5708]
resolution: 36
