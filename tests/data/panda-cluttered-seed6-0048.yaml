name: panda-cluttered-0048
description: 'Generated panda-cluttered suite, seed 6, scenario 48 (kept as a test: the path turns the base to within 0.02 rad of its limit): 3 spheres (0 moving)
  placed where the plain pseudo-inverse motion passes, among many; the tip travels
  0.678 along 3 straight segments.'
robot: {type: panda}
q0: [-0.492993, -0.362359, 0.193399, -2.422661, 0.410076, 2.019094, 1.203749]
path:
  waypoints:
  - [0.3929, -0.346325, 0.414586]
  - [0.366574, -0.53211, 0.375554]
  - [0.375958, -0.408737, 0.581036]
  step: 0.002
  speed: 0.05
  tolerance: 0.002
obstacles:
- center: [0.194846, -0.221011, 0.670647]
  radius: 0.038469
  safety_radius: 0.168469
  full_priority_radius: 0.078469
- center: [0.125128, -0.213576, 0.600532]
  radius: 0.078079
  safety_radius: 0.208079
  full_priority_radius: 0.118079
- center: [0.158095, -0.159829, 0.684684]
  radius: 0.034903
  safety_radius: 0.164903
  full_priority_radius: 0.074903
avoidance: {safety_radius: 0.18, full_priority_radius: 0.09, escape_speed: 0.1}
max_steps: 2500
stall_steps: 400
