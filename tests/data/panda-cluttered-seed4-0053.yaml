name: panda-cluttered-seed4-0053
description: 'Generated panda-cluttered suite, seed 4, scenario 53 (kept as a test:
  a link slides along a sphere at the damper''s stopping distance): 6 spheres (0 moving)
  placed where the plain pseudo-inverse motion passes, among many; the tip travels
  0.569 along 2 straight segments.'
robot:
  type: panda
q0:
- -0.208333
- -0.85787
- -0.379899
- -2.251985
- -0.372526
- 1.448934
- 1.116305
path:
  waypoints:
  - - 0.399823
    - 0.014852
    - 0.740202
  - - 0.351592
    - -0.130193
    - 0.581543
  step: 0.002
  speed: 0.05
  tolerance: 0.002
obstacles:
- center:
  - -0.220466
  - -0.138649
  - 0.438299
  radius: 0.074169
  safety_radius: 0.204169
  full_priority_radius: 0.114169
- center:
  - -0.053839
  - 0.003535
  - 0.843963
  radius: 0.045637
  safety_radius: 0.175637
  full_priority_radius: 0.085637
- center:
  - 0.109564
  - 0.186936
  - 0.834031
  radius: 0.054804
  safety_radius: 0.184804
  full_priority_radius: 0.094804
- center:
  - 0.115943
  - 0.120392
  - 0.815702
  radius: 0.073173
  safety_radius: 0.203173
  full_priority_radius: 0.113173
- center:
  - 0.053434
  - 0.050331
  - 0.774404
  radius: 0.031749
  safety_radius: 0.161749
  full_priority_radius: 0.071749
- center:
  - -0.0912
  - -0.139352
  - 0.547175
  radius: 0.035504
  safety_radius: 0.165504
  full_priority_radius: 0.075504
avoidance:
  safety_radius: 0.18
  full_priority_radius: 0.09
  escape_speed: 0.1
max_steps: 2500
stall_steps: 400
