# thin4 (stress scene, issue 7): the paper's thin-obstacle variant of S3 (its
# 4/11-volume frame). The 4-DOF Kinova (j2s6s200, joints 1-4 active, joints 5 and 6
# locked straight) reaches inside a window frame whose bars are 2.5 cm thick
# instead of S3's 4 cm (volume 4/11 of S3's frame: 6.1e-4 instead of 1.66e-3 m^3),
# around the same 22 x 22 cm opening centred at (0, 0.25, 0.39) m.
# Infeasible by design, for S3's reason: the frame stands 0.25 m in front of the
# shoulder (joint 2, at z = 0.275 m), and every point of its bars lies within
# 0.39 m of it (farthest corner (0.135, 0.2625, 0.525) m), while the upper arm
# (link 2) is a rigid 0.45 m link pivoting about that fixed shoulder point. The
# bars still form a closed loop, so the directions in which the upper arm passes
# through the opening form a patch completely surrounded by directions in which it
# hits a bar: the upper arm can never swing into (or out of) the opening, whatever
# joints 3 and 4 do, and the goal (arm stretched through the frame) is sealed off
# from the start (arm raised). The bars' C-obstacle band for link 2 is about
# (2.5 cm bar + 8 cm link) / 0.35 m = 17 deg wide, several cells at 36 or 72 cells
# per joint, but a far smaller share of the C-space than S3's: random samples rarely
# hit it (the paper's point about thin obstacles).
name: thin4
description: >
  S3 with thin bars (2.5 cm instead of 4 cm, 4/11 of the frame's volume, the same
  22 x 22 cm opening): the upper arm still can never swing into the opening, but the
  bars' C-obstacle is thin, so random samples rarely hit it.
robot:
  type: example_robot_data
  name: kinova
joints:
  active: [j2s6s200_joint_1, j2s6s200_joint_2, j2s6s200_joint_3, j2s6s200_joint_4]
  locked: {j2s6s200_joint_5: 3.14159, j2s6s200_joint_6: 0.0}
obstacles:
  # Window frame in the plane y = 0.25 m: opening 0.22 m x 0.22 m centred at
  # (0, 0.25, 0.39) m, bars 2.5 cm x 2.5 cm.
  - {name: frame_top,    shape: box, size: [0.27, 0.025, 0.025], position: [0.0,     0.25, 0.5125]}
  - {name: frame_bottom, shape: box, size: [0.27, 0.025, 0.025], position: [0.0,     0.25, 0.2675]}
  - {name: frame_left,   shape: box, size: [0.025, 0.025, 0.22], position: [-0.1225, 0.25, 0.39]}
  - {name: frame_right,  shape: box, size: [0.025, 0.025, 0.22], position: [0.1225,  0.25, 0.39]}
# Start: upper arm vertical, forearm bent back (away from the frame).
start: [0.0, 3.1416, 1.5708, 0.0]
# Goal: arm stretched straight through the opening, 25 deg above horizontal.
goal: [0.0, 2.0071, 3.1416, 0.0]
resolution: 36
