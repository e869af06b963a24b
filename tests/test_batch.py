"""Batch planning on a process pool gives the same plans as planning one by one."""

from __future__ import annotations

import hashlib
import os
import pickle
import shutil
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest

import sidestep
from sidestep import load_scenario, plan
from sidestep.cli import EXIT_BAD_INPUT, main
from sidestep.planning.batch import plan_many

NAMES = ["paper/case1", "paper/case2", "paper/dynamic"]


def _writable_flags(value: object, seen: set[int]) -> list[bool]:
    """Every array's writeable flag in ``value`` (through attributes, tuples, lists, dicts)."""
    if id(value) in seen:
        return []
    seen.add(id(value))
    if isinstance(value, np.ndarray):
        return [bool(value.flags.writeable)]
    if isinstance(value, dict):
        value = list(value.values())
    elif hasattr(value, "__dict__"):
        value = list(vars(value).values())
    if isinstance(value, tuple | list):
        return [flag for item in value for flag in _writable_flags(item, seen)]
    return []


def _compiled_signatures() -> int:
    from sidestep.control.law import joint_velocity
    from sidestep.planning.loop import run_steps

    return len(run_steps.signatures) + len(joint_velocity.signatures)


@pytest.mark.parametrize("name", ["paper/dynamic", "robots/panda-spheres"])
def test_a_pickled_problem_needs_no_new_compile(name: str) -> None:
    # a worker of `run -j` gets its problem pickled; were its arrays typed apart from the
    # parent's (writable against read-only), every kernel would compile again in every worker
    problem = load_scenario(name).problem
    plan(problem)
    before = _compiled_signatures()
    copied = pickle.loads(pickle.dumps(problem))
    assert _writable_flags(copied, set()) == _writable_flags(problem, set())
    plan(copied)
    assert _compiled_signatures() == before


def test_a_pool_plans_what_one_process_plans() -> None:
    problems = [load_scenario(name).problem for name in NAMES]
    methods = ["gp-wadv", "pinv", "gp-wadv"]
    here = dict(plan_many(problems, methods, jobs=1))
    pooled = list(plan_many(problems, methods, jobs=2))
    assert [k for k, _ in pooled] == [0, 1, 2]
    for k, trajectory in pooled:
        assert trajectory.method == methods[k]
        assert trajectory.status == here[k].status
        # the same compiled code; BLAS may round differently in another process
        np.testing.assert_allclose(trajectory.q, here[k].q, rtol=0, atol=1e-12)


def test_bad_batch_arguments() -> None:
    problems = [load_scenario("paper/case1").problem]
    with pytest.raises(ValueError, match="one per problem"):
        list(plan_many(problems, ["gp-wadv", "pinv"]))
    with pytest.raises(ValueError, match="jobs"):
        list(plan_many(problems, jobs=0))


def test_cli_jobs(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "out"
    assert main(["run", *NAMES[:2], "-j", "2", "--no-figures", "-o", str(out)]) == 0
    assert (out / "paper-case2" / "summary.json").is_file()
    with pytest.raises(SystemExit) as exit_info:
        main(["run", NAMES[0], "-j", "0", "-o", str(out)])
    assert exit_info.value.code == EXIT_BAD_INPUT
    assert "is not a whole number >= 1" in capsys.readouterr().err


def _seed_cache(cache: Path) -> None:
    """Copy the compiled kernels this session has into ``cache`` (laid out as numba lays out a
    ``NUMBA_CACHE_DIR``), so that the subprocesses load rather than compile: only a speed-up,
    whatever is missing they compile."""
    from numba.core.caching import _CacheLocator

    package = Path(sidestep.__file__).parent
    for source in package.rglob("*.py"):
        if numba.config.CACHE_DIR:
            found = Path(numba.config.CACHE_DIR) / _CacheLocator.get_suitable_cache_subpath(source)
        else:
            found = source.parent / "__pycache__"
        target = cache / _CacheLocator.get_suitable_cache_subpath(source)
        for file in found.glob(f"{source.stem}.*.nb[ic]") if found.is_dir() else ():
            target.mkdir(parents=True, exist_ok=True)
            shutil.copy2(file, target / file.name)


def _cache_files(cache: Path) -> dict[str, str]:
    """Every index and data file of the cache, by path, with a hash of its bytes."""
    return {
        str(path.relative_to(cache)): hashlib.sha256(path.read_bytes()).hexdigest()
        for path in sorted(cache.rglob("*.nb[ic]"))
    }


def test_a_pooled_run_after_a_serial_one_compiles_nothing(tmp_path: Path) -> None:
    # issue 14: a worker that typed its problem apart from the parent's compiled every kernel
    # again and wrote a second cache file for each; a planar and a 3-D arm, one sphere moving
    cache = tmp_path / "numba"
    _seed_cache(cache)
    env = os.environ | {
        "NUMBA_CACHE_DIR": str(cache),
        "PYTHONPATH": os.pathsep.join(
            [str(Path(sidestep.__file__).parents[1]), os.environ.get("PYTHONPATH", "")]
        ),
    }
    names = ["paper/case1", "paper/dynamic", "robots/panda-moving-sphere"]
    run = [sys.executable, "-m", "sidestep.cli", "run", *names, "--no-figures", "-o"]
    serial = subprocess.run(
        [*run, str(tmp_path / "serial")], env=env, capture_output=True, text=True, check=True
    )
    warm = _cache_files(cache)
    assert warm, serial.stderr
    subprocess.run(
        [*run, str(tmp_path / "pooled"), "-j", "2"], env=env, capture_output=True, check=True
    )
    assert _cache_files(cache) == warm
    for name in ("paper-case1", "paper-dynamic", "panda-moving-sphere"):
        assert (tmp_path / "pooled" / name / "summary.json").is_file()
