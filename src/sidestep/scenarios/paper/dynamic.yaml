name: paper-dynamic
description: "Paper §IV-C: planar 7R arm, a circle moving toward the tip along its path (Fig. 8-9)"
robot: {type: planar, link_lengths: [1, 1, 1, 1, 1, 1, 1], link_radius: 0.0}
q0: [1.5, -0.1, -0.1, -0.1, -0.1, -0.1, -0.1]    # tip at (2.4861, 6.3945)
path: {waypoints: [[5.0, 4.0]], step: 0.1, speed: 0.5, tolerance: 0.001}
obstacles:
  # The paper gives no speed: it moves linearly over the first 10 s, then rests (METHOD.md §7).
  - {center: [4.0, 5.0], radius: 0.3, motion: {to: [3.0, 6.0], duration: 10.0}}
avoidance: {safety_radius: 0.5, full_priority_radius: 0.3, escape_speed: 0.5, nullspace_gain: 6}
max_steps: 5000
