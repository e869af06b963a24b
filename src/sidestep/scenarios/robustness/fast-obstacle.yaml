name: fast-obstacle
description: "The paper's dynamic case with the circle crossing in 1 s (2.8x the escape speed): needs look-ahead"
robot: {type: planar, link_lengths: [1, 1, 1, 1, 1, 1, 1], link_radius: 0.0}
q0: [1.5, -0.1, -0.1, -0.1, -0.1, -0.1, -0.1]
path: {waypoints: [[5.0, 4.0]], step: 0.1, speed: 0.5, tolerance: 0.001}
obstacles:
  - {center: [4.0, 5.0], radius: 0.3, motion: {to: [3.0, 6.0], duration: 1.0}}
avoidance: {safety_radius: 0.5, full_priority_radius: 0.3, escape_speed: 0.5, nullspace_gain: 6}
