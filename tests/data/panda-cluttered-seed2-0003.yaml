name: panda-cluttered-0003
description: 'Generated panda-cluttered suite, seed 2, scenario 3 (kept as a test: a joint the task nearly locks, in its limit band): 5 spheres (0 moving)
  placed where the plain pseudo-inverse motion passes, among many; the tip travels
  0.613 along 2 straight segments.'
robot: {type: panda}
q0: [0.489019, -0.821658, -0.113555, -2.049032, 0.025221, 1.54034, 0.411455]
path:
  waypoints:
  - [0.622773, 0.196964, 0.78327]
  - [0.62859, 0.386523, 0.644195]
  step: 0.002
  speed: 0.05
  tolerance: 0.002
obstacles:
- center: [0.144857, 0.120373, 0.47253]
  radius: 0.060101
  safety_radius: 0.190101
  full_priority_radius: 0.100101
- center: [0.073309, 0.169695, 0.56887]
  radius: 0.039205
  safety_radius: 0.169205
  full_priority_radius: 0.079205
- center: [0.043706, 0.009059, 0.60598]
  radius: 0.046032
  safety_radius: 0.176032
  full_priority_radius: 0.086032
- center: [0.016797, -0.013414, 0.574537]
  radius: 0.03372
  safety_radius: 0.16372
  full_priority_radius: 0.07372
- center: [-0.005793, 0.038635, 0.617989]
  radius: 0.036967
  safety_radius: 0.166967
  full_priority_radius: 0.076967
avoidance: {safety_radius: 0.18, full_priority_radius: 0.09, escape_speed: 0.1}
max_steps: 2500
stall_steps: 400
