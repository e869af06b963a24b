"""URDF collision meshes as fitted capsules (`sidestep.robots.urdf_meshes`), and the warning for
a link with no collision shape.

The fixture ``data/urdf/mesh_arm.urdf`` is an arm whose every shape is the unit cube of
``data/urdf/meshes/`` (STL, OBJ and DAE) scaled and placed: each link's box corners, transformed
here from the URDF's own numbers (not through sidestep's loader), must lie in the link's capsule.
The published mesh arms of example-robot-data (UR5: STL, Kinova: DAE) are checked against
Pinocchio: every vertex of every moving collision mesh, placed by Pinocchio and coal, inside a
capsule of its link. Then a plan of the mesh arm, and bad meshes through the loader and the CLI;
a link with no shape warns, one with the ``<box>`` of its mesh gets the mesh's capsule.
"""

from __future__ import annotations

import itertools
import json
import math
import shutil
import warnings
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from lxml import etree
from scipy.spatial.transform import Rotation

from sidestep import RobotModelWarning, iiwa14, load_scenario, panda, plan
from sidestep.cli import EXIT_BAD_INPUT, main
from sidestep.errors import RobotModelError
from sidestep.planning.sweep import capsule_segments
from sidestep.robots import load_urdf
from test_capsule_fit import distance_to_segment

TOL = 1e-9
DATA = Path(__file__).parent / "data" / "urdf"
MESH_ARM = DATA / "mesh_arm.urdf"
CUBE = DATA / "meshes" / "cube.stl"


def example_robot_data() -> Path:
    """The ``robots`` folder of the installed example-robot-data; skips when it is not there."""
    try:
        files = metadata.distribution("example-robot-data").files or []
    except metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    (urdf,) = [f for f in files if str(f).endswith("robots/ur_description/urdf/ur5_robot.urdf")]
    return Path(str(urdf.locate())).parents[2]


def _numbers(element: Any, name: str, default: str) -> np.ndarray:
    text = default if element is None else element.get(name, default)
    return np.array([float(v) for v in text.split()])


def test_box_meshes_get_capsules_holding_every_corner() -> None:
    """Link k's box: the unit cube's corners scaled, rotated by the origin's rpy (fixed axes x,
    y, z) and moved by its xyz, in link k's frame; all inside, radius at most 1.5x the capsule
    along the box's longest edge."""
    chain = load_urdf(MESH_ARM, "base", "flange")
    bodies = chain.collision
    cube = np.array(list(itertools.product((-0.5, 0.5), repeat=3)))
    links = etree.parse(str(MESH_ARM)).getroot().iterfind("link")
    boxes = [link for link in links if link.find("collision") is not None]
    assert len(boxes) == chain.n_joints == 4
    for k, link in enumerate(boxes):
        collision = link.find("collision")
        origin = collision.find("origin")
        scale = _numbers(collision.find("geometry/mesh"), "scale", "1 1 1")
        rotation = Rotation.from_euler("xyz", _numbers(origin, "rpy", "0 0 0"))
        corners = rotation.apply(cube * scale) + _numbers(origin, "xyz", "0 0 0")
        (b,) = np.flatnonzero(bodies.links == k)
        start, end, radius = bodies.starts[b], bodies.ends[b], bodies.radii[b]
        assert max(distance_to_segment(p, start, end) for p in corners) <= radius + TOL
        shorter = np.sort(scale)[:2]
        assert 0 < radius <= 1.5 * 0.5 * math.hypot(*shorter)


def _pinocchio_mesh_check(
    pin: Any, urdf: Path, base: str, tip: str, packages: Path
) -> tuple[int, int]:
    """(vertices checked, vertices outside every capsule of their link) over 20 random states;
    ``packages`` is the folder holding the meshes' ``package://`` packages."""
    chain = load_urdf(urdf, base, tip)
    model = pin.buildModelFromUrdf(str(urdf))
    geometry = pin.buildGeomFromUrdf(
        model, str(urdf), pin.GeometryType.COLLISION, package_dirs=[str(packages)]
    )
    data, geometry_data = model.createData(), pin.GeometryData(geometry)
    link_of = {model.getJointId(name): k for k, name in enumerate(chain.joint_names)}
    rng = np.random.default_rng(3)
    checked = outside = 0
    for _ in range(20):
        q = rng.uniform(np.maximum(chain.lower, -np.pi), np.minimum(chain.upper, np.pi))
        q_pin = pin.neutral(model)
        for k, name in enumerate(chain.joint_names):
            joint = model.joints[model.getJointId(name)]
            angle = [q[k]] if joint.nq == 1 else [math.cos(q[k]), math.sin(q[k])]  # continuous
            q_pin[joint.idx_q : joint.idx_q + joint.nq] = angle
        pin.forwardKinematics(model, data, q_pin)
        pin.updateFramePlacements(model, data)
        pin.updateGeometryPlacements(model, data, geometry, geometry_data)
        starts, ends = capsule_segments(chain, q)
        T_world_base = data.oMf[model.getFrameId(base)]
        for obj, placement in zip(geometry.geometryObjects, geometry_data.oMg, strict=True):
            link = link_of.get(obj.parentJoint)
            mesh = type(obj.geometry).__name__.startswith("BVHModel")
            if link is None or not mesh:  # the fixed base, a finger off the chain; not a mesh
                continue
            M = T_world_base.inverse() * placement
            vertices = np.asarray(obj.geometry.vertices()) @ M.rotation.T + M.translation
            inside = np.zeros(len(vertices), dtype=bool)
            for b in np.flatnonzero(chain.collision.links == link):
                ab = ends[b] - starts[b]
                t = np.clip((vertices - starts[b]) @ ab / max(float(ab @ ab), 1e-300), 0.0, 1.0)
                gap = np.linalg.norm(vertices - starts[b] - t[:, None] * ab, axis=1)
                inside |= gap <= chain.collision.radii[b] + TOL
            checked += len(vertices)
            outside += int(np.count_nonzero(~inside))
    return checked, outside


@pytest.mark.parametrize(
    ("urdf", "base", "tip"),
    [
        ("ur_description/urdf/ur5_robot.urdf", "base_link", "tool0"),
        ("kinova_description/robots/kinova.urdf", "base", "j2s6s200_end_effector"),
    ],
    ids=["ur5-stl", "kinova-dae"],
)
def test_published_mesh_arms_are_inside_their_capsules(urdf: str, base: str, tip: str) -> None:
    pin = pytest.importorskip("pinocchio")
    robots = example_robot_data()
    checked, outside = _pinocchio_mesh_check(pin, robots / urdf, base, tip, robots.parents[1])
    assert checked > 10_000
    assert outside == 0, f"{outside} of {checked} vertices outside"


def _mesh_arm_scenario(folder: Path, collision: str = "urdf") -> Path:
    """The mesh arm's tip 0.3 m along y past a sphere its forearm's capsule meets on the plain
    motion (its centre line does not)."""
    robot = {"type": "urdf", "file": str(MESH_ARM), "base_link": "base", "tip_link": "flange"}
    data = {
        "name": f"mesh-arm-{collision}",
        "robot": robot | {"collision": collision},
        "q0": [0.0, 0.5, 1.0, 0.5],
        "path": {
            "waypoints": [[0.23934439, 0.3, -0.23413115]],
            "step": 0.002,
            "speed": 0.1,
            "tolerance": 0.002,
        },
        "obstacles": [{"center": [0.30, 0.17, -0.02], "radius": 0.03}],
        "avoidance": {"safety_radius": 0.12, "full_priority_radius": 0.06, "escape_speed": 0.1},
        "max_steps": 2000,
    }
    path = folder / f"mesh-arm-{collision}.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_a_mesh_arm_plans_with_clearance_to_its_meshes_capsules(tmp_path: Path) -> None:
    problem = load_scenario(str(_mesh_arm_scenario(tmp_path))).problem
    plain = plan(problem, "pinv")
    assert plain.status == "collision"  # the capsules are what the sphere meets ...
    centre_line = load_scenario(str(_mesh_arm_scenario(tmp_path, "segments"))).problem
    assert plan(centre_line, "pinv").status == "reached"  # ... not the links' centre lines
    result = plan(problem)
    assert result.status == "reached"
    chain, bodies = problem.chain, problem.chain.collision
    centre, radius = np.array([0.30, 0.17, -0.02]), 0.03
    least = math.inf
    for q in result.q:
        starts, ends = capsule_segments(chain, q)
        for b in range(len(bodies.radii)):
            d = distance_to_segment(centre, starts[b], ends[b]) - radius - bodies.radii[b]
            least = min(least, d)
    assert least > 0
    assert math.isclose(least, float(result.link_clearance.min()), abs_tol=1e-9)


def test_the_summary_lists_the_fitted_capsules(tmp_path: Path) -> None:
    """summary.json's robot.capsules: every capsule the plan was checked with, fitted to the
    meshes (not the centre line: radius > 0), with the joint that moves it."""
    from sidestep.planning.metrics import summarize

    problem = load_scenario(str(_mesh_arm_scenario(tmp_path))).problem
    capsules = summarize(problem, plan(problem))["robot"]["capsules"]
    bodies = problem.chain.collision
    assert [c["radius"] for c in capsules] == [float(r) for r in bodies.radii]
    assert [c["moved_by"] for c in capsules] == [
        problem.chain.joint_names[int(link)] for link in bodies.links
    ]
    assert all(c["radius"] > 0 and c["length"] >= 0 for c in capsules)


def _one_mesh_urdf(folder: Path, uri: str) -> Path:
    text = MESH_ARM.read_text().replace("meshes/cube.stl", uri)
    path = folder / "arm.urdf"
    path.write_text(text, encoding="utf-8")
    return path


def test_a_missing_mesh_names_the_urdf_the_link_and_the_uri(tmp_path: Path) -> None:
    uri = "package://my_arm/meshes/gone.stl"
    urdf = _one_mesh_urdf(tmp_path, uri)
    with pytest.raises(RobotModelError) as info:
        load_urdf(urdf, "base", "flange")
    assert info.value.field == "file"
    reason = info.value.reason
    assert reason.startswith(f"{urdf}: link 'l1' <collision> 1 <mesh> '{uri}': no such file")
    assert str(tmp_path / "my_arm" / "meshes" / "gone.stl") in reason


def _cli_scenario(folder: Path) -> Path:
    text = _mesh_arm_scenario(folder).read_text().replace(str(MESH_ARM), "arm.urdf")
    path = folder / "scenario.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_a_missing_mesh_through_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _one_mesh_urdf(tmp_path, "meshes/gone.stl")
    scenario = _cli_scenario(tmp_path)
    code = main(["run", str(scenario), "--no-figures", "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT
    assert err.count("\n") == 1, err
    assert err.startswith(f"sidestep: error: {scenario}: robot.file: {tmp_path / 'arm.urdf'}: ")
    assert "link 'l1' <collision> 1 <mesh> 'meshes/gone.stl': no such file" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("content", "words"),
    [(b"solid nothing\nendsolid nothing\n", "holds no vertices"), (b"\x00\x01garbage", "")],
    ids=["empty", "garbage"],
)
def test_a_mesh_that_cannot_be_used(tmp_path: Path, content: bytes, words: str) -> None:
    (tmp_path / "bad.stl").write_bytes(content)
    urdf = _one_mesh_urdf(tmp_path, "bad.stl")
    with pytest.raises(RobotModelError) as info:
        load_urdf(urdf, "base", "flange")
    assert info.value.reason.startswith(f"{urdf}: link 'l1' <collision> 1 <mesh> 'bad.stl': ")
    assert f"{tmp_path / 'bad.stl'} " in info.value.reason
    assert words in info.value.reason


def test_package_uris_are_found_beside_the_urdf_and_on_ros_package_path(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    reference = load_urdf(MESH_ARM, "base", "flange").collision
    # the ROS layout: my_arm/urdf/arm.urdf, my_arm/meshes/cube.stl
    (tmp_path / "my_arm" / "urdf").mkdir(parents=True)
    (tmp_path / "my_arm" / "meshes").mkdir()
    shutil.copytree(DATA / "meshes", tmp_path / "my_arm" / "urdf" / "meshes")
    shutil.copy(CUBE, tmp_path / "my_arm" / "meshes" / "cube.stl")
    urdf = _one_mesh_urdf(tmp_path / "my_arm" / "urdf", "package://my_arm/meshes/cube.stl")
    beside = load_urdf(urdf, "base", "flange").collision
    # the package elsewhere, found through ROS_PACKAGE_PATH
    shutil.move(tmp_path / "my_arm" / "meshes", tmp_path / "cube_only")
    (tmp_path / "ros" / "my_arm").mkdir(parents=True)
    shutil.move(tmp_path / "cube_only", tmp_path / "ros" / "my_arm" / "meshes")
    with pytest.raises(RobotModelError, match="no such file"):
        load_urdf(urdf, "base", "flange")
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ros"))
    on_path = load_urdf(urdf, "base", "flange").collision
    for bodies in (beside, on_path):
        for field in ("links", "starts", "ends", "radii"):
            np.testing.assert_array_equal(getattr(bodies, field), getattr(reference, field))


# --- links with no collision shape ---------------------------------------------------------------


def _bare(folder: Path, l2: str = "") -> Path:
    """The mesh arm with l2's collision replaced by ``l2`` (nothing: no collision at all)."""
    text = MESH_ARM.read_text()
    start = text.index('<link name="l2">')
    end = text.index("</link>", start) + len("</link>")
    text = text[:start] + f'<link name="l2">{l2}</link>' + text[end:]
    shutil.copytree(DATA / "meshes", folder / "meshes")
    path = folder / "arm.urdf"
    path.write_text(text.replace("package://urdf/", ""), encoding="utf-8")
    return path


def test_a_link_without_collision_shapes_warns(tmp_path: Path) -> None:
    urdf = _bare(tmp_path)
    with pytest.warns(RobotModelWarning) as caught:
        chain = load_urdf(urdf, "base", "flange", link_radius=0.02)
    (warning,) = caught
    expected = (
        f"{urdf}: link 'l2' has no collision sphere, cylinder, capsule, box or mesh"
        ": its default segment of radius 0.02 is used"
    )
    assert str(warning.message) == expected
    assert warning.filename == __file__  # the caller's line, not the loader's
    (b,) = np.flatnonzero(chain.collision.links == 1)
    np.testing.assert_allclose(chain.collision.ends[b], [0.3, 0.0, 0.0])
    assert chain.collision.radii[b] == 0.02


def test_a_link_with_a_box_gets_the_capsule_of_its_mesh(tmp_path: Path) -> None:
    """l2's cube mesh scaled to 0.3 x 0.06 x 0.06 and placed at x = 0.15, written as the
    ``<box>`` it is: no warning, and the capsule the mesh gets (along x, the whole side)."""
    box = '<collision><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.06 0.06"/></geometry>'
    urdf = _bare(tmp_path, box + "</collision>")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        chain = load_urdf(urdf, "base", "flange", link_radius=0.02)
    (b,) = np.flatnonzero(chain.collision.links == 1)
    mesh = load_urdf(MESH_ARM, "base", "flange").collision
    (m,) = np.flatnonzero(mesh.links == 1)
    assert math.isclose(chain.collision.radii[b], mesh.radii[m], rel_tol=1e-9)
    assert chain.collision.radii[b] == 0.5 * math.hypot(0.06, 0.06)
    ends = sorted([chain.collision.starts[b], chain.collision.ends[b]], key=lambda e: e[0])
    np.testing.assert_allclose(ends, [[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]], atol=1e-15)
    # summary.json's robot.capsules lists it, as the plan was checked with it
    code = main(["run", str(_cli_scenario(tmp_path)), "--no-figures", "-o", str(tmp_path / "out")])
    assert code in (0, 1)
    (summary,) = (tmp_path / "out").glob("*/summary.json")
    capsules = json.loads(summary.read_text())["robot"]["capsules"]
    assert [c["radius"] for c in capsules] == [float(r) for r in chain.collision.radii]
    assert {"moved_by": "j2", "radius": 0.5 * math.hypot(0.06, 0.06), "length": 0.3} in capsules


def test_segments_and_the_built_in_arms_do_not_warn(tmp_path: Path) -> None:
    urdf = _bare(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_urdf(urdf, "base", "flange", collision="segments")
        load_urdf(MESH_ARM, "base", "flange")
        panda()
        iiwa14()


def test_the_cli_prints_the_warning_as_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    urdf = _bare(tmp_path)
    scenario = _cli_scenario(tmp_path)
    code = main(["run", str(scenario), "--no-figures", "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code in (0, 1)
    assert err == f"sidestep: warning: {urdf}: link 'l2' has no collision sphere, cylinder, " + (
        "capsule, box or mesh: its default segment of radius 0 is used\n"
    )
