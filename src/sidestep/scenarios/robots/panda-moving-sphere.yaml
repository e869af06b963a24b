name: panda-moving-sphere
description: >-
  Panda: while the flange moves 0.35 m down and sideways, a sphere crosses the workspace at
  0.15 m/s straight through where the plain motion keeps the elbow and forearm; the arm ducks
  under it through the null space and the path goes on.
robot:
  type: panda
q0: [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]
path:
  waypoints:
    - [0.45, 0.20, 0.40]
  step: 0.002
  speed: 0.05
  tolerance: 0.002
obstacles:
  - center: [0.20, -0.60, 0.78]
    radius: 0.05
    motion: {to: [0.20, 0.60, 0.78], duration: 8.0}
avoidance:
  safety_radius: 0.18
  full_priority_radius: 0.09
  escape_speed: 0.1
max_steps: 4000
self_collision: true            # the arm's own capsules kept apart (docs/self-collision.md)
