# longway3 (stress scene, issue 13): a 3-DOF planar arm without joint limits whose
# only passage goes the long way round joint 1. A post stands 0.5 m from the base at
# 45 deg, inside the circle link 1 (1.0 m) sweeps, so link 1 can never pass 45 deg.
# The start has link 1 pointing right (q1 = 0), the goal pointing up (q1 = pi/2):
# the short way (through 45 deg) is blocked, and every path turns q1 the long way
# round, through -90 and 180 deg (270 deg in all). Feasible by design: nothing else
# is within reach, and links 2 and 3 can follow link 1 round (brute force at 8 and 12
# cells per joint in tests/test_longway.py: start and goal in one component).
# Floods that grow toward the other end by the shortest wrapped distance fill the
# dead end next to the post first.
name: longway3
description: >
  3-DOF planar arm without joint limits; a post beside the base blocks joint 1's
  short way from start to goal, so the only passage goes the long way round.
robot:
  type: planar_chain
  links:
    - {length: 1.0, width: 0.1}
    - {length: 0.8, width: 0.1}
    - {length: 0.6, width: 0.1}
obstacles:
  - {name: post, shape: box, size: [0.2, 0.2], position: [0.3536, 0.3536]}
start: [0.0, 0.3, -0.6]
goal: [1.5708, -0.4, 0.8]
resolution: 36
