# S2 (paper, Fig. 4b): a 4-DOF planar articulated arm among sparse obstacles.
# Infeasible by design: two posts stand 0.55 m from the base, one above it and one
# below it, inside the circle that link 1 (1.0 m) sweeps. Link 1 therefore cannot
# turn from the right half-plane to the left one, whatever the other joints do. The
# start has link 1 pointing right (q1 = 0), the goal pointing left (q1 = pi), so
# every path would have to swing link 1 through one of the posts.
name: s2
description: >
  4-DOF planar arm; two posts beside the base confine link 1 to one half-plane, and
  the goal needs link 1 in the other one.
robot:
  type: planar_chain
  links:
    - {length: 1.0, width: 0.1}
    - {length: 0.8, width: 0.1}
    - {length: 0.6, width: 0.1}
    - {length: 0.4, width: 0.1}
obstacles:
  - {name: post_up,   shape: box, size: [0.2, 0.2], position: [0.0, 0.55]}
  - {name: post_down, shape: box, size: [0.2, 0.2], position: [0.0, -0.55]}
  - {name: rock_right, shape: cylinder, radius: 0.25, position: [2.2, 0.9]}
  - {name: rock_left,  shape: box, size: [0.4, 0.6], position: [-2.1, -1.0], yaw: 0.4}
  - {name: wall_far,   shape: box, size: [0.3, 2.0], position: [2.9, -1.2]}
start: [0.0, 0.3, -0.6, 0.9]
goal: [3.1416, -0.4, 0.8, -0.5]
resolution: 36
