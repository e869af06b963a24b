"""Batch planning on a process pool gives the same plans as planning one by one."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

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
    assert "not >= 1" in capsys.readouterr().err
