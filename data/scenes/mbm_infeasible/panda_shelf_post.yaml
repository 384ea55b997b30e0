name: panda_shelf_post
robot: {type: example_robot_data, name: panda}
joints:
  active: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  locked: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
obstacles:
  - {name: post, shape: box, size: [0.02, 0.02, 0.16], position: [0.105, 0.0, 0.23]}
  - {name: shelf_bottom, shape: box, size: [0.3, 0.8, 0.02], position: [0.75, 0.0, 0.3]}
  - {name: shelf_middle, shape: box, size: [0.3, 0.8, 0.02], position: [0.75, 0.0, 0.7]}
  - {name: shelf_top, shape: box, size: [0.3, 0.8, 0.02], position: [0.75, 0.0, 1.1]}
  - {name: shelf_left, shape: box, size: [0.3, 0.02, 0.8], position: [0.75, 0.4, 0.7]}
  - {name: shelf_right, shape: box, size: [0.3, 0.02, 0.8], position: [0.75, -0.4, 0.7]}
  - {name: shelf_back, shape: box, size: [0.02, 0.8, 0.8], position: [0.91, 0.0, 0.7]}
  - {name: book, shape: box, size: [0.15, 0.04, 0.2], position: [0.75, 0.25, 0.41]}
  - {name: side_table, shape: box, size: [0.5, 0.5, 0.04], position: [-0.5, 0.45, 0.05]}
start: [0.0, 0.4, 0.0, -1.8, 0.0, 3.4, 0.785]
goal: [2.6, 0.4, 0.0, -2.0, 0.0, 2.4, 0.785]
resolution: 36
