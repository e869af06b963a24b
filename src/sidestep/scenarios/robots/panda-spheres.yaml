name: panda-spheres
description: >-
  Panda: the flange sweeps 0.6 m sideways past three spheres, two beside and below its straight
  path and one above the forearm; the tip skirts their zones and the wrist and elbow move out of
  the way through the null space.
robot:
  type: panda
q0: [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]
path:
  waypoints:
    - [0.45, -0.30, 0.45]
    - [0.45, 0.30, 0.45]
  step: 0.002
  speed: 0.1
  tolerance: 0.002
obstacles:
  - center: [0.554, -0.10, 0.422]
    radius: 0.05
  - center: [0.43, 0.05, 0.348]
    radius: 0.05
  - center: [0.36, 0.12, 0.62]
    radius: 0.04
avoidance:
  safety_radius: 0.16
  full_priority_radius: 0.08
  escape_speed: 0.1
max_steps: 3000
self_collision: true            # the arm's own capsules kept apart (docs/self-collision.md)
