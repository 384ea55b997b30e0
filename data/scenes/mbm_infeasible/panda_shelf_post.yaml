# Panda between a bookshelf in front and a low side table behind-left (MotionBenchMaker
# bookshelf style), with a thin post (2 cm square, z 0.15-0.31 m) at (0.105, 0) m beside
# the shoulder. Infeasible because of link 1, as in panda_table_post: the joint-2
# housing of link 1 (0.129 m from joint 1's axis) points at the post at q1 = pi/2
# (link 1 alone collides for q1 in [0.92, 2.22] rad), and joint 1's limits (+-2.897 rad)
# keep it from going round the other way. Start q1 = 0 (hand in the shelf's lower
# compartment), goal q1 = 2.6 (hand over the side table): every path passes q1 = pi/2.
# The ladder proves it at k = 1.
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
