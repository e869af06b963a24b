"""Peer controllers that plan sidestep scenarios through sidestep's own planner.

* `sidestep.peers.neo.NeoController`: NEO (Haviland & Corke, RA-L 2021) as roboticstoolbox-python
  implements it, on an rtb Robot built from the `sidestep.robots.Chain`.
* `sidestep.peers.mink.MinkController`: mink differential IK on a MuJoCo model built from the
  chain.

Both take ``(chain, params, period)`` and answer ``evaluate(q, xd_ee, spheres)`` with a
`sidestep.control.methods.VelocityCommand` whose geometry diagnostics are sidestep's own, so every
metric is computed the same way for every method. The peer libraries are optional: nothing here
imports them; importing a controller's module does, and raises `ImportError` if one is missing.
"""
