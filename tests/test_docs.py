"""The API reference documents every public name, and only public names; the command line says
its version."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import sidestep

DOCS = Path(__file__).resolve().parents[1] / "docs"
ENTRY = re.compile(r"^::: sidestep\.(\w+)\s*$", re.M)


def documented() -> list[str]:
    """The names of every ``::: sidestep.NAME`` entry of docs/reference/, in page order."""
    return [
        name
        for page in sorted((DOCS / "reference").glob("*.md"))
        for name in ENTRY.findall(page.read_text())
    ]


def test_every_public_name_has_a_reference_entry() -> None:
    missing = sorted(set(sidestep.__all__) - set(documented()))
    assert not missing, f"no entry in docs/reference/ for: {', '.join(missing)}"


def test_the_reference_documents_only_public_names_once_each() -> None:
    names = documented()
    assert sorted(set(names) - set(sidestep.__all__)) == []
    assert len(names) == len(set(names))


def test_all_names_exist_and_are_unique() -> None:
    assert len(sidestep.__all__) == len(set(sidestep.__all__))
    for name in sidestep.__all__:
        assert hasattr(sidestep, name), name


def test_every_docs_page_in_the_docs_folder_is_in_the_navigation() -> None:
    nav = (DOCS.parent / "mkdocs.yml").read_text()
    # the benchmark's own tables, linked from comparison.md rather than pages of their own
    bench_tables = {
        "comparison/summary.md",
        "comparison/feasibility_summary.md",
        "comparison/cluttered_summary.md",
        "comparison/fresh_summary.md",
        "comparison/fresh_feasibility_summary.md",
        "comparison/held3_summary.md",
        "comparison/held3_rest_summary.md",
        "comparison/held4_summary.md",
        "comparison/held6_summary.md",
        "comparison/held7_summary.md",
    }
    pages = {str(p.relative_to(DOCS)) for p in DOCS.rglob("*.md")} - bench_tables
    assert sorted(page for page in pages if f": {page}" not in nav) == []


def test_the_command_line_prints_the_installed_version() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "sidestep.cli", "--version"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0
    assert result.stdout.strip() == f"sidestep {sidestep.__version__}"
    assert re.fullmatch(r"\d+\.\d+\.\d+.*", sidestep.__version__)
