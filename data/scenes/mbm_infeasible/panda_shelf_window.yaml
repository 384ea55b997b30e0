# Panda in front of a shelf (MotionBenchMaker bookshelf style) whose compartment's front
# opening is at x = 0.25 m, |y| < 0.17 m, z 0.183-0.483 m, around the shoulder's height;
# the goal reaches into the compartment. Infeasible because of link 3 (the upper arm,
# as in S8): the shoulder (0, 0, 0.333) is a fixed point (joints 1 and 2 meet there) and
# the arm's axis points in a direction set by q1 and q2. The directions through the
# opening form a patch P; on its edge the axis meets the opening's rim (the boards'
# front edges) 0.29 to 0.34 m from the shoulder, where link 3 lies (it covers the axis
# from 0.195 to 0.37 m), so every direction on the edge of P is a collision, whatever
# q3 (which spins link 3 about the axis). The goal's axis points into P (the upper arm
# through the opening), the start's does not (arm raised, leaning back), and the axis
# moves continuously: every path crosses the edge of P. The ladder proves it at k = 3.
name: panda_shelf_window
robot: {type: example_robot_data, name: panda}
joints:
  active: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  locked: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
obstacles:
  - {name: floor, shape: box, size: [2.0, 2.0, 0.04], position: [0.0, 0.0, -0.02]}
  - {name: board_low, shape: box, size: [0.7, 0.9, 0.02], position: [0.6, 0.0, 0.173]}
  - {name: board_high, shape: box, size: [0.7, 0.9, 0.02], position: [0.6, 0.0, 0.493]}
  - {name: side_left, shape: box, size: [0.7, 0.02, 0.3], position: [0.6, 0.18, 0.333]}
  - {name: side_right, shape: box, size: [0.7, 0.02, 0.3], position: [0.6, -0.18, 0.333]}
  - {name: back, shape: box, size: [0.02, 0.9, 1.0], position: [0.96, 0.0, 0.5]}
  - {name: leg_left, shape: box, size: [0.04, 0.04, 0.16], position: [0.3, 0.43, 0.08]}
  - {name: leg_right, shape: box, size: [0.04, 0.04, 0.16], position: [0.3, -0.43, 0.08]}
start: [0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.785]
goal: [0.08, 1.23, -0.36, -0.67, -0.28, 0.12, 0.785]
resolution: 36
