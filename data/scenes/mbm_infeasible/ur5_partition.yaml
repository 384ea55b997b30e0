name: ur5_partition
robot: {type: example_robot_data, name: ur5}
obstacles:
  - {name: floor, shape: box, size: [2.0, 2.0, 0.04], position: [0.0, 0.0, -0.02]}
  - {name: wall_front, shape: box, size: [0.8, 0.02, 0.8], position: [0.52, 0.136, 0.4]}
  - {name: wall_back, shape: box, size: [0.8, 0.02, 0.8], position: [-0.65, 0.136, 0.4]}
  - {name: lintel, shape: box, size: [0.37, 0.02, 0.45], position: [-0.065, 0.136, 0.575]}
  - {name: table_left, shape: box, size: [0.8, 0.4, 0.04], position: [0.0, 0.8, 0.18]}
  - {name: box_left, shape: box, size: [0.12, 0.12, 0.12], position: [0.25, 0.75, 0.26]}
  - {name: table_right, shape: box, size: [0.8, 0.4, 0.04], position: [0.0, -0.8, 0.18]}
start: [-1.5, -0.6, 0.6, -1.5708, -1.5708, 0.0]
goal: [1.7, -0.6, 0.6, -1.5708, -1.5708, 0.0]
resolution: 36
