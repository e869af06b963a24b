"""The README's Python example runs as written (examples are smoke tests)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_api_example(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    match = re.search(r"## Python API\n\n```python\n(.*?)```", README.read_text(), re.S)
    assert match, "README lost its Python API example"
    monkeypatch.chdir(tmp_path)
    exec(compile(match.group(1), str(README), "exec"), {})
    assert (tmp_path / "out" / "paper-case2" / "summary.json").is_file()


def test_readme_starts_with_the_two_commands() -> None:
    commands = re.findall(r"```bash\n(.*?)\n```", README.read_text(), re.S)[:2]
    assert commands[0].endswith("sidestep run paper/case1")
    assert commands[1].endswith('pip install ".[test]" && pytest')
