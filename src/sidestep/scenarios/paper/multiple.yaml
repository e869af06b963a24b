name: paper-multiple
description: "Paper §IV-B: planar 7R arm through three waypoints past two circles (Fig. 7i-l)"
robot: {type: planar, link_lengths: [1, 1, 1, 1, 1, 1, 1], link_radius: 0.0}
q0: [2.51, -0.8, -0.8, -0.8, -0.8, -0.8, -0.8]   # tip at (0.8550, 0.0944)
path:
  waypoints: [[2.5, -0.5], [4.5, 1.5], [5.5, 1.5]]
  step: 0.1
  speed: 0.5
  tolerance: 0.001
obstacles:
  - {center: [2.5, 1.0], radius: 0.5}
  - {center: [4.5, 0.0], radius: 0.5}
# The paper's d1 = 0.3 is smaller than the radius 0.5; gp-wadv raises d_i to the radius so that
# avoidance has full priority by contact (paper-literal keeps 0.3). See docs/method-notes.md.
avoidance: {safety_radius: 0.7, full_priority_radius: 0.3, escape_speed: 0.5, nullspace_gain: 6}
max_steps: 5000
