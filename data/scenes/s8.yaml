# S8 (paper, Fig. higherd b and Table 4): the 7-DOF Panda of example-robot-data (joints
# 1-7 active, fingers locked at 2 cm) stands on the floor inside a workbench frame and
# must reach from inside the frame to outside it through the opening at the frame's
# near end (between the two near legs, under the apron and above the stretcher).
# Infeasible by design, because of link 3: the end of the upper arm with the elbow
# housing, 0.2 to 0.37 m from the shoulder. The near end stands 0.25 m in front of the
# shoulder and every bar around the opening (legs, apron, stretcher) lies 0.27 to 0.35 m
# from it, within link 3's reach, while links 1 and 2 stay within about 0.24 m of the
# shoulder and touch nothing. The upper arm pivots about the fixed shoulder, so, as the
# frame in S6 does for the Kinova's link 2, the directions in which link 3 passes
# through the opening form a patch completely surrounded by directions in which it hits
# a bar: the goal (upper arm through the opening, forearm raised outside the frame) is
# sealed off in the C-space of joints 1-3, whatever joints 4-7 do. `ladder` skips
# levels 1 and 2 (nothing can collide there) and proves it at k = 3.
name: s8
description: >
  7-DOF Panda inside a workbench frame reaching out through the opening at its near end;
  the bars around the opening are within reach of link 3 from the shoulder, so the
  upper arm can never swing into the opening.
robot:
  type: example_robot_data
  name: panda
joints:
  active: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  locked: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
obstacles:
  # The workbench frame: top at 1.1 m, legs 4 cm square. Its near end (x = 0.27 m, 0.25
  # m in front of the shoulder) has an apron at 0.54 m and a stretcher at 0.20 m: the
  # opening between them and the near legs is 0.30 m wide (y) and 0.30 m tall (z from
  # 0.22 to 0.52 m).
  - {name: floor, shape: box, size: [2.4, 2.0, 0.04], position: [0.0, 0.0, -0.02]}
  - {name: bench_top, shape: box, size: [1.24, 0.42, 0.04], position: [-0.33, 0.0, 1.1]}
  - {name: apron_near, shape: box, size: [0.04, 0.30, 0.04], position: [0.27, 0.0, 0.54]}
  - {name: leg_near_left,  shape: box, size: [0.04, 0.04, 1.08], position: [0.27, 0.17, 0.54]}
  - {name: leg_near_right, shape: box, size: [0.04, 0.04, 1.08], position: [0.27, -0.17, 0.54]}
  - {name: leg_far_left,   shape: box, size: [0.04, 0.04, 1.08], position: [-0.93, 0.17, 0.54]}
  - {name: leg_far_right,  shape: box, size: [0.04, 0.04, 1.08], position: [-0.93, -0.17, 0.54]}
  - {name: stretcher_near, shape: box, size: [0.04, 0.30, 0.04], position: [0.27, 0.0, 0.20]}
# Start: inside the frame, upper arm pointing back under the top.
start: [0.0, -1.5708, 0.0, -0.5, 0.0, 3.4, 0.785]
# Goal: upper arm through the near opening, forearm raised outside the frame.
goal: [0.0, 1.5708, 2.6, -1.6, 0.0, 3.2, 0.785]
resolution: 36
