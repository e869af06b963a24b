"""No function in src/ runs over `MAX_LINES` lines (def to last line, docstring included) unless a
``# long: <reason>`` comment beside its def says why it should stay whole.

"Beside its def": on the ``def`` line, or on the line above it (above its decorators, if any).
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "sidestep"

#: The longest a function may be without a reason, lines.
MAX_LINES = 80

REASON = re.compile(r"#\s*long:\s*\S")


def _functions(
    body: list[ast.stmt], prefix: str = ""
) -> Iterator[tuple[str, ast.FunctionDef | ast.AsyncFunctionDef]]:
    """Every function under ``body``, nested ones included, with its dotted qualified name."""
    for node in body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            yield prefix + node.name, node
            yield from _functions(node.body, f"{prefix}{node.name}.")
        elif isinstance(node, ast.ClassDef):
            yield from _functions(node.body, f"{prefix}{node.name}.")
        elif isinstance(node, ast.If | ast.Try | ast.With):
            yield from _functions(node.body, prefix)


def long_functions(root: Path = SRC) -> dict[str, tuple[int, bool]]:
    """``module:qualname`` -> (lines, has a ``# long:`` reason) of every function in the modules
    under ``root`` over `MAX_LINES` lines, modules named relative to ``root``."""
    found = {}
    for path in sorted(root.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        lines = text.splitlines()
        for name, node in _functions(ast.parse(text).body):
            length = (node.end_lineno or node.lineno) - node.lineno + 1
            if length <= MAX_LINES:
                continue
            first = min([node.lineno, *(d.lineno for d in node.decorator_list)])
            beside = lines[max(first - 2, 0) : node.lineno]
            reason = any(REASON.search(line) for line in beside)
            found[f"{path.relative_to(root).as_posix()}:{name}"] = (length, reason)
    return found


def test_long_functions_say_why() -> None:
    unexplained = {
        name: length for name, (length, reason) in long_functions().items() if not reason
    }
    assert not unexplained, (
        f"functions over {MAX_LINES} lines without a '# long: <reason>' comment beside the def "
        f"(split them at their phases, or say why they stay whole): {unexplained}"
    )


def test_the_check_finds_long_functions_and_their_reasons(tmp_path: Path) -> None:
    body = "\n".join(f"        x{i} = {i}" for i in range(MAX_LINES))
    (tmp_path / "m.py").write_text(
        f"class A:\n    def long(self):\n{body}\n\n"
        f"    @property\n    def short(self):\n        return 1\n\n"
        f"# long: one table, read top to bottom\n@staticmethod\ndef kept():\n{body}\n"
    )
    found = long_functions(tmp_path)
    assert found == {"m.py:A.long": (MAX_LINES + 1, False), "m.py:kept": (MAX_LINES + 1, True)}
