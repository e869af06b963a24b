"""The bounds on input, in one place (README, "Limits"): what a scenario file and a URDF may hold.

Each bound is checked before the work it protects (the file's size before parsing, the
nesting and alias expansion while parsing, the name before any folder is made, sphere and step
counts before planning), and each is reported as a `sidestep.errors.ScenarioError` naming the
field.
"""

from __future__ import annotations

#: Largest scenario file read, bytes (1 MiB: a thousand times the paper's files; parsing it
#: takes a few seconds. 100,000 spheres fit as rings, one line each).
MAX_FILE_BYTES = 1 << 20
#: Largest URDF file read, bytes.
MAX_URDF_BYTES = 16 << 20
#: Deepest nesting of lists and mappings in a scenario file (a scenario needs 7).
MAX_DEPTH = 32
#: Most values in a scenario document, YAML aliases expanded (each ``*name`` counts as a copy).
MAX_NODES = 1_000_000
#: Most spheres a scenario may hold (rings expanded).
MAX_SPHERES = 100_000
#: Most boxes, and most planes, a scenario may hold (each one is measured against every capsule
#: at every step).
MAX_SHAPES = 1_000
#: Most planning steps a scenario may ask for (``max_steps``, ``stall_steps``).
MAX_STEPS = 1_000_000_000
#: The most samples per path point the global planner may keep (its arrays grow with it).
MAX_GLOBAL_SAMPLES = 1024
#: Longest scenario name: it names a folder (with a staging prefix and suffix beside it), and
#: file systems allow 255 bytes.
MAX_NAME_LENGTH = 128
#: Largest magnitude of any number in a scenario or of a URDF's geometry (lengths,
#: coordinates, times, speeds, gains, in the file's units): far enough from float overflow that
#: squares and products of them (distances, the joint metric's 1 / reach^2) stay finite.
MAX_MAGNITUDE = 1e9
#: Largest collision mesh file a URDF may name, bytes (a robot's collision meshes are kilobytes
#: to a few megabytes; reading one of this size takes seconds).
MAX_MESH_BYTES = 64 << 20
#: Most points a point cloud may hold (`sidestep.geometry.cloud.PointCloud`; its grid is built
#: in a few ms at this size).
MAX_CLOUD_POINTS = 100_000
#: Most point clouds a scenario may hold (each is queried for every capsule at every step).
MAX_CLOUDS = 16
#: Largest point-cloud file a scenario may name, bytes (100,000 points as float64 are 2.4 MB in
#: a .npy file, about 4 MB as ASCII PLY).
MAX_CLOUD_FILE_BYTES = 32 << 20
