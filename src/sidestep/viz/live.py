"""A live 3-D view of the online `Controller`'s world in the browser, through viser.

`LiveView.update` only stores the latest joint positions and spheres (a copy under a lock, a
few microseconds), so the user's control loop is not slowed; a background thread sends the arm's
collision capsules and the spheres with their safety and full-priority zones to viser's browser
client at up to ``rate`` Hz (30 by default), whenever something changed. Open `LiveView.url` in a
browser. viser comes with the ``live`` extra and is imported when a view is made.

Example::

    with LiveView(controller.chain) as view:
        for ...:  # the user's own loop
            spheres = controller.spheres(rows)
            qd = controller.velocity(q, xd, spheres)
            view.update(q, spheres)
"""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.errors import MethodUnavailableError
from sidestep.geometry.obstacles import SphereArrays
from sidestep.planning.sweep import capsule_segments
from sidestep.robots.chain import Chain

_ARM = (47, 111, 176)
_OBSTACLE = (214, 39, 40)
_ZONES = {"safety": (255, 159, 28), "full": (181, 23, 158)}
_Z = np.array([0.0, 0.0, 1.0])


def z_to(directions: FloatArray) -> FloatArray:
    """Unit quaternions (w, x, y, z) that turn +z onto each of ``directions`` (shape (k, 3)),
    shape (k, 4); the identity for a zero vector, half a turn about x for -z."""
    lengths = np.linalg.norm(directions, axis=1, keepdims=True)
    d = np.divide(directions, lengths, out=np.tile(_Z, (len(directions), 1)), where=lengths > 0)
    quaternions = np.column_stack([1.0 + d[:, 2], -d[:, 1], d[:, 0], np.zeros(len(d))])
    down = quaternions[:, 0] < 1e-12
    quaternions[down] = (0.0, 1.0, 0.0, 0.0)
    return quaternions / np.linalg.norm(quaternions, axis=1, keepdims=True)


class LiveView:
    """A viser server showing one arm and its spheres, updated from the user's loop.

    Args:
        chain: the arm (its collision capsules are drawn; a radius-0 link as a thin capsule).
        host, port: where the server listens (viser takes the next free port if it is in use;
            `url` says which).
        rate: most pushes to the browser per second.

    Raises:
        MethodUnavailableError: viser is not installed (``pip install 'sidestep[live]'``).
    """

    def __init__(
        self, chain: Chain, host: str = "127.0.0.1", port: int = 8080, rate: float = 30.0
    ) -> None:
        try:
            import trimesh
            import viser
        except ImportError as error:
            raise MethodUnavailableError("live view", str(error), "sidestep[live]") from None
        self.chain = chain
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.pushes = 0  # how many states were sent
        self._period = 1.0 / rate
        self._lock = threading.Lock()
        self._state: tuple[FloatArray, SphereArrays | None] | None = None
        self._dirty = False
        self._stop = threading.Event()
        bodies = chain.collision
        self._radii = np.maximum(np.asarray(bodies.radii, dtype=float), 0.005 * chain.reach)
        self._lengths = np.linalg.norm(bodies.ends - bodies.starts, axis=1)
        self._cylinder = trimesh.creation.cylinder(radius=1.0, height=1.0, sections=24)
        self._ball = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        k = len(self._radii)
        # the capsules as two batches (one message each per update): unit cylinders scaled to
        # each capsule's radius and length, and unit balls at both ends of each
        self._links = self.server.scene.add_batched_meshes_simple(
            "/arm/cylinders",
            self._cylinder.vertices,
            self._cylinder.faces,
            batched_wxyzs=np.tile((1.0, 0.0, 0.0, 0.0), (k, 1)),
            batched_positions=np.zeros((k, 3)),
            batched_scales=np.column_stack(
                [self._radii, self._radii, np.maximum(self._lengths, 1e-9)]
            ),
            batched_colors=_ARM,
        )
        self._ends = self.server.scene.add_batched_meshes_simple(
            "/arm/ends",
            self._ball.vertices,
            self._ball.faces,
            batched_wxyzs=np.tile((1.0, 0.0, 0.0, 0.0), (2 * k, 1)),
            batched_positions=np.zeros((2 * k, 3)),
            batched_scales=np.concatenate([self._radii, self._radii]),
            batched_colors=_ARM,
        )
        self._spheres: dict[str, Any] = {}  # body, safety, full: one batch each
        self._sphere_radii: FloatArray = np.empty((0, 3))
        reach = chain.reach  # a camera that sees the whole arm from the front right, above
        self.server.initial_camera.position = (1.0 * reach, -1.0 * reach, 0.8 * reach)
        self.server.initial_camera.look_at = (0.0, 0.0, 0.3 * reach)
        self._thread = threading.Thread(target=self._run, name="sidestep-live", daemon=True)
        self._thread.start()

    @property
    def url(self) -> str:
        """The page to open."""
        return f"http://{self.server.get_host()}:{self.server.get_port()}"

    def update(self, q: FloatArray, spheres: SphereArrays | None = None) -> None:
        """Show the arm at joint positions ``q`` (shape (n,)) and ``spheres`` (as
        `Controller.spheres` gives them); returns at once, the drawing is done elsewhere."""
        state = (np.array(q, dtype=float), None if spheres is None else _copy(spheres))
        with self._lock:
            self._state = state
            self._dirty = True

    def close(self) -> None:
        """Stop sending and stop the server."""
        self._stop.set()
        self._thread.join()
        self.server.stop()

    def __enter__(self) -> LiveView:
        return self

    def __exit__(self, *_: object) -> None:
        self.close()

    def _run(self) -> None:
        next_time = time.monotonic()
        while not self._stop.is_set():
            with self._lock:
                state, self._dirty = (self._state if self._dirty else None), False
            if state is not None:
                self._push(*state)
            next_time += self._period
            self._stop.wait(max(0.0, next_time - time.monotonic()))

    def _push(self, q: FloatArray, spheres: SphereArrays | None) -> None:
        starts, ends = capsule_segments(self.chain, q)
        with self.server.atomic():
            self._links.batched_positions = (0.5 * (starts + ends)).astype(np.float32)
            self._links.batched_wxyzs = z_to(ends - starts).astype(np.float32)
            self._ends.batched_positions = np.concatenate([starts, ends]).astype(np.float32)
            if spheres is not None:
                self._show_spheres(spheres)
        self.pushes += 1

    def _show_spheres(self, spheres: SphereArrays) -> None:
        """Move the spheres; new batches when their number or radii changed."""
        radii = np.column_stack([spheres.radii, spheres.safety_radii, spheres.full_priority_radii])
        if radii.shape != self._sphere_radii.shape or np.any(radii != self._sphere_radii):
            for handle in self._spheres.values():
                handle.remove()
            self._spheres = {}
            self._sphere_radii = radii
            if not len(radii):
                return
            for column, key in enumerate(("body", "safety", "full")):
                self._spheres[key] = self.server.scene.add_batched_meshes_simple(
                    f"/obstacles/{key}",
                    self._ball.vertices,
                    self._ball.faces,
                    batched_wxyzs=np.tile((1.0, 0.0, 0.0, 0.0), (len(radii), 1)),
                    batched_positions=spheres.centers,
                    batched_scales=np.maximum(radii[:, column], 1e-9),
                    batched_colors=_OBSTACLE if key == "body" else _ZONES[key],
                    wireframe=key != "body",
                    opacity=None if key == "body" else 0.35,
                )
            return
        for handle in self._spheres.values():
            handle.batched_positions = spheres.centers.astype(np.float32)

    @property
    def nodes(self) -> dict[str, Any]:
        """The scene's batches: ``cylinders`` and ``ends`` of the capsules (in the chain's
        order; the ends all starts, then all ends), and ``body``, ``safety``, ``full`` of the
        spheres (once some were shown)."""
        return {"cylinders": self._links, "ends": self._ends, **self._spheres}


def _copy(spheres: SphereArrays) -> SphereArrays:
    return SphereArrays(*(np.array(array, dtype=float) for array in spheres))
