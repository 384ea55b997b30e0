name: ur5_table_hole
robot: {type: example_robot_data, name: ur5}
obstacles:
  - {name: top_front, shape: box, size: [0.5, 1.4, 0.04], position: [0.47, 0.0, 0.089]}
  - {name: top_back, shape: box, size: [0.5, 1.4, 0.04], position: [-0.47, 0.0, 0.089]}
  - {name: top_left, shape: box, size: [0.44, 0.48, 0.04], position: [0.0, 0.46, 0.089]}
  - {name: top_right, shape: box, size: [0.44, 0.48, 0.04], position: [0.0, -0.46, 0.089]}
  - {name: shelf_low, shape: box, size: [0.6, 1.2, 0.03], position: [0.6, 0.0, -0.5]}
  - {name: bin, shape: box, size: [0.15, 0.15, 0.15], position: [0.4, 0.5, 0.185]}
start: [0.0, -1.5708, 0.0, -1.5708, 0.0, 0.0]
goal: [0.0, 1.2, 0.8, 0.0, 0.0, 0.0]
resolution: 36
