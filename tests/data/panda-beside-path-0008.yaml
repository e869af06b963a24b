name: panda-beside-path-0008
description: 'Generated panda-beside-path suite, seed 0, scenario 8: 2 spheres (0
  moving) placed beside the tip''s straight path, their safety zones over it; the
  tip travels 0.372 in a straight line.'
robot: {type: panda}
q0: [0.259687, -0.5095, -0.349346, -2.7716, -0.019763, 1.605655, 0.940524]
path:
  waypoints:
  - [0.108891, -0.2454, 0.563792]
  step: 0.002
  speed: 0.05
  tolerance: 0.002
obstacles:
- center: [0.21285, -0.260342, 0.287225]
  radius: 0.033103
  safety_radius: 0.163103
  full_priority_radius: 0.073103
- center: [0.373805, -0.249276, 0.543527]
  radius: 0.054131
  safety_radius: 0.184131
  full_priority_radius: 0.094131
avoidance: {safety_radius: 0.18, full_priority_radius: 0.09, escape_speed: 0.1}
max_steps: 2500
stall_steps: 400
