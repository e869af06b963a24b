"""Re-evaluate gp-wadv's phases at one recorded step of a plan, to see why it stalls or is hit.

Usage: python tools/probe_law.py SCENARIO RUN_DIR STEP

RUN_DIR is what ``sidestep run SCENARIO -o OUT`` wrote for it (OUT/<name>, with trajectory.npz).
At row STEP it prints: the pairs near contact (clearance, damper floor, gradient norm), the law's
velocity before the safety filter, the filter's answer and its tightest rows (G u - floor < 0: a
row given way), the one-period check's trials (least slack, static sphere slack, whether a static
sphere falls short) and the velocity it keeps, and the same QP solved by daqp (qpsolvers, from the
``test`` extra) to show whether the filter's answer is the QP's minimum. The law's state is
rebuilt from the row (the last velocity; no circulation about zones), so a step where the tip
goes round a zone is only approximate, and it passes no bias and no self-collision rows (as
the comparison suites plan, self-collision off). It calls the law's private phases in
`joint_velocity`'s order, and the filter's QP is rebuilt as `_filter` builds it: both have to
follow those functions when they change.
"""

from __future__ import annotations

import sys

import numpy as np
import qpsolvers

from sidestep.control import law as L  # noqa: N812 (the law's phases, read as in law.py)
from sidestep.control.methods import get_method
from sidestep.robots.kinematics import joint_poses
from sidestep.scenario import load_scenario


def main(scenario: str, run_dir: str, k: int) -> None:
    problem = load_scenario(scenario).problem
    d = np.load(f"{run_dir}/trajectory.npz")
    chain, path = problem.chain.arrays(), problem.path
    params = get_method("gp-wadv").configure(problem.chain, problem.params, path.dt)
    q, t = d["q"][k].copy(), float(d["t"][k])
    spheres = problem.obstacles.at(t)
    state = L.initial_law_state(len(q))
    state[L.PREVIOUS_VELOCITY :] = d["qd"][k - 1] if k else 0.0
    target = int(d["target"][k])
    xd = path.command(d["tip"][k], target)
    waypoint = path.points[target] if target < len(path.points) else np.full(3, np.nan)
    np.set_printoptions(precision=4, suppress=True, linewidth=160)
    n, scales = len(q), params.joint_scales
    rotations, origins, axes = joint_poses(chain, q)
    starts, ends = L.body_segments(chain, rotations, origins)
    J = L.scaled_tip_jacobian(chain, origins, axes, scales)
    J_pinv, P = L.pinv_and_projector(J, params.sigma0, params.eps_j)
    pairs = L._pairs_in_zone(chain, starts, ends, spheres, params)
    G, floors, targets = L._pair_rows(chain, origins, axes, starts, ends, spheres, params, pairs)
    print(f"t {t}  tip command {xd}  recorded qd {d['qd'][k]}")
    for i in range(pairs.n_acting):
        b, j = pairs.body[i], pairs.sphere[i]
        clearance = pairs.distances[b, j] - spheres.radii[j] - chain.body_radii[b]
        if clearance < 0.03:
            speed = np.linalg.norm(spheres.velocities[j])
            print(
                f"  capsule {b} (link {chain.body_links[b]}) sphere {j} (at {speed:.3f}/s): "
                f"clearance {clearance:.4f} floor {floors[i]:.4f} |J_d| {np.linalg.norm(G[i]):.3f}"
            )
    u_path = L._matvec(J_pinv, xd)
    weights, total = L._blend(chain, spheres, params, pairs, G, u_path)
    xd_cmd = (1 - total) * xd
    L._deviate_tip(
        chain, origins[n], J, xd_cmd, pairs.zone_centers, spheres, params, state, waypoint
    )
    primary = L._matvec(J_pinv, xd_cmd)
    if params.sigma0 > 0:
        L.add_unfolding(chain, q, J, P, xd_cmd, scales, primary)
    u = primary.copy()
    L._add_deviations(
        P, params, G, targets, weights, primary if params.compensate_actual else u_path, u
    )
    limited, limit_rows, limit_floors = L._add_secondary(chain, q, J, P, params, np.zeros(n), u)
    print(f"Lambda {total:.3f}  u before the filter (scaled) {u}")
    low, high, by_accel = L.joint_box(chain, q, params, state[L.PREVIOUS_VELOCITY :])
    no_self = L.no_self_dampers(n)
    filtered = L._filter(
        chain, u.copy(), J, params, scales, G, floors, no_self, limited, limit_rows,
        limit_floors, low, high, by_accel,
    )[0]  # fmt: skip
    print(f"filtered (scaled) {filtered}  tip velocity {L._matvec(J, filtered)}")
    residual = G @ filtered - floors
    for i in np.argsort(residual)[:8]:
        print(
            f"  row {i}: capsule {pairs.body[i]} sphere {pairs.sphere[i]} G u - h {residual[i]:.4f}"
        )
    step = filtered * scales
    bands = L._damper_bands(chain, spheres, params, pairs.distances)
    share = 1.0
    for trial in range(6):
        share = 0.0 if trial == 5 else share
        trial_step = np.clip(share * step, low, high)
        slack = L._trial_slack(
            chain, q, trial_step, spheres, params, starts, ends, pairs.distances, bands
        )
        print(f"  one-period trial, share {share}: (slack, static slack, short) {slack}")
        share *= 0.5
    kept = L._damped_step(
        chain, q, step.copy(), spheres, params, starts, ends, pairs.distances, low, high
    )
    print(f"kept by the one-period check {kept}")
    _against_daqp(
        params, scales, J, u, G, floors, limited, limit_rows, limit_floors, low, high, filtered
    )


def _against_daqp(
    params, scales, J, u, G, floors, limited, limit_rows, limit_floors, low, high, filtered
):  # type: ignore[no-untyped-def]
    """The filter's QP (`sidestep.control.filter`) with its slacks as variables, solved by daqp."""
    n, p, c = len(u), G.shape[0], limit_rows.shape[0]
    rows = np.vstack([G, limit_rows]) if c else G
    floors_all = np.concatenate([floors, limit_floors])
    delta = np.full(p + c, (L.FILTER_SOFTNESS * params.eps_a) ** 2)
    for k in range(c):
        delta[p + k] = (L.FILTER_SOFTNESS * L.LIMIT_DAMPING * scales[limited[k]]) ** 2
    H = np.eye(n) + params.tip_weight * J.T @ J
    r = p + c
    Q = np.zeros((n + r, n + r))
    Q[:n, :n], Q[n:, n:] = H, np.diag(1 / delta)
    x = qpsolvers.solve_qp(
        Q,
        np.concatenate([-H @ u, np.zeros(r)]),
        np.hstack([-rows, -np.eye(r)]),
        -floors_all,
        lb=np.concatenate([low / scales, np.zeros(r)]),
        ub=np.concatenate([high / scales, np.full(r, np.inf)]),
        solver="daqp",
    )
    print(f"daqp {x[:n]}  |daqp - filtered| {np.abs(x[:n] - filtered).max():.2e}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]))
