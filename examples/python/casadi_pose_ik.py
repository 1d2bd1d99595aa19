"""Numerical inverse kinematics of the PUMA 560 with the generated CasADi functions: reach a
target tool pose within the joint limits, with exact derivatives handed to IPOPT.

Run from the repository root: .venv/bin/python -m examples.python.casadi_pose_ik
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from generated.python import puma560_casadi as puma

LOWER = np.radians([-160, -45, -225, -110, -100, -266])
UPPER = np.radians([160, 225, 45, 170, 100, 266])


def solve_pose(T_target: np.ndarray, q_start: np.ndarray) -> np.ndarray:
    """Joint angles whose fk is T_target: least squares on position and orientation."""
    q = ca.SX.sym("q", puma.NQ)
    T = puma.fk(q)
    position_error = T[:3, 3] - T_target[:3, 3]
    rotation_error = ca.vec(T[:3, :3] - T_target[:3, :3])
    cost = ca.sumsqr(position_error) + 0.1 * ca.sumsqr(rotation_error)
    solver = ca.nlpsol(
        "ik",
        "ipopt",
        {"x": q, "f": cost},
        {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False, "ipopt.tol": 1e-14},
    )
    result = solver(x0=q_start, lbx=LOWER, ubx=UPPER)
    return np.array(result["x"]).ravel()


def main() -> None:
    q_true = np.array([0.4, 0.6, -0.9, 0.3, 0.8, -0.5])
    T_target = np.array(puma.fk(q_true))
    q = solve_pose(T_target, q_start=q_true + 0.2)
    error = np.abs(np.array(puma.fk(q)) - T_target).max()
    print("q found:", np.round(q, 6))
    print(f"max |fk(q) - T_target| = {error:.2e}")


if __name__ == "__main__":
    main()
