"""Batch planning on a process pool gives the same plans as planning one by one."""

from __future__ import annotations

import numpy as np
import pytest

from sidestep import load_scenario
from sidestep.cli import EXIT_BAD_INPUT, main
from sidestep.planning.batch import plan_many

NAMES = ["paper/case1", "paper/case2", "paper/dynamic"]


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
