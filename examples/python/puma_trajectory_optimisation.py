"""Minimum-torque motion of the PUMA 560 by multiple shooting with CasADi and IPOPT, on the
generated discrete model `step` (semi-implicit Euler): from rest at Q_START to rest at
Q_GOAL in T seconds, within the torque and joint limits. Solved twice from the same start:
once with CasADi's automatic differentiation of `step`, once with the generated exact
Jacobians of `step_derivatives` supplied as the step Function's Jacobian (CasADi's
`custom_jacobian`); the two optimal costs must agree.

Run from the repository root: .venv/bin/python -m examples.python.puma_trajectory_optimisation
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from generated.python import puma560_casadi as puma
from generated.python import puma560_numpy as puma_np

NQ = puma.NQ
N = 40  # shooting intervals
T = 2.0  # s
DT = T / N
Q_START = np.array([0.0, -0.6, 0.4, 0.0, 0.5, 0.0])
Q_GOAL = np.array([0.8, -0.2, -0.4, 0.6, 0.9, -0.5])
# the robot file's joint limits and actuator torque limits (N m)
LOWER, UPPER, TORQUE_LIMIT = puma_np.LOWER, puma_np.UPPER, puma_np.TORQUE_LIMIT
IPOPT = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "print_time": False,
    "ipopt.tol": 1e-12,
    "ipopt.max_iter": 500,
}


def step_by_ad() -> ca.Function:
    """x+ = F(x, u) from the generated `step`; CasADi differentiates its expression graph."""
    x, u = ca.SX.sym("x", 2 * NQ), ca.SX.sym("u", NQ)
    q_next, qd_next, _ = puma.step(x[:NQ], x[NQ:], u, DT)
    return ca.Function("F", [x, u], [ca.vertcat(q_next, qd_next)], ["x", "u"], ["x_next"])


def step_with_generated_jacobian() -> ca.Function:
    """The same F whose Jacobian is the generated step_derivatives' (Fx, Fu)."""
    x, u = ca.SX.sym("x", 2 * NQ), ca.SX.sym("u", NQ)
    q_next, qd_next, _ = puma.step(x[:NQ], x[NQ:], u, DT)
    _, _, Fx, Fu, _ = puma.step_derivatives(x[:NQ], x[NQ:], u, DT)
    out = ca.SX.sym("out_x_next", 2 * NQ)
    jacobian = ca.Function(
        "jac_F",
        [x, u, out],
        [Fx, Fu],
        ["x", "u", "out_x_next"],
        ["jac_x_next_x", "jac_x_next_u"],
    )
    options = {"custom_jacobian": jacobian, "jac_penalty": 0}
    return ca.Function("F", [x, u], [ca.vertcat(q_next, qd_next)], ["x", "u"], ["x_next"], options)


@dataclass(frozen=True)
class Solution:
    """IPOPT's result on one discrete model."""

    cost: float
    iterations: int
    seconds: float
    status: str
    q: np.ndarray  # (N + 1, NQ)
    tau: np.ndarray  # (N, NQ)


def solve(F: ca.Function) -> Solution:
    """min sum_k DT |tau_k / limit|^2 s.t. x_{k+1} = F(x_k, tau_k), rest at both ends."""
    X = ca.MX.sym("X", 2 * NQ, N + 1)
    U = ca.MX.sym("U", NQ, N)
    defects = ca.horzcat(*(F(X[:, k], U[:, k]) - X[:, k + 1] for k in range(N)))
    cost = DT * ca.sumsqr(U / np.tile(TORQUE_LIMIT[:, None], (1, N)))
    start = np.concatenate([Q_START, np.zeros(NQ)])
    goal = np.concatenate([Q_GOAL, np.zeros(NQ)])
    lower_x = np.tile(np.concatenate([LOWER, np.full(NQ, -np.inf)])[:, None], (1, N + 1))
    upper_x = np.tile(np.concatenate([UPPER, np.full(NQ, np.inf)])[:, None], (1, N + 1))
    lower_x[:, 0] = upper_x[:, 0] = start
    lower_x[:, N] = upper_x[:, N] = goal
    limit = np.tile(TORQUE_LIMIT[:, None], (1, N))
    w = ca.veccat(X, U)
    # the same initial guess for both: a straight line in q at rest torque 0
    guess_x = np.linspace(start, goal, N + 1).T
    guess = np.concatenate([guess_x.ravel(order="F"), np.zeros(NQ * N)])
    solver = ca.nlpsol("trajectory", "ipopt", {"x": w, "f": cost, "g": ca.vec(defects)}, IPOPT)
    began = time.perf_counter()
    result = solver(
        x0=guess,
        lbx=np.concatenate([lower_x.ravel(order="F"), -limit.ravel(order="F")]),
        ubx=np.concatenate([upper_x.ravel(order="F"), limit.ravel(order="F")]),
        lbg=0,
        ubg=0,
    )
    seconds = time.perf_counter() - began
    stats = solver.stats()
    values = np.array(result["x"]).ravel()
    states = values[: 2 * NQ * (N + 1)].reshape(N + 1, 2 * NQ)
    return Solution(
        float(result["f"]),
        int(stats["iter_count"]),
        seconds,
        str(stats["return_status"]),
        states[:, :NQ],
        values[2 * NQ * (N + 1) :].reshape(N, NQ),
    )


def main() -> None:
    runs = {
        "CasADi AD of step": solve(step_by_ad()),
        "generated step_derivatives": solve(step_with_generated_jacobian()),
    }
    for label, s in runs.items():
        print(
            f"{label}: {s.status}, {s.iterations} iterations, {s.seconds:.2f} s, "
            f"cost {s.cost:.12f}, max |tau|/limit {np.abs(s.tau / TORQUE_LIMIT).max():.4f}"
        )
    ad, generated = runs.values()
    print(f"cost difference {abs(ad.cost - generated.cost):.2e}")
    print(f"max torque difference {np.abs(ad.tau - generated.tau).max():.2e} N m")


if __name__ == "__main__":
    main()
