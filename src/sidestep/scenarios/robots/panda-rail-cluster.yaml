name: panda-rail-cluster
description: >-
  Panda on a 1.5 m linear axis: the flange reaches 1.1 m forward, beyond the arm's own reach,
  under a cluster of three spheres where the plain path lifts the forearm, and over a fourth; the rail carries the base.
robot:
  type: panda
  rail: {axis: [1.0, 0.0, 0.0], travel: [-0.5, 1.0], speed: 0.5}
q0: [0.0, 0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]
path:
  waypoints:
    - [1.40, 0.10, 0.45]
  step: 0.002
  speed: 0.1
  tolerance: 0.002
obstacles:
  - center: [0.65, -0.05, 0.76]
    radius: 0.05
  - center: [0.88, 0.08, 0.76]
    radius: 0.05
  - center: [0.96, -0.04, 0.77]
    radius: 0.05
  - center: [0.72, 0.17, 0.28]
    radius: 0.05
avoidance:
  safety_radius: 0.16
  full_priority_radius: 0.08
  escape_speed: 0.1
max_steps: 4000
self_collision: true            # the arm's own capsules kept apart (docs/self-collision.md)
