"""Write the point cloud of the built-in scenario ``robots/panda-cloud``.

Usage: python tools/make_panda_cloud.py [--out src/sidestep/scenarios/robots/panda-cloud.npy]

The scene, as a depth scan of it would give: an upright cylinder (a post, radius 0.05 m, from the
table at z = 0 up to z = 0.42 m, centred at x = 0.554 m, y = -0.10 m, beside and below the
Panda's path), its side and top sampled uniformly by area (seeded), each point moved by Gaussian
noise of 2 mm in every direction, as a sensor's would be. 20,000 points, float64, about 480 kB.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

CENTER = np.array([0.554, -0.10])
RADIUS = 0.05
HEIGHT = 0.42
NOISE = 0.002
COUNT = 20_000
SEED = 12


def post_surface(rng: np.random.Generator, count: int) -> np.ndarray:
    """``count`` points on the cylinder's side and top, uniform by area, shape (count, 3)."""
    side, top = 2 * np.pi * RADIUS * HEIGHT, np.pi * RADIUS**2
    on_top = rng.random(count) < top / (side + top)
    angle = rng.uniform(0.0, 2 * np.pi, count)
    radius = np.where(on_top, RADIUS * np.sqrt(rng.random(count)), RADIUS)
    height = np.where(on_top, HEIGHT, rng.uniform(0.0, HEIGHT, count))
    points = np.column_stack(
        [CENTER[0] + radius * np.cos(angle), CENTER[1] + radius * np.sin(angle), height]
    )
    return points + rng.normal(0.0, NOISE, points.shape)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--out", type=Path, default=Path("src/sidestep/scenarios/robots/panda-cloud.npy")
    )
    args = parser.parse_args()
    np.save(args.out, post_surface(np.random.default_rng(SEED), COUNT))
    print(f"wrote {COUNT} points to {args.out}")


if __name__ == "__main__":
    main()
