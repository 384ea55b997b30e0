# Resolution benchmark (paper, Section "Computing delta*", Fig. 3): a robot arm and a
# spherical obstacle of radius 0.1 m, on which the paper compares Algorithm 4 (200 points
# sampled on the sphere's surface: 7.54 deg in 15 s) with the direct numerical
# evaluation of eq. delta_star (80,000 random configurations: 6.97 deg in 170 s).
# `nopath resolution data/scenes/sphere_delta.yaml` prints ours beside those.
# The arm is the Kinova j2s6s200 with joints 1-4 active (the paper's 4-DOF arm), the
# wrist joints 5 and 6 locked.
# NOT infeasible, unlike the other bundled scenes: this is a resolution benchmark, not an
# infeasibility query. Start and goal are collision-free and lie on the same side of the
# sphere, so a plan exists.
name: sphere_delta
description: >
  Kinova arm (joints 1-4) and a sphere of radius 0.1 m: the paper's delta* benchmark
  (Fig. 3). Feasible; used to compare Algorithm 4 with the numerical delta*.
robot:
  type: example_robot_data
  name: kinova
joints:
  active: [j2s6s200_joint_1, j2s6s200_joint_2, j2s6s200_joint_3, j2s6s200_joint_4]
  locked: {j2s6s200_joint_5: 3.14159, j2s6s200_joint_6: 0.0}
obstacles:
  - {name: sphere, shape: sphere, radius: 0.1, position: [0.35, 0.25, 0.35]}
start: [0.0, 3.14159, 3.14159, 0.0]
goal: [-0.8, 2.6, 2.0, 0.5]
resolution: 36
