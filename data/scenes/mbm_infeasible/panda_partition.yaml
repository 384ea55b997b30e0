# Panda mounted in the doorway of a partition wall (2 cm thick, in the plane y = 0, which
# holds joint 1's axis), with a table on either side. The doorway is |x| < 0.14 m wide
# and reaches up to z = 0.50 m (a lintel above). Infeasible because of the upper arm:
# the shoulder (0, 0, 0.333) lies on joint 1's axis and joint 2 swings the arm in the
# vertical plane of azimuth q1, so at q1 = 0 the arm's axis lies in the wall's plane
# whatever q2 and q3 are (q3 spins link 3 about that axis). Links 2 and 3 cover the axis
# from the shoulder out to 0.37 m, and every ray in that plane from the shoulder leaves
# the doorway within 0.37 m (its farthest points, the lower corners (+-0.14, 0) m, are
# 0.36 m away; the lintel's corners 0.22 m): at q1 = 0 the arm crosses a wall or the
# lintel for every q2. Start q1 = -1.3 (hand over the -y table), goal q1 = +1.3 (over
# the +y table): every path passes q1 = 0. The ladder proves it at k = 2.
name: panda_partition
robot: {type: example_robot_data, name: panda}
joints:
  active: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  locked: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
obstacles:
  - {name: floor, shape: box, size: [2.0, 2.0, 0.04], position: [0.0, 0.0, -0.02]}
  - {name: wall_front, shape: box, size: [0.8, 0.02, 1.0], position: [0.54, 0.0, 0.5]}
  - {name: wall_back, shape: box, size: [0.8, 0.02, 1.0], position: [-0.54, 0.0, 0.5]}
  - {name: lintel, shape: box, size: [0.28, 0.02, 0.5], position: [0.0, 0.0, 0.75]}
  - {name: table_left, shape: box, size: [0.8, 0.4, 0.04], position: [0.0, 0.75, 0.15]}
  - {name: box_left, shape: box, size: [0.1, 0.1, 0.1], position: [-0.25, 0.8, 0.22]}
  - {name: table_right, shape: box, size: [0.8, 0.4, 0.04], position: [0.0, -0.75, 0.15]}
start: [-1.3, 0.8, 0.0, -1.2, 0.0, 2.0, 0.785]
goal: [1.3, 0.8, 0.0, -1.2, 0.0, 2.0, 0.785]
resolution: 36
