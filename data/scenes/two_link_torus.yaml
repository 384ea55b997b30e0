# The paper's Fig. 2: a two-link planar arm without joint limits, so its C-space is
# a torus. Infeasible by design: three posts stand within reach of link 1 at 0, 120
# and 240 deg. Link 1 can never sweep past a post, so the three posts cut the torus
# into three free components (one per sector), and the start (link 1 at 60 deg) and
# the goal (link 1 at 180 deg) lie in different sectors. A fourth post, out of link
# 1's reach, only blocks some elbow angles and does not change the count.
name: two_link_torus
description: >
  Two-link arm on a torus C-space; three posts cut it into three free components,
  start and goal in different ones.
robot:
  type: planar_chain
  links:
    - {length: 1.0, width: 0.08}
    - {length: 0.8, width: 0.08}
obstacles:
  - {name: post_0,   shape: box, size: [0.16, 0.16], position: [0.6, 0.0]}
  - {name: post_120, shape: box, size: [0.16, 0.16], position: [-0.3, 0.5196]}
  - {name: post_240, shape: box, size: [0.16, 0.16], position: [-0.3, -0.5196]}
  - {name: far_post, shape: cylinder, radius: 0.12, position: [1.1, 1.1]}
start: [1.0472, 0.5]
goal: [3.1416, -0.5]
resolution: 36
