name: panda_partition
robot: {type: example_robot_data, name: panda}
joints:
  active: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  locked: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
obstacles:
  - {name: floor, shape: box, size: [2.0, 2.0, 0.04], position: [0.0, 0.0, -0.02]}
  - {name: wall_front, shape: box, size: [0.8, 0.02, 1.0], position: [0.54, 0.0, 0.5]}
  - {name: wall_back, shape: box, size: [0.8, 0.02, 1.0], position: [-0.54, 0.0, 0.5]}
  - {name: lintel, shape: box, size: [0.28, 0.02, 0.5], position: [0.0, 0.0, 0.75]}
  - {name: table_left, shape: box, size: [0.8, 0.4, 0.04], position: [0.0, 0.75, 0.15]}
  - {name: box_left, shape: box, size: [0.1, 0.1, 0.1], position: [-0.25, 0.8, 0.22]}
  - {name: table_right, shape: box, size: [0.8, 0.4, 0.04], position: [0.0, -0.75, 0.15]}
start: [-1.3, 0.8, 0.0, -1.2, 0.0, 2.0, 0.785]
goal: [1.3, 0.8, 0.0, -1.2, 0.0, 2.0, 0.785]
resolution: 36
