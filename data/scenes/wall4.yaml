# wall4 (stress scene, issue 7): a 4-DOF planar arm whose free C-space is cut into
# two large halves by a thin sheet of C-obstacle that depends on all four joints.
# The arm is a small three-link wrist (0.06 + 0.05 + 0.04 m, joint limits below)
# carrying a long tool (link 4, 2.0 m, 3 cm wide) under a thin wall
# (y in [1.80, 1.84] m, x in [-0.7, 0.7] m). Joint 4 sits within 0.15 m of the
# base whatever joints 1-3 do, so whenever the tool's absolute angle
# phi = q1 + q2 + q3 + q4 lies within 14 deg of straight up (pi/2), the tool
# reaches y >= 2.0 cos(14 deg) - 0.15 + 0.015 = 1.805 m and crosses the wall's
# underside within 0.15 + 1.95 tan(14 deg) = 0.64 m of the base's x: it hits the
# wall. Links 1-3 never reach it.
# Infeasible by design: the joint limits keep phi within [-3.6, 6.74] rad, so
# phi = pi/2 is the only "tool straight up" angle the arm can take, and a path from
# the start (tool pointing right, phi = 0) to the goal (tool pointing left,
# phi = pi) would have to turn phi through pi/2, where the tool hits the wall.
# Each half (phi below / above the sheet) holds about 40% of the C-space; the sheet
# is the band around the diagonal hyperplane phi = pi/2 (14 to about 27 deg on each
# side, depending on where joint 4 sits, about 20% of the cells). Only link 4 can
# collide, so no link-prefix SpeedUp box covers any of it: every cell of its
# surface needs a check of its own. On the grid, one cell step changes phi by at
# most 5 + 3 x 3.8 = 16.5 deg at 36 cells per joint (8.3 deg at 72), less than the
# band's 28 deg, so the grid separates start and goal too (brute force at 30 and
# 36 cells per joint: two components of equal size).
name: wall4
description: >
  4-DOF planar arm (small wrist, long tool) under a thin wall; the tool cannot point
  straight up, and the joint limits keep it from turning the other way round, so the
  free C-space splits into two halves along a sheet that depends on all four joints.
robot:
  type: planar_chain
  links:
    - {length: 0.06, width: 0.03}
    - {length: 0.05, width: 0.03}
    - {length: 0.04, width: 0.03}
    - {length: 2.0, width: 0.03}
joints:
  bounds:
    joint1: [0.0, 3.1416]
    joint2: [-1.2, 1.2]
    joint3: [-1.2, 1.2]
    joint4: [-1.2, 1.2]
obstacles:
  - {name: wall, shape: box, size: [1.4, 0.04], position: [0.0, 1.82]}
start: [1.0, -0.4, -0.3, -0.3]
goal: [2.1, 0.4, 0.3, 0.3416]
resolution: 36
