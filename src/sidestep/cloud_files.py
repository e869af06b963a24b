"""Point-cloud files read within bounds: NumPy ``.npy`` arrays and PLY files.

* the file may hold at most `sidestep.limits.MAX_CLOUD_FILE_BYTES` bytes (checked before it is
  read);
* a ``.npy`` file's header is read first: the array must be numeric (no pickled objects:
  ``allow_pickle=False``), of shape (N, ``dim``) with N <= `sidestep.limits.MAX_CLOUD_POINTS`,
  before its data is read;
* a ``.ply`` file's vertices (x, y, z; faces, if any, are ignored) are read by trimesh (already a
  dependency, for URDF meshes), and bounded the same way; a planar arm reads their x, y.

Every refusal is a `ValueError` whose text says what is wrong; the scenario layer names the file
and the field (`sidestep.scenario`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.limits import MAX_CLOUD_FILE_BYTES, MAX_CLOUD_POINTS


def _checked(points: np.ndarray, dim: int) -> FloatArray:
    """``points`` as a float array of shape (N, dim), N within bounds, every value finite."""
    if points.ndim != 2 or points.shape[1] != dim:
        raise ValueError(f"needs an array of shape (N, {dim}), got shape {points.shape}")
    if len(points) == 0:
        raise ValueError("holds no points")
    if len(points) > MAX_CLOUD_POINTS:
        raise ValueError(f"holds {len(points)} points; a cloud may hold at most {MAX_CLOUD_POINTS}")
    values = np.asarray(points, dtype=float)
    if not np.all(np.isfinite(values)):
        row = int(np.argmax(~np.all(np.isfinite(values), axis=1)))
        raise ValueError(f"point {row} is not finite ({values[row].tolist()})")
    return np.ascontiguousarray(values)


def _read_npy(path: Path, dim: int) -> FloatArray:
    with path.open("rb") as handle:
        try:
            version = np.lib.format.read_magic(handle)
            if version == (1, 0):
                shape, _, dtype = np.lib.format.read_array_header_1_0(handle)
            else:
                shape, _, dtype = np.lib.format.read_array_header_2_0(handle)
        except ValueError as error:
            raise ValueError(f"is not a NumPy .npy file ({error})") from None
    if dtype.kind not in "fiu":
        raise ValueError(f"needs numbers, got an array of dtype {dtype}")
    if len(shape) == 2 and shape[1] == dim and shape[0] > MAX_CLOUD_POINTS:
        raise ValueError(f"holds {shape[0]} points; a cloud may hold at most {MAX_CLOUD_POINTS}")
    if len(shape) != 2 or shape[1] != dim:
        raise ValueError(f"needs an array of shape (N, {dim}), got shape {tuple(shape)}")
    try:
        points = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as error:
        raise ValueError(f"cannot be read as a .npy array ({error})") from None
    return _checked(points, dim)


def _read_ply(path: Path, dim: int) -> FloatArray:
    import trimesh  # a dependency already (URDF meshes); heavy, so imported here

    try:
        loaded = trimesh.load(path, file_type="ply", process=False)
    except Exception as error:  # trimesh raises many kinds for a malformed file
        raise ValueError(
            f"cannot be read as a PLY file ({type(error).__name__}: {error})"
        ) from None
    vertices = getattr(loaded, "vertices", None)
    if vertices is None:
        raise ValueError("holds no vertices")
    points = np.asarray(vertices, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"needs x, y, z vertices, got shape {points.shape}")
    if dim == 2:
        points = points[:, :2]
    return _checked(points, dim)


def read_cloud(path: Path, dim: int) -> FloatArray:
    """The points of a ``.npy`` or ``.ply`` file, shape (N, dim) (dim: 2 for a planar arm, else
    3), within the module's bounds.

    Raises:
        ValueError: the file is missing, too large, not of a known kind, or its array is not
            (N, dim) finite numbers within bounds; the text says which.
    """
    suffix = path.suffix.lower()
    if suffix not in (".npy", ".ply"):
        raise ValueError(f"must be a .npy or .ply file, got {path.name!r}")
    try:
        size = path.stat().st_size
    except OSError as error:
        raise ValueError(f"cannot be read: {error.strerror or error} ({path})") from None
    if not path.is_file():
        raise ValueError(f"is not a file ({path})")
    if size > MAX_CLOUD_FILE_BYTES:
        raise ValueError(f"is {size} bytes; a cloud file may hold at most {MAX_CLOUD_FILE_BYTES}")
    try:
        return _read_npy(path, dim) if suffix == ".npy" else _read_ply(path, dim)
    except OSError as error:
        raise ValueError(f"cannot be read: {error.strerror or error} ({path})") from None
