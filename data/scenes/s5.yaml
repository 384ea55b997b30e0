# S5 (paper, Fig. 4c): a 5-DOF planar articulated arm reaching for a goal.
# Infeasible by design: two posts stand 0.55 m to the left and right of the base,
# just below it, inside the circle that link 1 (1.0 m) sweeps. Link 1 therefore
# stays in the upper half-plane: it cannot swing under the base, whatever the
# other four joints do. The start has link 1 pointing up (q1 = pi/2) and the goal
# has it pointing down (q1 = -pi/2), so every path would turn link 1 through a post.
name: s5
description: >
  5-DOF planar arm; posts on both sides of the base keep link 1 above the base, and
  the goal needs link 1 pointing down.
robot:
  type: planar_chain
  links:
    - {length: 1.0, width: 0.1}
    - {length: 0.8, width: 0.1}
    - {length: 0.6, width: 0.1}
    - {length: 0.5, width: 0.1}
    - {length: 0.3, width: 0.1}
obstacles:
  - {name: post_left,  shape: box, size: [0.2, 0.2], position: [-0.55, -0.05]}
  - {name: post_right, shape: box, size: [0.2, 0.2], position: [0.55, -0.05]}
  - {name: shelf_top,  shape: box, size: [2.4, 0.15], position: [0.0, 3.0]}
  - {name: rock,       shape: cylinder, radius: 0.3, position: [-2.0, 1.2]}
  - {name: block,      shape: box, size: [0.5, 0.5], position: [1.9, -1.6], yaw: 0.3}
start: [1.5708, -0.9, 0.9, -0.9, 0.5]
goal: [-1.5708, 0.4, -0.5, 0.6, -0.3]
resolution: 36
