name: panda-cluttered-0049
description: 'Generated panda-cluttered suite, seed 0, scenario 49: 3 spheres (1 moving)
  placed where the plain pseudo-inverse motion passes, among many; the tip travels
  0.506 along 2 straight segments.'
robot: {type: panda}
q0: [0.426308, -0.779067, -0.082922, -2.00527, 0.228491, 1.413861, 1.245029]
path:
  waypoints:
  - [0.450064, 0.008846, 0.744814]
  - [0.412664, -0.244431, 0.607424]
  step: 0.002
  speed: 0.05
  tolerance: 0.002
obstacles:
- center: [0.510215, -0.252596, 1.321225]
  radius: 0.077242
  safety_radius: 0.207242
  full_priority_radius: 0.117242
  motion:
    to: [-0.220626, 0.090482, 0.516745]
    duration: 12.697705
- center: [0.074075, -0.036137, 0.624085]
  radius: 0.040276
  safety_radius: 0.170276
  full_priority_radius: 0.080276
- center: [-0.104167, 0.117954, 0.629861]
  radius: 0.040491
  safety_radius: 0.170491
  full_priority_radius: 0.080491
avoidance: {safety_radius: 0.18, full_priority_radius: 0.09, escape_speed: 0.1}
max_steps: 2500
stall_steps: 400
