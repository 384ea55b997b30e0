# S1 (paper, Fig. 4a): a rectangular robot that translates and rotates (x, y, theta)
# in a 34 x 20 unit room split in two by a wall.
# Infeasible by design: the only door in the wall is 1.2 units wide, and the robot
# is 4 units long and 1.6 units wide, so it cannot pass in any orientation. The
# start is in the left half and the goal in the right half. The rotation-axis rule
# applies: wherever the robot's centre is inside the wall, every theta collides.
name: s1
description: >
  Planar rectangle (x, y, theta) in two rooms joined by a door narrower than the
  robot.
robot:
  type: planar_body
  length: 4.0
  width: 1.6
joints:
  bounds:
    x: [0.0, 34.0]
    y: [0.0, 20.0]
obstacles:
  - {name: outer_bottom, shape: box, size: [34.0, 1.0], position: [17.0, -0.5]}
  - {name: outer_top,    shape: box, size: [34.0, 1.0], position: [17.0, 20.5]}
  - {name: outer_left,   shape: box, size: [1.0, 20.0], position: [-0.5, 10.0]}
  - {name: outer_right,  shape: box, size: [1.0, 20.0], position: [34.5, 10.0]}
  - {name: wall_lower,   shape: box, size: [2.0, 11.4], position: [17.0, 5.7]}
  - {name: wall_upper,   shape: box, size: [2.0, 7.4],  position: [17.0, 16.3]}
  - {name: crate,        shape: box, size: [3.0, 3.0],  position: [7.0, 14.0], yaw: 0.5}
  - {name: pillar,       shape: cylinder, radius: 1.5,  position: [26.0, 6.0]}
start: [5.0, 5.0, 0.0]
goal: [28.0, 15.0, 1.5708]
resolution: [34, 20, 36]
