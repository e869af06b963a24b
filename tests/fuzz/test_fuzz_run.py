"""The adversarial round kept running: fuzzed scenario files and URDFs through `sidestep run`.

`test_fuzzed_scenarios` draws cases from `mutate.draw_case` and runs each in-process (through
`sidestep.cli.main`); `harness.check` asserts the outcome is sane (exit 0/1 with a finite
summary, or exit 2 with one line naming the file and field; no traceback, no numpy warning,
within a time and memory bound). ``SIDESTEP_FUZZ_EXAMPLES`` sets the number of cases (default
`EXAMPLES`, about 2-3 minutes on a 2-core machine; CI runs the default), and
``SIDESTEP_FUZZ_RANDOM=1`` draws new ones (otherwise the same cases are drawn every run).

The corpus (``corpus/*.yaml``, with a ``.urdf`` beside those that name one) holds the cases found
so far, each replayed as an ordinary test, a few of them in a fresh process with its address
space limited. A new failure is printed by hypothesis with the scenario text (``note``): add it
to the corpus with a first line ``# expect: CODES [FIELD]`` once it is fixed.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

from .harness import check, run_in_process, run_subprocess
from .mutate import Case, draw_case

CORPUS = Path(__file__).parent / "corpus"
EXAMPLES = 800
#: Corpus cases replayed in a fresh ``python -m sidestep.cli`` process too.
IN_A_FRESH_PROCESS = ["alias-bomb", "deep-nesting", "nan-cylinder-length", "speed-1e-300"]


def _write(case: Case, folder: Path) -> Path:
    scenario = folder / "scenario.yaml"
    if isinstance(case.scenario, bytes):
        scenario.write_bytes(case.scenario)
    else:
        scenario.write_text(case.scenario, encoding="utf-8")
    if case.urdf is not None:
        urdf = folder / "arm.urdf"
        if isinstance(case.urdf, bytes):
            urdf.write_bytes(case.urdf)
        else:
            urdf.write_text(case.urdf, encoding="utf-8")
    return scenario


@settings(
    max_examples=int(os.environ.get("SIDESTEP_FUZZ_EXAMPLES", EXAMPLES)),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    # the same cases on every run unless SIDESTEP_FUZZ_RANDOM is set: CI checks a known set (a
    # random run in CI found the two denormal cases now in the corpus); explore with it set
    derandomize=not os.environ.get("SIDESTEP_FUZZ_RANDOM"),
)
@given(data=st.data())
def test_fuzzed_scenarios(data: st.DataObject) -> None:
    case = draw_case(data)
    figures = data.draw(st.sampled_from([False] * 9 + [True]), label="figures")
    note(f"scenario ({case.base}):\n{case.scenario[:5000]!s}")
    if case.urdf is not None:
        note(f"arm.urdf:\n{case.urdf[:5000]!s}")
    with tempfile.TemporaryDirectory() as folder:
        scenario = _write(case, Path(folder))
        out = Path(folder) / "out"
        check(run_in_process(scenario, out, figures), scenario, out)


def _corpus() -> list[Path]:
    return sorted(CORPUS.glob("*.yaml"))


@pytest.mark.parametrize("scenario", _corpus(), ids=lambda path: path.stem)
def test_corpus_case(scenario: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    check(run_in_process(scenario, out), scenario, out)


@pytest.mark.parametrize("name", IN_A_FRESH_PROCESS)
def test_corpus_case_in_a_fresh_process(name: str, tmp_path: Path) -> None:
    scenario = CORPUS / f"{name}.yaml"
    out = tmp_path / "out"
    check(run_subprocess(scenario, out), scenario, out)


def test_every_corpus_case_says_what_it_expects() -> None:
    cases = _corpus()
    assert len(cases) >= 15
    for path in cases:
        with path.open("rb") as file:
            assert file.readline().startswith(b"# expect: "), path
