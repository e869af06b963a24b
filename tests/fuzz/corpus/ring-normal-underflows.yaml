# expect: 2 obstacles[1].ring.normal
# was "ValueError: normal must be a non-zero 3-D vector" (a traceback: the normal passed the
# scenario's non-zero check but is too short for the ring's plane)
name: paper-sliding-two-holes
robot:
  type: sliding
  link_lengths: [65.1, 65.1, 65.1, 65.1, 65.1, 65.1]
  link_radius: 0.0
q0: [0.0, -2.82, 0.3, 0.8, 0.8, 0.8, 0.8]
path:
  waypoints:
  - [70.0, 0.0, 60.0]
  - [150.0, 0.0, 60.0]
  - [150.0, 0.0, 200.0]
  step: 5.0
  speed: 0.5
  tolerance: 0.01
obstacles:
- ring:
    center: [100.0, 0.0, 60.0]
    normal: [1.0, 0.0, 0.0]
    ring_radius: 50.0
    sphere_radius: 10.0
    count: 32
- ring:
    center: [150.0, 0.0, 110.0]
    normal: [0.0, 0.0, 1.0e-30]
    ring_radius: 50.0
    sphere_radius: 10.0
    count: 32
avoidance: {safety_radius: 40.0, full_priority_radius: 30.0, escape_speed: 0.5, nullspace_gain: 6}
max_steps: 400
