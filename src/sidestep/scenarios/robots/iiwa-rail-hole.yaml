name: iiwa-rail-hole
description: >-
  KUKA LBR iiwa 14 on a linear axis reaches through a round hole 0.34 m across (its edge a ring
  of spheres, paper Fig. 1b), 0.7 m beyond its start; the rail carries the base while the
  forearm threads the hole.
robot:
  type: iiwa14
  rail: {axis: [1.0, 0.0, 0.0], travel: [-0.5, 1.5], speed: 0.5}
q0: [0.0, 0.0, 0.9, 0.0, -1.2, 0.0, -0.6, 0.0]
path:
  waypoints:
    - [1.00, 0.0, 0.50]
    - [1.50, 0.0, 0.50]
  step: 0.002
  speed: 0.1
  tolerance: 0.002
obstacles:
  - ring:
      center: [1.10, 0.0, 0.57]
      normal: [1.0, 0.0, 0.0]
      ring_radius: 0.20
      sphere_radius: 0.03
      spacing: 0.04
avoidance:
  safety_radius: 0.10
  full_priority_radius: 0.05
  escape_speed: 0.1
max_steps: 4000
self_collision: true            # the arm's own capsules kept apart (docs/self-collision.md)
