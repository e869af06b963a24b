name: panda-cloud
description: >-
  Panda beside a point-cloud obstacle: the flange sweeps 0.6 m sideways past a post scanned as
  20,000 noisy points (panda-cloud.npy, tools/make_panda_cloud.py: a cylinder of radius 0.05 m up
  to 0.42 m, 2 mm noise) standing beside and below its straight path. The plain pseudo-inverse's
  hand hits the post's top; gp-wadv lifts the wrist over it through the null space.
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
point_clouds:
  - file: panda-cloud.npy          # relative to this file
    safety_margin: 0.10            # zones from the points (radius 0)
    full_priority_margin: 0.03
avoidance:
  safety_radius: 0.16
  full_priority_radius: 0.08
  escape_speed: 0.1
max_steps: 3000
self_collision: true            # the arm's own capsules kept apart (docs/self-collision.md)
