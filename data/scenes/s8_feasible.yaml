# S8, feasible variant (for the race): the same query, but the frame's near end (its two
# legs, apron and stretcher) stands 0.5 m further out, at x = 0.77 m, and the top is
# longer to match. The bars are now beyond link 3's reach, the goal lies inside the
# frame, and RRT-Connect finds a path; the nopath ladder proves nothing at any level.
name: s8_feasible
description: >
  S8 with the frame's near end moved 0.5 m outwards: the goal is inside the frame and
  reachable.
robot:
  type: example_robot_data
  name: panda
joints:
  active: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  locked: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
obstacles:
  - {name: floor, shape: box, size: [2.4, 2.0, 0.04], position: [0.0, 0.0, -0.02]}
  - {name: bench_top, shape: box, size: [1.74, 0.42, 0.04], position: [-0.08, 0.0, 1.1]}
  - {name: apron_near, shape: box, size: [0.04, 0.30, 0.04], position: [0.77, 0.0, 0.54]}
  - {name: leg_near_left,  shape: box, size: [0.04, 0.04, 1.08], position: [0.77, 0.17, 0.54]}
  - {name: leg_near_right, shape: box, size: [0.04, 0.04, 1.08], position: [0.77, -0.17, 0.54]}
  - {name: leg_far_left,   shape: box, size: [0.04, 0.04, 1.08], position: [-0.93, 0.17, 0.54]}
  - {name: leg_far_right,  shape: box, size: [0.04, 0.04, 1.08], position: [-0.93, -0.17, 0.54]}
  - {name: stretcher_near, shape: box, size: [0.04, 0.30, 0.04], position: [0.77, 0.0, 0.20]}
start: [0.0, -1.5708, 0.0, -0.5, 0.0, 3.4, 0.785]
goal: [0.0, 1.5708, 2.6, -1.6, 0.0, 3.2, 0.785]
resolution: 36
