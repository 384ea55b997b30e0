# Paper S4 (Fig. experiments2b): the 4-DOF Kinova (j2s6s200, joints 1-4 active)
# trying to grasp the cyan block inside a shelf from a position outside the shelf.
# Joint 5 is locked at 90 deg, so the gripper sticks out sideways from the forearm
# like a hook (0.27 m from the forearm axis, a 0.21 m x 0.07 m plate with joint 6
# locked so the fingers spread along the forearm); joint 4 only spins the hook
# about the forearm axis. The goal holds the gripper, pointing right, around the
# cyan block (forearm through the opening, gripper inside behind the red blocks).
# Infeasible by design: the two red blocks stand in the shelf opening and leave a
# 19 cm wide slot between them (full opening height). The forearm (8 cm) fits the
# slot, the hook does not: pointing right or left it is 0.27 m long and hits a red
# block; turned up or down it is taller than the 24 cm shelf, whose top and bottom
# boards close the slot above and below; and it cannot turn between the two once
# inside, for the same reason. So the gripper can never pass the opening next to
# the forearm in the slot, and the forearm cannot move sideways out of the slot
# past a red block. Removing red_right lets the hook, pointing right, enter beside
# the slot (feasible); removing red_left lets the forearm enter left of the slot
# and then sweep right to the goal (also feasible).
name: s4
description: >
  4-DOF Kinova with its gripper locked at 90 deg (a hook) reaching for a cyan block
  in a 24 cm high shelf; two red blocks leave a 19 cm slot in the opening that takes
  the forearm but not the hook, so the gripper can never get past the opening.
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
  # Red blocks: 6 x 6 cm, the full opening height, just inside the opening,
  # 19 cm apart (x = -0.095 .. 0.095 is the slot).
  - {name: red_left, shape: box, size: [0.06, 0.06, 0.24], position: [-0.125, 0.23, 0.66]}
  - {name: red_right, shape: box, size: [0.06, 0.06, 0.24], position: [0.125, 0.23, 0.66]}
# Start: upper arm vertical, forearm pointing back (-y), well outside the shelf.
start: [0.0, 3.1416, 1.5708, 0.0]
# Goal: upper arm 18 deg forward, forearm horizontal through the slot, gripper
# pointing +x, open, its fingers either side of the cyan block 5 cm short of it.
goal: [-0.0873, 2.8193, 4.3901, 1.5708]
resolution: 36
