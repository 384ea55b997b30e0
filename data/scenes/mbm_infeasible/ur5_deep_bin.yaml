# UR5 on a pedestal inside a deep bin (MotionBenchMaker box style): walls 2 cm thick with
# inner faces at |x|, |y| = 0.25 m, from the bin's floor (z = -0.9 m) up to z = 0.28 m;
# a part to pick on the bin's floor, a table outside. Infeasible because of the upper
# arm, as in ur5_table_hole: when it is horizontal (q2 = 0 or -pi) the point t along its
# axis is sqrt(0.136^2 + t^2) from the pan axis, beyond the bin's inner corners (0.354 m)
# once t > 0.33 m, within the 0.43 m the upper arm covers, at the lift axis's height
# (0.089 m, between the walls' bottom and top): a wall is hit for every pan angle. The
# start has the arm straight up out of the bin (q2 = -pi/2), the goal hangs it down to the
# part (q2 = +pi/2): every path passes q2 = 0. The ladder proves it at k = 2.
name: ur5_deep_bin
robot: {type: example_robot_data, name: ur5}
obstacles:
  - {name: bin_bottom, shape: box, size: [0.6, 0.6, 0.02], position: [0.0, 0.0, -0.91]}
  - {name: bin_front, shape: box, size: [0.02, 0.6, 1.18], position: [0.26, 0.0, -0.31]}
  - {name: bin_back, shape: box, size: [0.02, 0.6, 1.18], position: [-0.26, 0.0, -0.31]}
  - {name: bin_left, shape: box, size: [0.5, 0.02, 1.18], position: [0.0, 0.26, -0.31]}
  - {name: bin_right, shape: box, size: [0.5, 0.02, 1.18], position: [0.0, -0.26, -0.31]}
  - {name: part, shape: box, size: [0.08, 0.08, 0.06], position: [0.12, -0.12, -0.87]}
  - {name: table, shape: box, size: [0.6, 1.0, 0.04], position: [0.7, 0.0, 0.26]}
start: [0.0, -1.5708, 0.0, -1.5708, 0.0, 0.0]
goal: [0.0, 1.5708, 0.0, 0.0, 0.0, 0.0]
resolution: 36
