name: panda-beside-path-0000
description: 'Generated panda-beside-path suite, seed 0, scenario 0: 2 spheres (0
  moving) placed beside the tip''s straight path, their safety zones over it; the
  tip travels 0.354 in a straight line.'
robot: {type: panda}
q0: [0.136962, -1.015611, -0.459026, -2.7716, 0.31327, 1.983552, 0.892034]
path:
  waypoints:
  - [0.473116, -0.216487, 0.221784]
  step: 0.002
  speed: 0.05
  tolerance: 0.002
obstacles:
- center: [0.48906, -0.14987, 0.535583]
  radius: 0.063531
  safety_radius: 0.193531
  full_priority_radius: 0.103531
- center: [0.236892, -0.273362, 0.262756]
  radius: 0.064277
  safety_radius: 0.194277
  full_priority_radius: 0.104277
avoidance: {safety_radius: 0.18, full_priority_radius: 0.09, escape_speed: 0.1}
max_steps: 2500
stall_steps: 400
