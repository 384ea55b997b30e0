# UR5 under a low shelf board (2 cm, underside at z = 0.45 m, 0.7 x 0.7 m on four posts)
# with low tables in front and behind. Infeasible in joint space because of the upper
# arm: at lift q2 = -pi/2 it points straight up from the lift axis (0.136 m from the pan
# axis, at z = 0.089 m), and the upper arm reaches more than 0.43 m along its axis, above
# the board's underside, within 0.2 m of the pan axis: a collision for every pan angle.
# The start reaches forward under the board (q2 = -0.3), the goal backward "over the top"
# in joint space (q2 = -2.84); the lift's range [-2 pi, 2 pi] is an interval, so every
# path passes q2 = -pi/2. (The same hand pose with the pan turned by pi and q2 = -0.3 is
# another joint-space goal; this argument says nothing about it.) The ladder proves it
# at k = 2.
name: ur5_low_shelf
robot: {type: example_robot_data, name: ur5}
obstacles:
  - {name: floor, shape: box, size: [2.0, 2.0, 0.04], position: [0.0, 0.0, -0.02]}
  - {name: board, shape: box, size: [0.7, 0.7, 0.02], position: [0.0, 0.0, 0.46]}
  - {name: shelf_post_fl, shape: box, size: [0.03, 0.03, 0.45], position: [0.34, 0.34, 0.225]}
  - {name: shelf_post_fr, shape: box, size: [0.03, 0.03, 0.45], position: [0.34, -0.34, 0.225]}
  - {name: shelf_post_bl, shape: box, size: [0.03, 0.03, 0.45], position: [-0.34, 0.34, 0.225]}
  - {name: shelf_post_br, shape: box, size: [0.03, 0.03, 0.45], position: [-0.34, -0.34, 0.225]}
  - {name: table_front, shape: box, size: [0.4, 0.8, 0.04], position: [0.8, 0.0, 0.02]}
  - {name: table_back, shape: box, size: [0.4, 0.8, 0.04], position: [-0.8, 0.0, 0.02]}
start: [0.0, -0.3, 0.4, -1.67, -1.5708, 0.0]
goal: [0.0, -2.84, -0.4, -1.47, -1.5708, 0.0]
resolution: 36
