# Panda under the roof ring of a cage (MotionBenchMaker cage style): four bars (2 cm) at
# z = 0.553 m (0.22 m above the shoulder) leave a square |x|, |y| < 0.14 m over the
# robot; four posts at the corners of the cage hold them. Infeasible because of link 3,
# as in panda_shelf_window: the directions in which the upper arm's axis passes through
# the square form a patch P around the vertical, and on its edge the axis meets a bar
# 0.26 to 0.30 m from the fixed shoulder (0, 0, 0.333), within link 3's stretch of the
# axis (0.195-0.37 m), whatever q3. The start has the upper arm upright through the ring
# (q2 = 0), the goal leans it forward by 1.0 rad (outside P, toward the table): every path
# crosses the edge of P. The ladder proves it at k = 3.
name: panda_cage_ring
robot: {type: example_robot_data, name: panda}
joints:
  active: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  locked: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
obstacles:
  - {name: floor, shape: box, size: [2.0, 2.0, 0.04], position: [0.0, 0.0, -0.02]}
  - {name: bar_front, shape: box, size: [0.02, 1.0, 0.02], position: [0.15, 0.0, 0.553]}
  - {name: bar_back, shape: box, size: [0.02, 1.0, 0.02], position: [-0.15, 0.0, 0.553]}
  - {name: bar_left, shape: box, size: [1.0, 0.02, 0.02], position: [0.0, 0.15, 0.553]}
  - {name: bar_right, shape: box, size: [1.0, 0.02, 0.02], position: [0.0, -0.15, 0.553]}
  - {name: post_fl, shape: box, size: [0.03, 0.03, 0.553], position: [0.5, 0.5, 0.2765]}
  - {name: post_fr, shape: box, size: [0.03, 0.03, 0.553], position: [0.5, -0.5, 0.2765]}
  - {name: post_bl, shape: box, size: [0.03, 0.03, 0.553], position: [-0.5, 0.5, 0.2765]}
  - {name: post_br, shape: box, size: [0.03, 0.03, 0.553], position: [-0.5, -0.5, 0.2765]}
  - {name: table, shape: box, size: [0.4, 0.8, 0.04], position: [0.9, 0.0, 0.08]}
start: [0.0, 0.0, 0.0, -0.5, 0.0, 1.0, 0.785]
goal: [0.0, 1.0, 0.0, -1.0, 0.0, 1.6, 0.785]
resolution: 36
