"""Hypothesis strategies that break scenario files and URDFs the way an adversary would.

A case starts from a valid scenario (`BASES`: built-in paper and robot scenarios and a small URDF
arm, each capped at `MAX_PLAN_STEPS` steps) and applies one to three document mutations (a value
replaced by an extreme, a wrong type, NaN or inf; a field deleted or added; a number scaled by up
to 1e±300; a list repeated), then, sometimes, a mutation of the text (an alias bomb, deep
nesting, a duplicated line, a cut, padding to about the size limit, bytes that are not UTF-8, a
tab). For the URDF arm, the URDF itself may be mutated: any attribute set to an extreme or
malformed number, an element removed, duplicated or emptied.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from importlib import resources
from typing import Any

import yaml
from hypothesis import strategies as st
from lxml import etree

from sidestep.limits import MAX_FILE_BYTES

#: Bases are cut to this many steps, and mutations asking for more are not drawn (a valid plan
#: of a billion steps is slow, not wrong).
MAX_PLAN_STEPS = 400

URDF_ARM = """<?xml version="1.0"?>
<robot name="fuzz-arm">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.0" effort="10"/>
  </joint>
  <link name="l1">
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.04" length="0.2"/></geometry>
    </collision>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="2.0" effort="10"/>
  </joint>
  <link name="l2">
    <collision><origin xyz="0.15 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.03" length="0.3"/></geometry></collision>
    <visual><geometry><box size="0.3 0.05 0.05"/></geometry></visual>
  </link>
  <joint name="j3" type="revolute">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" velocity="2.0" effort="10"/>
  </joint>
  <link name="l3">
    <collision><origin xyz="0.1 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.15 0 0" rpy="0 1.5707963 0"/>
      <geometry><capsule radius="0.02" length="0.1"/></geometry></collision>
  </link>
  <joint name="j4" type="prismatic">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" velocity="0.5" effort="10"/>
  </joint>
  <link name="l4"/>
  <joint name="tip" type="fixed">
    <parent link="l4"/><child link="flange"/><origin xyz="0.05 0 0"/>
  </joint>
  <link name="flange"/>
</robot>
"""

URDF_SCENARIO: dict[str, Any] = {
    "name": "fuzz-urdf",
    "robot": {"type": "urdf", "file": "arm.urdf", "base_link": "base", "tip_link": "flange"},
    "q0": [0.0, 0.3, 0.3, 0.05],
    # the tip starts near (0.517, 0, 0.087); a short move up and sideways
    "path": {"waypoints": [[0.45, 0.1, 0.2]], "step": 0.01, "speed": 0.1, "tolerance": 0.002},
    "obstacles": [
        {"center": [0.3, 0.15, 0.1], "radius": 0.04},
        {
            "center": [0.2, -0.2, 0.5],
            "radius": 0.05,
            "motion": {"to": [0.3, 0.0, 0.4], "duration": 2.0},
        },
    ],
    "avoidance": {"safety_radius": 0.12, "full_priority_radius": 0.06, "escape_speed": 0.1},
    "max_steps": MAX_PLAN_STEPS,
}


def _builtin(name: str) -> dict[str, Any]:
    text = (resources.files("sidestep") / "scenarios" / f"{name}.yaml").read_text("utf-8")
    document = yaml.safe_load(text)
    document["max_steps"] = MAX_PLAN_STEPS
    document.pop("description", None)
    return dict(document)


BASES: dict[str, dict[str, Any]] = {
    "case1": _builtin("paper/case1"),
    "case1-box": _builtin("paper/case1-box"),
    "dynamic": _builtin("paper/dynamic"),
    "sliding": _builtin("paper/sliding-two-holes"),
    "panda": _builtin("robots/panda-spheres"),
    "urdf": URDF_SCENARIO,
}

EXTREME_FLOATS = [
    math.nan,
    math.inf,
    -math.inf,
    1e300,
    -1e300,
    1e-300,
    -1e-300,
    5e-324,
    0.0,
    -0.0,
    -1.0,
    1e9,
    1.000001e9,
]
EXTREME_INTS = [0, -1, 1, 2, 3, 2**31, 2**63, 10**30, 100_001, 10**9 + 1]
ODD_VALUES: list[Any] = [
    None,
    True,
    False,
    "",
    "x" * 300,
    "nan",
    ".inf",
    "1e3",
    "planar",
    "urdf",
    "panda",
    "ring",
    "literal",
    "../escape",
    "a/b",
    "name with spaces",
    [],
    {},
    [1.0],
    [[1.0, 2.0]],
    [1.0, 2.0, 3.0, 4.0],
    {"type": "planar"},
    {"to": [1.0, 1.0]},
    {"points": []},
]

values = st.one_of(
    st.sampled_from(EXTREME_FLOATS),
    st.sampled_from(EXTREME_INTS),
    st.sampled_from(ODD_VALUES),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**20), max_value=10**20),
    st.text(max_size=40),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=5),
    st.lists(st.sampled_from(EXTREME_FLOATS), min_size=2, max_size=3),
)

Path = tuple[Any, ...]


def paths(node: Any, prefix: Path = ()) -> list[Path]:
    """Every location in a document: keys of mappings and indices of lists, depth first."""
    out: list[Path] = [prefix]
    if isinstance(node, dict):
        for key, item in node.items():
            out += paths(item, (*prefix, key))
    elif isinstance(node, list):
        for index, item in enumerate(node):
            out += paths(item, (*prefix, index))
    return out


def _get(document: Any, path: Path) -> Any:
    for part in path:
        document = document[part]
    return document


def _set(document: Any, path: Path, value: Any) -> Any:
    value = copy.deepcopy(value)  # drawn values are shared: later mutations must not reach them
    if not path:
        return value
    _get(document, path[:-1])[path[-1]] = value
    return document


def _mutate_document(data: st.DataObject, document: Any) -> Any:
    every = paths(document)
    leaves = [p for p in every if not isinstance(_get(document, p), (dict, list))] or every
    # three times in four a value (the subtle case), else any part, the whole document included
    where = data.draw(
        st.one_of(*[st.sampled_from(leaves)] * 3, st.sampled_from(every)), label="where"
    )
    target = _get(document, where)
    number = isinstance(target, (int, float)) and not isinstance(target, bool)
    kinds = ["set", "scale", "perturb", "perturb", "perturb"] if number else ["set"]
    if where:
        kinds.append("delete")
    if isinstance(target, dict):
        kinds.append("add")
    if isinstance(target, list):
        kinds += ["repeat", "empty"]
    kind = data.draw(st.sampled_from(kinds), label="kind")
    if kind == "set":
        return _set(document, where, data.draw(values, label="value"))
    if kind == "scale":
        factor = data.draw(st.sampled_from([1e-300, 1e-30, 1e-9, -1.0, 1e9, 1e30, 1e300]))
        return _set(document, where, target * factor)
    if kind == "perturb":  # a plausible value, so that planning is reached and fuzzed too
        factor = data.draw(st.floats(0.7, 1.4), label="factor")
        value = target * factor + data.draw(st.floats(-0.05, 0.05), label="shift")
        return _set(document, where, round(value) if isinstance(target, int) else value)
    if kind == "delete":
        parent = _get(document, where[:-1])
        del parent[where[-1]]
        return document
    if kind == "add":
        key = data.draw(st.sampled_from(["colour", "type", "radius", "motion", "ring", "0"]))
        target[key] = data.draw(values, label="added")
        return document
    if kind == "repeat":
        return _set(document, where, target * data.draw(st.sampled_from([2, 50, 1000])))
    return _set(document, where, [])


def _bomb(levels: int) -> str:
    lines = ['  l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for k in range(1, levels):
        lines.append(f"  l{k}: &l{k} [" + ", ".join([f"*l{k - 1}"] * 9) + "]")
    return "bomb:\n" + "\n".join(lines) + "\n"


def _mutate_text(data: st.DataObject, text: str) -> str | bytes:
    kind = data.draw(
        st.sampled_from(
            ["none"] * 24
            + ["bomb", "nest", "duplicate", "cut", "pad", "not utf-8", "tab", "anchor"]
        ),
        label="text mutation",
    )
    lines = text.splitlines(keepends=True)
    if kind == "bomb":  # anchors first, then a field given the largest
        levels = data.draw(st.integers(2, 10))
        field = data.draw(st.sampled_from(["method", "name", "q0", "obstacles", "max_steps"]))
        body = "".join(line for line in lines if not line.startswith(f"{field}:"))
        return _bomb(levels) + body + f"{field}: *l{levels - 1}\n"
    if kind == "nest":
        depth = data.draw(st.sampled_from([20, 31, 32, 33, 100, 500, 5000]))
        field = data.draw(st.sampled_from(["max_steps", "q0", "obstacles", "colour"]))
        body = "".join(line for line in lines if not line.startswith(f"{field}:"))
        return body + f"{field}: " + "[" * depth + "1" + "]" * depth + "\n"
    if kind == "duplicate" and lines:
        k = data.draw(st.integers(0, len(lines) - 1))
        return "".join([*lines[: k + 1], lines[k], *lines[k + 1 :]])
    if kind == "cut":
        return text[: data.draw(st.integers(0, len(text)))]
    if kind == "pad":
        size = data.draw(st.sampled_from([MAX_FILE_BYTES - 2 * len(text), MAX_FILE_BYTES + 1]))
        return text + "#" * max(0, size - len(text) - 1) + "\n"
    if kind == "not utf-8":
        k = data.draw(st.integers(0, len(text)))
        return text[:k].encode() + b"\xff\xfe" + text[k:].encode()
    if kind == "tab":
        return text.replace("  ", "\t", 1)
    if kind == "anchor":  # a legitimate alias: the first list repeated
        return text.replace("- ", "- &first ", 1) + ("again: *first\n" if "&first" in text else "")
    return text


@dataclass(frozen=True)
class Case:
    """Files to write: the scenario (text or bytes) and, for a URDF base, the URDF."""

    base: str
    scenario: str | bytes
    urdf: str | bytes | None


def _mutate_urdf(data: st.DataObject, text: str) -> str | bytes:
    root = etree.fromstring(text.encode())
    elements = [e for e in root.iter() if isinstance(e.tag, str)]
    attributes = [(e, name) for e in elements for name in sorted(e.attrib)]
    element = data.draw(st.sampled_from(elements), label="element")
    kind = data.draw(
        st.sampled_from(["attribute"] * 4 + ["remove", "duplicate", "empty", "cut"]),
        label="urdf mutation",
    )
    if kind == "attribute":
        element, name = data.draw(st.sampled_from(attributes), label="attribute")
        element.set(
            name,
            data.draw(
                st.sampled_from(
                    [
                        "nan",
                        "NaN",
                        "inf",
                        "-inf",
                        "1e300",
                        "-1e300",
                        "1e-300",
                        "-1",
                        "0",
                        "",
                        "abc",
                        "1 2",
                        "0 0 0",
                        "nan 0 0",
                        "1 2 3 4",
                        "j1",
                        "l1",
                        "base",
                        "0x10",
                    ]
                ),
                label="attribute value",
            ),
        )
    elif kind == "remove" and element is not root:
        element.getparent().remove(element)
    elif kind == "duplicate" and element is not root:
        element.addnext(copy.deepcopy(element))
    elif kind == "empty":
        for child in list(element):
            element.remove(child)
    elif kind == "cut":
        return text[: data.draw(st.integers(0, len(text)))]
    return etree.tostring(root, encoding="unicode")


def draw_case(data: st.DataObject) -> Case:
    """One mutated scenario (and URDF) from the strategies of the module docstring."""
    base = data.draw(st.sampled_from(sorted(BASES)), label="base")
    document: Any = copy.deepcopy(BASES[base])
    urdf: str | bytes | None = URDF_ARM if base == "urdf" else None
    mutate_urdf = urdf is not None and data.draw(st.booleans(), label="mutate the URDF")
    if mutate_urdf:
        assert isinstance(urdf, str)
        urdf = _mutate_urdf(data, urdf)
    count = data.draw(st.integers(0 if mutate_urdf else 1, 3), label="mutations")
    for _ in range(count):
        document = _mutate_document(data, document)
    if isinstance(document, dict):
        steps = document.get("max_steps")
        if isinstance(steps, int) and not isinstance(steps, bool) and steps > MAX_PLAN_STEPS:
            document["max_steps"] = data.draw(st.sampled_from([MAX_PLAN_STEPS, 10**30, -5]))
    text = yaml.safe_dump(document, sort_keys=False, default_flow_style=None, allow_unicode=True)
    return Case(base, _mutate_text(data, text), urdf)
