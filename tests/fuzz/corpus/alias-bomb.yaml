# expect: 2 bomb
# a 1 KB alias bomb in a Literal field: 88 s, 3.5 GB, then MemoryError (issue 13, item 3)
bomb:
  l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]
  l1: &l1 [*l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0]
  l2: &l2 [*l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1]
  l3: &l3 [*l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2]
  l4: &l4 [*l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3]
  l5: &l5 [*l4, *l4, *l4, *l4, *l4, *l4, *l4, *l4, *l4]
  l6: &l6 [*l5, *l5, *l5, *l5, *l5, *l5, *l5, *l5, *l5]
  l7: &l7 [*l6, *l6, *l6, *l6, *l6, *l6, *l6, *l6, *l6]
  l8: &l8 [*l7, *l7, *l7, *l7, *l7, *l7, *l7, *l7, *l7]
name: paper-case1
robot:
  type: planar
  link_lengths: [1, 1, 1, 1, 1, 1, 1]
  link_radius: 0.0
q0: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
path:
  waypoints:
  - [2.2, 4.0]
  step: 0.1
  speed: 0.5
  tolerance: 0.001
obstacles:
- center: [2.0, 2.0]
  radius: 1.0
avoidance: {safety_radius: 1.5, full_priority_radius: 1.0, escape_speed: 0.5, nullspace_gain: 6,
  nullspace_form: *l8}
max_steps: 400
