name: panda-rail-pose
description: >-
  Full-pose task (m = 6) on the Panda on a linear axis: the flange keeps pointing straight down
  while it travels 0.9 m forward, then turns 90 degrees about the vertical on the way back
  sideways; a sphere hangs where the plain motion lifts the forearm. Two redundant joints are
  left for avoidance.
robot:
  type: panda
  rail: {axis: [1.0, 0.0, 0.0], travel: [-0.5, 1.0], speed: 0.5}
q0: [0.0, 0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]
path:
  waypoints:
    - {position: [1.00, 0.15, 0.40], rpy: [3.141593, 0.0, -0.785398]}
    - {position: [1.10, -0.20, 0.40], rpy: [3.141593, 0.0, 0.785398]}
  step: 0.002
  speed: 0.1
  tolerance: 0.002
  angular_speed: 0.3
  angular_tolerance: 0.01
obstacles:
  - center: [0.75, 0.02, 0.74]
    radius: 0.05
avoidance:
  safety_radius: 0.16
  full_priority_radius: 0.08
  escape_speed: 0.1
max_steps: 4000
self_collision: true            # the arm's own capsules kept apart (docs/self-collision.md)
