# UR5 mounted in a square hole (|x|, |y| < 0.22 m) of a table top (4 cm, z 0.069-0.109
# m, holding the shoulder-lift axis's height 0.089 m); a low shelf under the table and a
# bin on it. Infeasible because of the upper arm: at lift q2 = 0 or -pi it is horizontal,
# its axis starting at the lift axis (0.136 m from the pan axis) at right angles to that
# offset, so the point t along the axis is sqrt(0.136^2 + t^2) from the pan axis: beyond
# the hole's corners (0.311 m) once t > 0.28 m, and the upper arm covers its axis to
# 0.43 m. So at q2 = 0 (and -pi) the upper arm hits the table top for every pan angle.
# The start has the arm straight up (q2 = -pi/2, above the table), the goal hangs it down
# through the hole toward the low shelf (q2 = 1.2): every path passes q2 = 0. The ladder
# proves it at k = 2.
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
