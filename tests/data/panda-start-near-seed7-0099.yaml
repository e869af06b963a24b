name: panda-start-near-0099
description: 'Generated panda-start-near suite, seed 7, scenario 99 (kept as a test: gp-wadv stalls with self-collision on, the global planner plans the rest): 2 spheres (0
  moving) placed next to a link at the start, within its full-priority band, on the
  side it moves to; the tip travels 0.225 in a straight line.'
robot: {type: panda}
q0: [0.08296, -0.703679, 0.331967, -2.373851, -0.401736, 1.794112, 0.96736]
path:
  waypoints:
  - [0.525748, 0.203803, 0.661988]
  step: 0.002
  speed: 0.05
  tolerance: 0.002
obstacles:
- center: [0.147663, 0.109636, 0.825581]
  radius: 0.076121
  safety_radius: 0.206121
  full_priority_radius: 0.116121
- center: [0.050242, 0.258317, 0.696179]
  radius: 0.039038
  safety_radius: 0.169038
  full_priority_radius: 0.079038
avoidance: {safety_radius: 0.18, full_priority_radius: 0.09, escape_speed: 0.1}
max_steps: 2500
stall_steps: 400
