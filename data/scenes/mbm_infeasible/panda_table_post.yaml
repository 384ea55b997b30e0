name: panda_table_post
robot: {type: example_robot_data, name: panda}
joints:
  active: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  locked: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
obstacles:
  - {name: table, shape: box, size: [1.2, 0.6, 0.04], position: [0.0, 0.75, 0.1]}
  - {name: box, shape: box, size: [0.1, 0.1, 0.1], position: [0.3, 0.7, 0.17]}
  - {name: can, shape: cylinder, radius: 0.04, length: 0.12, position: [-0.25, 0.65, 0.18]}
  - {name: post, shape: box, size: [0.02, 0.02, 0.3], position: [0.0, -0.105, 0.3]}
start: [-1.5, 0.0, 0.0, -1.5, 0.0, 1.5, 0.785]
goal: [1.5, 0.3, 0.0, -2.0, 0.0, 2.3, 0.785]
resolution: 36
