# Panda at a table (MotionBenchMaker table_pick style) with a thin post (2 cm square,
# z 0.15-0.45 m) at (0, -0.105) m, beside the shoulder. Infeasible because of link 1,
# which joint 1 alone moves: it carries the joint-2 housing, which sticks out 0.129 m
# from joint 1's axis on its -y side, so at q1 = 0 the housing overlaps the post (link 1
# alone collides for |q1| <= 0.67 rad), whatever the other joints do. Joint 1's limits
# (+-2.897 rad) do not let it turn the other way round, so every path from q1 = -1.5
# (start: the arm over the floor on the -y side) to q1 = +1.5 (goal: over the table on
# the +y side) passes q1 = 0 (intermediate value theorem). The ladder proves it at k = 1.
name: panda_table_post
robot: {type: example_robot_data, name: panda}
joints:
  active: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  locked: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
obstacles:
  - {name: table, shape: box, size: [1.2, 0.6, 0.04], position: [0.0, 0.75, 0.1]}
  - {name: box, shape: box, size: [0.1, 0.1, 0.1], position: [0.3, 0.7, 0.17]}
  - {name: can, shape: cylinder, radius: 0.04, length: 0.12, position: [-0.25, 0.65, 0.18]}
  - {name: post, shape: box, size: [0.02, 0.02, 0.3], position: [0.0, -0.105, 0.3]}
start: [-1.5, 0.0, 0.0, -1.5, 0.0, 1.5, 0.785]
goal: [1.5, 0.3, 0.0, -2.0, 0.0, 2.3, 0.785]
resolution: 36
