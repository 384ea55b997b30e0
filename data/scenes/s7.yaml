# S7 (paper, Fig. higherd a and Table 4): the 6-DOF UR5 of example-robot-data picks the
# green object from the table and must place it inside a shelf. All six joints are
# active, bounded to [-pi, pi] so the grid is not 4 pi wide.
# Infeasible by design, because of link 3 (the forearm). The shelf's only opening is a
# 13 cm square port through its 0.2 m thick front panel. The goal has the arm stretched
# straight (elbow at 0) and pointing into the port: the forearm, a tube of 4 cm radius,
# lies in the port with 2.5 cm clearance, and the wrist and hand are in the compartment
# behind it. To get there, the forearm would have to slide into the port along its own
# axis. But with the arm straight, the forearm points along the upper arm, away from
# the shoulder, and the elbow moves on a sphere about the shoulder: none of its motions
# carries it along the forearm's axis. Each one turns the forearm or shifts it
# sideways, and after a few degrees the forearm hits a board of the panel. So the goal sits in a small pocket of free
# configurations of joints 1-3, walled in by forearm collisions, whatever joints 4-6 do.
# Links 1 and 2 alone never touch the panel (the upper arm, 0.49 m long with its
# housings, ends in front of it), so `ladder` proves it at k = 3 and not before.
name: s7
description: >
  6-DOF UR5 placing an object in a shelf whose only opening is a narrow port in a thick
  front panel; the goal has the straight arm's forearm in the port, and the forearm can
  never slide into it, because the elbow cannot move along the port's axis.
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
  # The shelf's front panel, 0.2 m thick (y from 0.53 to 0.73 m), made of four boards
  # around the port: x from -0.081 to 0.049 m, z from 0.024 to 0.154 m (13 cm square),
  # centred on the goal's forearm axis (x = -0.016 m, z = 0.089 m).
  - {name: panel_left,   shape: box, size: [0.319, 0.2, 0.45], position: [-0.2405, 0.63, 0.225]}
  - {name: panel_right,  shape: box, size: [0.321, 0.2, 0.45], position: [0.2095, 0.63, 0.225]}
  - {name: panel_bottom, shape: box, size: [0.13, 0.2, 0.024], position: [-0.016, 0.63, 0.012]}
  - {name: panel_top,    shape: box, size: [0.13, 0.2, 0.296], position: [-0.016, 0.63, 0.302]}
  # The compartment behind the panel: sides, back and top (the table is its floor).
  - {name: shelf_left,  shape: box, size: [0.02, 0.42, 0.45], position: [-0.39, 0.94, 0.225]}
  - {name: shelf_right, shape: box, size: [0.02, 0.42, 0.45], position: [0.36, 0.94, 0.225]}
  - {name: shelf_back,  shape: box, size: [0.77, 0.02, 0.45], position: [-0.015, 1.14, 0.225]}
  - {name: shelf_top,   shape: box, size: [0.77, 0.63, 0.02], position: [-0.015, 0.835, 0.46]}
# Start: the hand above the green object, tool pointing down (grasping it).
start: [0.0, -1.1837, 2.2345, -2.6216, -1.5708, 0.0]
# Goal: arm stretched straight along +y, forearm in the port, hand in the compartment.
goal: [1.5708, 0.0, 0.0, -1.5708, 0.0, 0.0]
resolution: 36
