name: paper-case1-box
description: >-
  Paper §IV-A case 1 with a square block in place of the circle: the planar 7R arm's links pass
  an oriented box (2.1 x 2.1, turned 0.6 rad) that the plain pseudo-inverse runs into.
robot: {type: planar, link_lengths: [1, 1, 1, 1, 1, 1, 1], link_radius: 0.0}
q0: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]          # tip at (6.3192, 2.6717)
path: {waypoints: [[2.2, 4.0]], step: 0.1, speed: 0.5, tolerance: 0.001}
boxes:
  - {center: [2.0, 2.0], size: [2.1, 2.1], angle: 0.6}
avoidance:
  safety_radius: 1.5
  full_priority_radius: 1.0
  escape_speed: 0.5
  nullspace_gain: 6
  safety_margin: 0.5
  full_priority_margin: 0.1
max_steps: 5000
