name: paper-case2
description: "Paper §IV-A case 2: planar 7R arm, the path itself runs through a safety zone (Fig. 7e-h)"
robot: {type: planar, link_lengths: [1, 1, 1, 1, 1, 1, 1], link_radius: 0.0}
q0: [2.51, -0.8, -0.8, -0.8, -0.8, -0.8, -0.8]   # tip at (0.8550, 0.0944)
path: {waypoints: [[4.5, 0.0]], step: 0.1, speed: 0.5, tolerance: 0.001}
obstacles:
  - {center: [2.5, -1.0], radius: 1.0}
avoidance: {safety_radius: 1.5, full_priority_radius: 1.0, escape_speed: 0.5, nullspace_gain: 6}
max_steps: 5000
