# Panda under a camera mount: a 0.3 x 0.3 m plate (underside at z = 0.50 m) on a pole
# above joint 1's axis, bins on the floor in front and behind. Infeasible because of
# link 2: at q2 = 0 the upper arm is upright for every q1 (the shoulder (0, 0, 0.333)
# lies on joint 1's axis), and link 2 then reaches from the shoulder up to z = 0.527 m
# within 0.06 m of the axis, through the plate's underside (link 3 reaches higher still):
# a collision for every q1. The start leans the arm forward (q2 = +1.0), the goal
# backward (q2 = -1.0), so every path passes q2 = 0 (intermediate value theorem). The
# ladder proves it at k = 2.
name: panda_camera_mount
robot: {type: example_robot_data, name: panda}
joints:
  active: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  locked: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
obstacles:
  - {name: floor, shape: box, size: [2.0, 2.0, 0.04], position: [0.0, 0.0, -0.02]}
  - {name: mount_plate, shape: box, size: [0.3, 0.3, 0.02], position: [0.0, 0.0, 0.51]}
  - {name: mount_pole, shape: box, size: [0.03, 0.03, 1.0], position: [0.0, 0.0, 1.02]}
  - {name: camera, shape: box, size: [0.1, 0.1, 0.06], position: [0.0, 0.0, 0.55]}
  - {name: bin_front, shape: box, size: [0.3, 0.4, 0.12], position: [0.95, 0.0, 0.06]}
  - {name: bin_back, shape: box, size: [0.3, 0.4, 0.12], position: [-0.95, 0.0, 0.06]}
start: [0.0, 1.0, 0.0, -1.2, 0.0, 2.0, 0.785]
goal: [0.0, -1.0, 2.8, -1.2, 0.0, 2.0, 0.785]
resolution: 36
