"""YAML documents read within bounds: size, nesting depth, alias expansion, duplicate keys.

A scenario file is read by PyYAML's safe loader (its C parser, libyaml, where PyYAML was built
with it: about four times faster than the pure-Python one), with a composer that counts as it
builds the document:

* the file may hold at most `MAX_FILE_BYTES` bytes (checked while reading, before parsing);
* collections may nest at most `MAX_DEPTH` deep (a scenario needs 7);
* the document, aliases expanded (``*name`` counted as a copy of what ``&name`` marks), may hold
  at most `MAX_NODES` values, so a "billion laughs" file of a few hundred bytes is refused
  instead of being expanded by whatever walks it next; an alias inside what it names is refused;
* a mapping may not give one key twice (YAML says keys are unique; PyYAML keeps the last).

Every refusal is a `ScenarioError` naming the file and the line and column; a nesting or alias
refusal names the top-level field it happened in, a duplicate key names the key.
"""

from __future__ import annotations

import re
import stat
from pathlib import Path
from typing import Any

import yaml
from yaml.composer import Composer
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.events import AliasEvent
from yaml.nodes import MappingNode, Node, ScalarNode
from yaml.resolver import Resolver

from sidestep.errors import ScenarioError, brief, brief_repr
from sidestep.limits import MAX_DEPTH, MAX_FILE_BYTES, MAX_NODES

_Parser: Any
try:
    from yaml.cyaml import CParser as _Parser  # type: ignore[attr-defined]  # libyaml
except ImportError:  # PyYAML built without libyaml
    from yaml.parser import Parser
    from yaml.reader import Reader
    from yaml.scanner import Scanner

    class _Parser(Reader, Scanner, Parser):  # type: ignore[no-redef]
        def __init__(self, stream: str) -> None:
            Reader.__init__(self, stream)
            Scanner.__init__(self)
            Parser.__init__(self)


class _Refused(yaml.MarkedYAMLError):
    """A document outside the bounds; ``field`` is the top-level key it happened under."""

    def __init__(self, field: str, problem: str, mark: Any) -> None:
        super().__init__(problem=problem, problem_mark=mark)
        self.field = field


class _Loader(Composer, _Parser, SafeConstructor, Resolver):  # type: ignore[misc]
    """PyYAML's safe loader with the bounds of the module docstring, reading ``1e-3`` as a
    number (YAML 1.2), not as text."""

    def __init__(self, stream: str) -> None:
        _Parser.__init__(self, stream)
        Composer.__init__(self)
        SafeConstructor.__init__(self)
        Resolver.__init__(self)
        self._depth = 0
        self._nodes = 0
        self._sizes: dict[str, int] = {}
        self._top = ""

    def compose_node(self, parent: Node | None, index: Any) -> Node | None:
        if self._depth == 1 and isinstance(index, ScalarNode):
            self._top = brief(index.value, 40)
        event = self.peek_event()
        if isinstance(event, AliasEvent):
            anchor = event.anchor or ""
            size = self._sizes.get(anchor)
            if size is None and anchor in self.anchors:
                raise _Refused(
                    self._top,
                    f"alias *{brief(anchor, 40)} inside what it names",
                    event.start_mark,
                )
            self._count(size or 0, event.start_mark)
            return super().compose_node(parent, index)
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise _Refused(self._top, f"nested deeper than {MAX_DEPTH} levels", event.start_mark)
        before = self._nodes
        node = super().compose_node(parent, index)
        self._depth -= 1
        self._count(1, event.start_mark)
        if event.anchor is not None:
            self._sizes[event.anchor] = self._nodes - before
        return node

    def _count(self, nodes: int, mark: Any) -> None:
        self._nodes += nodes
        if self._nodes > MAX_NODES:
            raise _Refused(
                self._top,
                f"more than {MAX_NODES:,} values with aliases expanded (aliases are copies)",
                mark,
            )

    def construct_mapping(self, node: MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
                seen.add(key)
            except TypeError:  # unhashable: the base class says so
                continue
            if duplicate:
                raise ConstructorError(
                    None, None, f"duplicate key {brief_repr(key)}", key_node.start_mark
                )
        return super().construct_mapping(node, deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def read_text(path: Path, source: str) -> str:
    """The UTF-8 text of the scenario file ``path`` (reported as ``source``), at most
    `MAX_FILE_BYTES` bytes.

    Raises:
        ScenarioError: not a regular file (a folder, a FIFO, a device), unreadable, too large
            or not UTF-8.
    """
    try:
        mode = path.stat().st_mode
    except OSError as error:
        raise ScenarioError(source, "", f"cannot be read ({error.strerror})") from None
    if stat.S_ISDIR(mode):
        raise ScenarioError(source, "", "is a folder, not a scenario file")
    if not stat.S_ISREG(mode):
        raise ScenarioError(source, "", "is not a regular file (a FIFO, socket or device)")
    try:
        with path.open("rb") as file:
            data = file.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise ScenarioError(source, "", f"cannot be read ({error.strerror})") from None
    if len(data) > MAX_FILE_BYTES:
        raise ScenarioError(
            source, "", f"is larger than {MAX_FILE_BYTES:,} bytes, the most a scenario file holds"
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise ScenarioError(source, "", "is not a UTF-8 text file") from None


def load_yaml(text: str, source: str) -> Any:
    """The one YAML document in ``text``, parsed within the bounds of the module docstring.

    Raises:
        ScenarioError: invalid YAML, or outside a bound (the field is the top-level key).
    """
    if len(text) > MAX_FILE_BYTES:
        raise ScenarioError(source, "", f"is larger than {MAX_FILE_BYTES:,} characters")
    loader = _Loader(text)
    try:
        return loader.get_single_data()
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        if isinstance(error, _Refused):
            raise ScenarioError(source, error.field, f"{error.problem}{where}") from None
        problem = getattr(error, "problem", None)
        context = getattr(error, "context", None)
        what = ": " + " ".join(str(p) for p in (context, problem) if p) if problem else ""
        raise ScenarioError(source, "", f"invalid YAML{where}{brief(what, 200)}") from None
    finally:
        loader.dispose()
