"""The fuzz cases are timed (`harness.TIME_LIMIT_S`): compile (or load) the kernels first, so the
first case does not pay for numba's compilation (about 50 s on a cold cache, more under load)."""

from __future__ import annotations

import pytest

from sidestep import load_scenario, plan


@pytest.fixture(scope="session", autouse=True)
def compiled_kernels() -> None:
    for name in ("paper/case1", "robots/panda-rail-pose"):  # a position path, a full pose
        plan(load_scenario(name).problem)
