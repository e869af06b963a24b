name: panda-elbow-crossing-seed6-0005
description: 'Generated panda-elbow-crossing suite, seed 6, scenario 5 (kept as a test: panda_joint2 met its lower limit at 1.07 times its acceleration limit before the braking bound): 1 sphere (1
  moving) placed crossing the elbow or forearm when the plain pseudo-inverse motion
  gets there; the tip travels 0.283 in a straight line.'
robot: {type: panda}
q0: [0.44667, -1.062349, -0.344686, -2.271441, -0.262169, 1.844216, 1.181645]
path:
  waypoints:
  - [0.422358, -0.093885, 0.945798]
  step: 0.002
  speed: 0.05
  tolerance: 0.002
obstacles:
- center: [-0.244315, 0.333707, 0.596173]
  radius: 0.069643
  safety_radius: 0.199643
  full_priority_radius: 0.109643
  motion:
    points:
    - t: 0.0
      center: [-0.244315, 0.333707, 0.596173]
    - t: 2.350736
      center: [-0.244315, 0.333707, 0.596173]
    - t: 4.567071
      center: [-0.119417, -0.219767, 0.459685]
avoidance: {safety_radius: 0.18, full_priority_radius: 0.09, escape_speed: 0.1}
max_steps: 2500
stall_steps: 400
