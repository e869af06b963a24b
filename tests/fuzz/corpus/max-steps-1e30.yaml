# expect: 2 max_steps
# numba TypingError (item 6)
name: paper-case1
robot:
  type: planar
  link_lengths: [1, 1, 1, 1, 1, 1, 1]
  link_radius: 0.0
q0: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
path:
  waypoints:
  - [2.2, 4.0]
  step: 0.1
  speed: 0.5
  tolerance: 0.001
obstacles:
- center: [2.0, 2.0]
  radius: 1.0
avoidance: {safety_radius: 1.5, full_priority_radius: 1.0, escape_speed: 0.5, nullspace_gain: 6}
max_steps: 1000000000000000000000000000000
