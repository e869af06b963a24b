# expect: 0|1
# a denormal waypoint coordinate (5e-324): numba raised ZeroDivisionError in limit_step (speed * period underflowed to 0), found by the fuzz in CI
name: denormal-waypoint
robot: {type: urdf, file: denormal-waypoint.urdf, base_link: base, tip_link: flange}
q0: [0.0, 0.3, 0.3, 0.05]
path:
  waypoints:
  - [0.45, 5.0e-324, 0.2]
  step: 0.01
  speed: 0.1
  tolerance: 0.002
obstacles:
- center: [0.3, 0.15, 0.1]
  radius: 0.04
- center: [0.2, -0.2, 0.5]
  radius: 0.05
  motion:
    to: [0.3, 0.0, 0.4]
    duration: 2.0
avoidance: {safety_radius: 0.12, full_priority_radius: 0.06, escape_speed: 0.1}
max_steps: 400

