# UR5 mounted in the doorway of a partition wall (2 cm thick), tables on either side.
# Infeasible because of the upper arm. The UR5's shoulder-lift axis passes through
# P = (-0.136 sin q1, 0.136 cos q1, 0.089) m, and the upper arm (moved by the pan and
# lift joints only) swings in the vertical plane through P perpendicular to the 0.136 m
# offset: at pan q1 = 0 that is the plane
# y = 0.136 m, where the wall stands, with a doorway x in [-0.25, 0.12] m below a lintel
# at z = 0.35 m. The upper arm covers its axis from P out to 0.43 m, and every ray in
# that plane from P = (0, 0.136, 0.089) leaves the doorway within 0.37 m (its farthest
# corner, (-0.25, 0.35), is 0.36 m away; rays pointing down leave it through the floor):
# at q1 = 0 the upper arm hits the wall, the lintel or the floor for every lift angle.
# The pan's range [-2 pi, 2 pi] is an interval, so every path from the start (q1 = -1.5,
# hand over the -y table) to the goal (q1 = +1.7, over the +y table) passes q1 = 0. The
# ladder proves it at k = 2.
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
