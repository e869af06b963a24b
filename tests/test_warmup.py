"""The first-compile notice speaks when numba compiles one of sidestep's kernels, and only then;
after `warm_up` a run of the built-in scenarios compiles nothing."""

from __future__ import annotations

import io
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from numba.core import event

import sidestep
from sidestep import cli
from sidestep.cli import main
from sidestep.warmup import NOTICE, _Compiles

# compiles a function of its own (no notice), then one of sidestep's smallest kernels: on an
# empty cache it compiles (the notice, once), on the cache the first run left it loads (none)
SCRIPT = """
import numpy as np
from numba import njit
from sidestep.geometry.distance import segment_parameter
from sidestep.warmup import compile_notice

with compile_notice():
    njit(lambda x: x + 1)(1.0)
    print("own function done", flush=True)
    segment_parameter(np.zeros(3), np.ones(3), np.ones(3))
    segment_parameter(np.zeros(3), np.ones(3), np.zeros(3))
"""


def _run_script(cache: Path) -> str:
    env = os.environ | {
        "NUMBA_CACHE_DIR": str(cache),
        "PYTHONPATH": os.pathsep.join(
            [str(Path(sidestep.__file__).parents[1]), os.environ.get("PYTHONPATH", "")]
        ),
    }
    result = subprocess.run(
        [sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, check=True
    )
    return result.stderr


def test_the_notice_is_printed_once_on_a_cold_cache_and_not_on_a_warm_one(tmp_path: Path) -> None:
    cold = _run_script(tmp_path)
    assert cold.count(NOTICE) == 1
    assert _run_script(tmp_path).count(NOTICE) == 0


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize("terminal", [True, False])
def test_the_cli_prints_the_notice_on_a_terminal_only(
    monkeypatch: pytest.MonkeyPatch, terminal: bool
) -> None:
    from sidestep.geometry.distance import segment_parameter

    def compiling() -> int:  # numba's event of two compiles of a sidestep kernel, as numba sends
        data = {"dispatcher": segment_parameter, "args": (), "return_type": None}
        for _ in range(2):
            with event.trigger_event("numba:compile", data=data):
                pass
        return 0

    stream = _Terminal() if terminal else io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)
    monkeypatch.setattr(cli, "_list", compiling)
    assert main(["scenarios"]) == 0
    assert stream.getvalue() == (NOTICE + "\n" if terminal else "")


def test_after_warmup_the_built_in_scenarios_compile_nothing(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["warmup"]) == 0
    assert re.fullmatch(
        r"sidestep warmup: (compiled \d+ kernel signatures|nothing to compile: every kernel "
        r"loaded from numba's cache); \d+ plans in \d+\.\d s\n",
        capsys.readouterr().out,
    )
    counter = _Compiles()
    names = ["paper/case1", "robots/panda-spheres", "robots/panda-rail-pose"]
    with event.install_listener("numba:compile", counter):
        main(["run", *names, "--replay", "-q", "-o", str(tmp_path)])
        main(["bench", *names, "--feasibility", "--no-figures", "-q", "-o", str(tmp_path / "b")])
    assert counter.count == 0
