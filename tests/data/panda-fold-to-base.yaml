name: panda-fold-to-base
description: >-
  Panda, no obstacles: the flange goes from beside the arm down to 0.12 m above the table beside
  its own base. Following that path folds the hand (panda_link7) onto the base (panda_link0),
  which the self pairs' null-space escape alone cannot prevent (it never moves the tip); their
  damper rows in the safety filter stop the arm short of contact (tests/test_self_collision.py).
robot:
  type: panda
q0: [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]
path:
  waypoints:
    - [0.45, -0.30, 0.45]
    - [0.12, 0.0, 0.12]
  step: 0.002
  speed: 0.1
  tolerance: 0.002
obstacles: []
avoidance:
  safety_radius: 0.16
  full_priority_radius: 0.08
  escape_speed: 0.1
max_steps: 3000
self_collision: true
