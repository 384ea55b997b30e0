# S7, feasible variant (for the race): the same query, but the shelf's front panel has
# been taken off and stands on the table to the left of the shelf (every panel board
# moved 0.8 m along -x). The compartment is open towards the robot and RRT-Connect
# finds a path; the nopath ladder proves nothing at any level.
name: s7_feasible
description: >
  S7 with the shelf's front panel moved aside: the compartment is open and the goal is
  reachable.
robot:
  type: example_robot_data
  name: ur5
joints:
  bounds:
    shoulder_pan_joint: [-3.14159265, 3.14159265]
    shoulder_lift_joint: [-3.14159265, 3.14159265]
    elbow_joint: [-3.14159265, 3.14159265]
    wrist_1_joint: [-3.14159265, 3.14159265]
    wrist_2_joint: [-3.14159265, 3.14159265]
    wrist_3_joint: [-3.14159265, 3.14159265]
obstacles:
  - {name: table, shape: box, size: [2.4, 1.8, 0.04], position: [0.0, 0.3, -0.02]}
  - {name: green_object, shape: box, size: [0.05, 0.05, 0.06], position: [0.45, 0.109, 0.03]}
  # The front panel's four boards, 0.8 m to the left of where S7 has them.
  - {name: panel_left,   shape: box, size: [0.319, 0.2, 0.45], position: [-1.04, 0.63, 0.225]}
  - {name: panel_right,  shape: box, size: [0.321, 0.2, 0.45], position: [-0.5905, 0.63, 0.225]}
  - {name: panel_bottom, shape: box, size: [0.13, 0.2, 0.024], position: [-0.816, 0.63, 0.012]}
  - {name: panel_top,    shape: box, size: [0.13, 0.2, 0.296], position: [-0.816, 0.63, 0.302]}
  - {name: shelf_left,  shape: box, size: [0.02, 0.42, 0.45], position: [-0.39, 0.94, 0.225]}
  - {name: shelf_right, shape: box, size: [0.02, 0.42, 0.45], position: [0.36, 0.94, 0.225]}
  - {name: shelf_back,  shape: box, size: [0.77, 0.02, 0.45], position: [-0.015, 1.14, 0.225]}
  - {name: shelf_top,   shape: box, size: [0.77, 0.63, 0.02], position: [-0.015, 0.835, 0.46]}
start: [0.0, -1.1837, 2.2345, -2.6216, -1.5708, 0.0]
goal: [1.5708, 0.0, 0.0, -1.5708, 0.0, 0.0]
resolution: 36
