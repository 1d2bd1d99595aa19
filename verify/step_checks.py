"""Checks of step and step_derivatives: the step against the same integrator (the manifest's
`integrator`) run on the independent reference's forward dynamics, A^-1 (tau - RNEA(q, qd, 0))
by numpy's solver, and Fx, Fu against central differences of that reference step."""

from __future__ import annotations

import numpy as np

from verify import reference_dynamics as rd
from verify.backends import Backend, Signature
from verify.checks import TOL_DOUBLE, TOL_FLOAT, Row, relative_error, worst_row
from verify.derivative_checks import (
    FD_CONDITION_ALLOWANCE,
    TOL_FD,
    TOL_FLOAT_DERIVATIVE,
    central,
    reference_qdd,
    status_row,
)
from verify.dynamics_checks import CONDITION_ALLOWANCE
from verify.robot_data import NumericRobot

FUNCTIONS = ("step", "step_derivatives")
# a control period: long enough that Euler and RK4 differ by far more than the tolerance
DT = 5e-3


def reference_step(
    robot: NumericRobot, integrator: str, q: np.ndarray, qd: np.ndarray, tau: np.ndarray, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """(q+, qd+) by semi-implicit Euler or classical RK4 with tau held over the step."""
    if integrator == "euler":
        qd_next = qd + dt * reference_qdd(robot, q, qd, tau)
        return q + dt * qd_next, qd_next
    if integrator != "rk4":
        raise ValueError(f"manifest: integrator {integrator!r}, expected 'euler' or 'rk4'")

    def f(p: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return v, reference_qdd(robot, p, v, tau)

    k1 = f(q, qd)
    k2 = f(q + dt / 2 * k1[0], qd + dt / 2 * k1[1])
    k3 = f(q + dt / 2 * k2[0], qd + dt / 2 * k2[1])
    k4 = f(q + dt * k3[0], qd + dt * k3[1])
    return tuple(
        x + dt / 6 * (a + 2 * b + 2 * c + d)
        for x, a, b, c, d in zip((q, qd), k1, k2, k3, k4, strict=True)
    )


def check_steps(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    states: dict[str, np.ndarray],
) -> list[Row]:
    """Both functions where present, at tau = RNEA(q, qd, qdd) of the states."""
    present = [f for f in FUNCTIONS if f in manifest]
    if not present:
        return []
    double = backend.precision == "double"
    tol = (TOL_DOUBLE if double else TOL_FLOAT) * CONDITION_ALLOWANCE
    tol_fd = (TOL_FD if double else TOL_FLOAT_DERIVATIVE) * FD_CONDITION_ALLOWANCE
    q, qd = states["q"], states["qd"]
    tau = rd.rnea(robot, q, qd, states["qdd"])
    dt = np.full((len(q), 1), DT)
    n = robot.n
    rows: list[Row] = []
    for function in present:
        integrator = str(manifest[function].get("integrator", "euler"))
        result = backend.call(
            function, manifest[function], {"q": q, "qd": qd, "tau": tau, "dt": dt}
        )
        out = result.outputs
        expected = np.hstack(reference_step(robot, integrator, q, qd, tau, DT))
        rows.append(
            worst_row(
                function,
                backend,
                f"(q+, qd+) vs {integrator} on the reference FD",
                relative_error(np.hstack([out["q_next"], out["qd_next"]]), expected),
                tol,
            )
        )
        rows.append(status_row(function, backend, result.status))
        if function != "step_derivatives":
            continue

        def stepped(x: np.ndarray, u: np.ndarray, method: str = integrator) -> np.ndarray:
            return np.hstack(reference_step(robot, method, x[:, :n], x[:, n:], u, DT))

        x = np.hstack([q, qd])
        for key, label, f, at in (
            ("Fx", "x", lambda x_: stepped(x_, tau), x),
            ("Fu", "tau", lambda u_, x_=x: stepped(x_, u_), tau),
        ):
            rows.append(
                worst_row(
                    function,
                    backend,
                    f"{key} vs central FD of the reference step in {label}",
                    relative_error(out[key], central(f, at)),
                    tol_fd,
                )
            )
    return rows
