name: panda-table-shelf
description: >-
  Panda mounted on a table (the half-space z <= 0) reaches into a shelf in front of it: the tip
  goes down to 0.38 m in front of the shelf, then 0.3 m in between its boards (boxes 2 cm thick
  at 0.18 m and 0.60 m, a back wall behind them). The plain pseudo-inverse's hand and forearm hit
  the upper board; gp-wadv turns the arm under it.
robot:
  type: panda
q0: [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]
path:
  waypoints:
    - [0.40, 0.0, 0.38]
    - [0.70, 0.0, 0.38]
  step: 0.002
  speed: 0.1
  tolerance: 0.002
boxes:
  - {center: [0.65, 0.0, 0.18], size: [0.3, 0.6, 0.02]}   # lower board
  - {center: [0.65, 0.0, 0.60], size: [0.3, 0.6, 0.02]}   # upper board
  - {center: [0.81, 0.0, 0.35], size: [0.02, 0.6, 0.7]}   # back wall
planes:
  - {point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0]}     # the table top
avoidance:
  safety_radius: 0.16
  full_priority_radius: 0.08
  escape_speed: 0.1
  safety_margin: 0.06          # boxes and planes: zones measured from the surface
  full_priority_margin: 0.02
max_steps: 3000
self_collision: true            # the arm's own capsules kept apart (docs/self-collision.md)
