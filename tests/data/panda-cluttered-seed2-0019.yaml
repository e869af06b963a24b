name: panda-cluttered-seed2-0019
description: 'Generated panda-cluttered suite, seed 2, scenario 19 (kept as a test: gp-wadv is hit by the moving sphere, which the global planner dodges): 3 spheres (1 moving)
  placed where the plain pseudo-inverse motion passes, among many; the tip travels
  0.499 along 2 straight segments.'
robot:
  type: panda
q0:
- 0.416826
- -0.915538
- -0.062996
- -2.377561
- -0.313978
- 1.707688
- 0.648452
path:
  waypoints:
  - - 0.226082
    - -0.141637
    - 0.713269
  - - 0.430709
    - -0.045665
    - 0.866051
  step: 0.002
  speed: 0.05
  tolerance: 0.002
obstacles:
- center:
  - 0.167617
  - -0.359434
  - 0.480259
  radius: 0.049917
  safety_radius: 0.179917
  full_priority_radius: 0.089917
  motion:
    to:
    - -0.478557
    - 0.235429
    - 0.852315
    duration: 11.047681
- center:
  - -0.339722
  - -0.139614
  - 0.669262
  radius: 0.072403
  safety_radius: 0.202403
  full_priority_radius: 0.112403
- center:
  - -0.308016
  - 0.019933
  - 0.438997
  radius: 0.061237
  safety_radius: 0.191237
  full_priority_radius: 0.101237
avoidance:
  safety_radius: 0.18
  full_priority_radius: 0.09
  escape_speed: 0.1
max_steps: 2500
stall_steps: 400
