"""Started again from the first step: the paper's Remark 1, with another null-space criterion.

Remark 1: "if the manipulator fails to reach the target position, then the pseudo-inverse
solution of the arm at this time is determined, and the process is started again from the first
step". `sidestep.planning.recovery` searches the self-motion where a plan stalls; this module
does the rest of the remark. Where a plan of a recovering method (``gp-wadv``) still ends short
of its goal (stalled, at the step limit, or in a collision with a moving sphere), it is planned
again from q0 with another redundancy resolution, each one a classical criterion of the gradient
projection, in the order of `RESTARTS`:

1. ``tip-on-path``: the tip does not leave the path inside a safety zone (METHOD.md section 5.2
   off), so the null space alone avoids, as in Maciejewski & Klein;
2. ``manipulability``: the gradient of log manipulability through the null space
   (`sidestep.control.criteria`), away from postures where the tip loses a direction;
3. ``joint-centring``: each limited joint drawn toward the middle of its range (Liegeois).

The first restart that reaches is the plan, with `Trajectory.restart` naming its criterion and
its wall time the sum of every attempt's. Where none reaches, the first attempt is the result,
its reason saying that the restarts failed too. A criterion that changes nothing for the arm (tip
deviation already off; centring on an arm without limits) is skipped. Why these and what they buy
is measured in docs/method-notes.md ("Restarts").
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from sidestep.control.law import LawParams
from sidestep.planning.trajectory import Trajectory

#: Gain of the manipulability criterion, rad^2/s in the law's metric (0.1 and 0.3 measured).
MANIPULABILITY_GAIN = 0.3
#: Gain of the joint-centring criterion, 1/s (0.2 and 0.5 measured).
CENTERING_GAIN = 0.5


def _tip_on_path(law: LawParams) -> LawParams | None:
    return law._replace(ee_deviation=False) if law.ee_deviation else None


def _manipulability(law: LawParams) -> LawParams | None:
    return law._replace(manipulability_gain=MANIPULABILITY_GAIN)


def _centering(law: LawParams, limited: bool) -> LawParams | None:
    return law._replace(centering_gain=CENTERING_GAIN) if limited else None


#: The restarts' names, in the order they are tried.
RESTARTS = ("tip-on-path", "manipulability", "joint-centring")


def restart_laws(
    law: LawParams, lower: np.ndarray, upper: np.ndarray
) -> list[tuple[str, LawParams]]:
    """The restarts that change ``law`` for an arm with these joint limits (shape (n,) each,
    -inf / inf where none), as (name, law) in the order of `RESTARTS`."""
    limited = bool(np.any(np.isfinite(lower) & np.isfinite(upper)))
    laws = (_tip_on_path(law), _manipulability(law), _centering(law, limited))
    return [(name, new) for name, new in zip(RESTARTS, laws, strict=True) if new is not None]


def plan_restarts(
    first: Trajectory,
    laws: list[tuple[str, LawParams]],
    plan_with: Callable[[LawParams], Trajectory],
) -> Trajectory:
    """The first of ``laws``' plans (``plan_with(law)``, each from the first step) that reaches,
    as that `Trajectory` with ``restart`` set; else ``first``, its reason extended. Every
    attempt's wall time is counted."""
    if first.reached or not laws:
        return first
    wall_time = first.wall_time_s
    for name, law in laws:
        again = plan_with(law)
        wall_time += again.wall_time_s
        if again.reached:
            return dataclasses.replace(
                again,
                reason=f"{again.reason}, restarted from the first step with {name} "
                f"(Remark 1; the first attempt: {first.reason})",
                restart=name,
                wall_time_s=wall_time,
            )
    tried = ", ".join(name for name, _ in laws)
    return dataclasses.replace(
        first,
        reason=f"{first.reason}; restarts from the first step ({tried}) did not reach either",
        wall_time_s=wall_time,
    )
