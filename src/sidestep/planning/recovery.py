"""Recovery from a stall (the paper's Remark 1, METHOD.md section 5 item 4).

A reactive law can come to rest in a local minimum: a link held against a sphere by the path
itself, the tip still short of its waypoint. Remark 1 restarts from the current state; we do what
that restart is for. When the plan has made no progress for `RecoveryPlan.window` steps, the
planner searches the self-motion at the current tip position for a configuration from which
progress resumes:

1. each candidate is a self-motion: for `RecoveryPlan.motion_steps` steps the tip is held (no
   path command) while a secondary joint velocity along a random direction, in the law's joint
   metric, is added through the null space (`sidestep.control.law.joint_velocity`'s ``bias``), so
   every damper, limit and the discrete check still apply and the arm never closes on a sphere
   faster than the law allows;
   one more candidate, where the tip is going round safety zones, is the other way round: no
   self-motion, the law's circulation axis reversed (`sidestep.control.law._slide`); the tip's
   deviation depends on the tip alone, so no self-motion frees a tip held between two zones;
2. the law then follows the path from there for `RecoveryPlan.window` steps; a candidate that
   collides, diverges or ends otherwise is rejected, the others are scored by the progress they
   make (a candidate that reaches the last waypoint wins at once);
3. the best candidate's self-motion is kept (it is recorded like any other steps) if its
   progress is at least a step's length (or half the length still to go), and the plan goes on
   from there; otherwise nothing is kept and the plan continues (and stalls, `stall_steps`
   after its last progress, as before).

Every candidate is planned with the same compiled loop as the plan itself
(`sidestep.planning.loop.run_steps`) from copies of its state, so what was tried is exactly what
is kept; the candidates' directions come from a generator seeded by the step, so a plan is
reproducible.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.control.law import GOING_ROUND
from sidestep.limits import MAX_STEPS
from sidestep.planning.loop import (
    BEST_REMAINING,
    LAST_PROGRESS,
    REACHED,
    RUNNING,
    STATUS,
    STEP,
    LoopArguments,
    run_steps,
)

#: Joint-space distance of a candidate's self-motion, rad (in the law's metric: a prismatic
#: joint's reach counts as one radian).
MOTION_DISTANCE = 1.0

#: Candidates tried per recovery.
CANDIDATES = 8

#: Recoveries at most per plan.
MAX_RECOVERIES = 6


@dataclass(frozen=True)
class RecoveryPlan:
    """How recoveries are searched for one problem.

    Attributes:
        window: steps without progress before a recovery is tried, and steps the law follows
            the path from each candidate to score it.
        motion_steps: steps of each candidate's self-motion.
        bias_speed: speed of the secondary velocity in the law's metric, rad/s.
        scales: the law's joint scales, shape (n,) (`sidestep.control.methods.joint_scales`).
        min_progress: the least progress (length) a candidate must make to be kept.
    """

    window: int
    motion_steps: int
    bias_speed: float
    scales: FloatArray
    min_progress: float

    @classmethod
    def create(
        cls,
        stall_steps: int,
        step: float,
        escape_speed: float,
        reach: float,
        dt: float,
        scales: FloatArray,
    ) -> RecoveryPlan:
        """The plan for a problem: a quarter of the stall window (at least 20 steps); a
        self-motion of `MOTION_DISTANCE` at a speed that moves a point one reach out at twice
        the escape speed; progress of one step's length."""
        bias_speed = 2.0 * escape_speed / reach
        rate = bias_speed * dt  # rad per step; 0 where a denormal step underflows
        steps = np.ceil(MOTION_DISTANCE / rate) if rate > 0.0 else np.inf
        motion_steps = max(1, int(min(steps, MAX_STEPS)))
        return cls(max(20, stall_steps // 4), motion_steps, bias_speed, scales, step)


def stuck(state: np.ndarray, plan: RecoveryPlan) -> bool:
    """The loop state (`sidestep.planning.loop.STEP`, ...) has made no progress for
    ``plan.window`` steps."""
    return int(state[STEP] - state[LAST_PROGRESS]) >= plan.window


def recover(
    arguments: LoopArguments,
    plan: RecoveryPlan,
    q: FloatArray,
    law_state: FloatArray,
    state: np.ndarray,
    fstate: np.ndarray,
    records: tuple[Any, ...],
    last: int,
) -> bool:
    """Search and keep a self-motion from which progress resumes (the module docstring).

    Args:
        arguments: `run_steps`'s first nine arguments (`LoopArguments`) for the problem.
        plan: the recovery's numbers.
        q, law_state, state, fstate: the loop's state, advanced in place past the kept
            self-motion (left as they were if none is kept).
        records: the `Records` fields; the kept self-motion's rows are written from
            ``state[ROWS]`` on (rows after the loop's current one may be overwritten either way).
        last: the loop's last step + 1 (max_steps + 1).

    Returns:
        True if a self-motion was kept.
    """
    n = q.shape[0]
    step = int(state[STEP])
    rng = np.random.default_rng([0x5EC0, step])
    saved = (q.copy(), law_state.copy(), state.copy(), fstate.copy())
    no_bias = np.zeros(n)
    candidates: list[FloatArray | None] = []  # a self-motion's bias, or None: the other way round
    for _ in range(CANDIDATES):
        direction = rng.normal(size=n)
        candidates.append(plan.scales * (plan.bias_speed / np.linalg.norm(direction)) * direction)
    if not np.isnan(law_state[0]):
        candidates.append(None)
    # at least a step's length of progress, or half of what is left near the end
    best, best_progress = -1, min(plan.min_progress, 0.5 * float(fstate[BEST_REMAINING]))
    for k, bias in enumerate(candidates):
        q_t, law_t = saved[0].copy(), saved[1].copy()
        state_t, fstate_t = saved[2].copy(), saved[3].copy()
        motion_end = _start(arguments, plan, bias, q_t, law_t, state_t, fstate_t, records, last)
        if state_t[STATUS] != RUNNING:  # the self-motion ended the plan (a collision)
            continue
        before = float(fstate_t[BEST_REMAINING])
        end = min(motion_end + plan.window, last)
        run_steps(*arguments, q_t, law_t, state_t, fstate_t, records, end, no_bias, False)
        status = int(state_t[STATUS])
        if status == REACHED:
            best = k
            break
        if status != RUNNING:
            continue
        progress = before - float(fstate_t[BEST_REMAINING])
        if progress >= best_progress:
            best, best_progress = k, progress
    q[:], law_state[:], state[:], fstate[:] = saved
    if best < 0:
        return False
    _start(arguments, plan, candidates[best], q, law_state, state, fstate, records, last)
    state[LAST_PROGRESS] = state[STEP]
    return True


def _start(
    arguments: LoopArguments,
    plan: RecoveryPlan,
    bias: FloatArray | None,
    q: FloatArray,
    law_state: FloatArray,
    state: np.ndarray,
    fstate: np.ndarray,
    records: tuple[Any, ...],
    last: int,
) -> int:
    """Begin a candidate on the loop's state (in place): its self-motion along ``bias`` (the
    tip held), or for None the way round the zones reversed. Returns the step it ends at."""
    if bias is None:
        law_state[:GOING_ROUND] *= -1.0
        return int(state[STEP])
    motion_end = min(int(state[STEP]) + plan.motion_steps, last)
    run_steps(*arguments, q, law_state, state, fstate, records, motion_end, bias, True)
    return motion_end
