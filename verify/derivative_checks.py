"""Checks of the derivatives (mass_matrix_inverse, inverse_dynamics_derivatives,
forward_dynamics_derivatives, jacobian0_dot, jacobian_dot_qd): against central finite
differences of the independent Newton-Euler and kinematic references, the identities
d qdd/d x = -A^-1 d tau/d x at qdd = FD(q, qd, tau) and A A^-1 = I, and J-dot qd against
J-dot times qd."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from verify import reference as ref
from verify import reference_dynamics as rd
from verify.backends import Backend, Signature
from verify.checks import TOL_DOUBLE, TOL_FLOAT, Row, relative_error, worst_row
from verify.dynamics_checks import CONDITION_ALLOWANCE, _Caller
from verify.robot_data import NumericRobot

FUNCTIONS = ("mass_matrix_inverse", "inverse_dynamics_derivatives", "forward_dynamics_derivatives")
RATES = ("jacobian0_dot", "jacobian_dot_qd")
# Central differences of the reference torques with step h: truncation h^2/6 |tau'''| and
# rounding eps |tau| / h, each ~1e-10 of torques of ~1e2 N m with h = 1e-5 (the PUMA's
# worst entry is 2e-9 off); 1e-7 of the largest entry, as dynamics_checks.TOL_FD.
FD_STEP = 1e-5
TOL_FD = 1e-7
# The forward dynamics' derivatives carry the torque derivatives' error through A^-1, which
# grows it by up to cond(A) relative to the largest entry; a hundredth of dynamics_checks'
# CONDITION_ALLOWANCE, as the differences' error is far above the rounding it allows for.
FD_CONDITION_ALLOWANCE = 10.0
# A derivative in float sums products whose terms exceed the result: about one digit more
# than a single output, as the regressor's sums (dynamics_checks.TOL_FLOAT_SUMMED).
TOL_FLOAT_DERIVATIVE = 1e-4


def central(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray) -> np.ndarray:
    """(N, m, n): d f/d x by central differences, one column per coordinate of x (N, n)."""
    columns = []
    for j in range(x.shape[1]):
        step = np.zeros(x.shape[1])
        step[j] = FD_STEP
        columns.append((f(x + step) - f(x - step)) / (2 * FD_STEP))
    return np.stack(columns, axis=2)


def reference_qdd(
    robot: NumericRobot, q: np.ndarray, qd: np.ndarray, tau: np.ndarray
) -> np.ndarray:
    """Forward dynamics of the reference: A^-1 (tau - RNEA(q, qd, 0)), by numpy's solve."""
    h = rd.rnea(robot, q, qd, np.zeros_like(q))
    return np.linalg.solve(rd.mass_matrix(robot, q), (tau - h)[..., None])[..., 0]


def _torque_derivatives(
    robot: NumericRobot, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """d tau/d q and d tau/d qd of the reference by central differences; Coulomb friction
    (whose derivative is 0 off qd = 0, where differences across the jump would not be) is
    left out of the differences and viscous friction added exactly."""

    def rigid(q_: np.ndarray, qd_: np.ndarray) -> np.ndarray:
        return rd.rnea(robot, q_, qd_, qdd, friction=False)

    dq = central(lambda x: rigid(x, qd), q)
    dqd = central(lambda x: rigid(q, x), qd) + np.diag(robot.viscous)[None]
    return dq, dqd


def check_derivatives(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    states: dict[str, np.ndarray],
) -> list[Row]:
    """Every derivative function present, on (q, qd, qdd) states, against the reference."""
    if not set(FUNCTIONS) & set(manifest):
        return []
    double = backend.precision == "double"
    tol = TOL_DOUBLE if double else TOL_FLOAT
    tol_fd = TOL_FD if double else TOL_FLOAT_DERIVATIVE
    q, qd, qdd = states["q"], states["qd"], states["qdd"]
    n = robot.n
    A_ref = rd.mass_matrix(robot, q)
    eye = np.broadcast_to(np.eye(n), A_ref.shape)
    rows: list[Row] = []

    call = _Caller(backend, manifest)
    if "mass_matrix_inverse" in manifest:
        out = call("mass_matrix_inverse", q=q)
        rows.append(
            worst_row(
                "mass_matrix_inverse",
                backend,
                "A_ref Ainv = I",
                relative_error(A_ref @ out["Ainv"], eye),
                tol * CONDITION_ALLOWANCE,
            )
        )
        rows.append(status_row("mass_matrix_inverse", backend, out["status"]))
    dq_ref, dqd_ref = _torque_derivatives(robot, q, qd, qdd)
    if "inverse_dynamics_derivatives" in manifest:
        out = call("inverse_dynamics_derivatives", q=q, qd=qd, qdd=qdd)
        for key, expected, label in (("dtau_dq", dq_ref, "q"), ("dtau_dqd", dqd_ref, "qd")):
            rows.append(
                worst_row(
                    "inverse_dynamics_derivatives",
                    backend,
                    f"d tau/d {label} vs central FD of RNEA",
                    relative_error(out[key], expected),
                    tol_fd,
                )
            )
    if "forward_dynamics_derivatives" in manifest:
        rows += _forward(robot, backend, manifest, states, A_ref, tol, tol_fd)
    return rows


def _forward(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    states: dict[str, np.ndarray],
    A_ref: np.ndarray,
    tol: float,
    tol_fd: float,
) -> list[Row]:
    """forward_dynamics_derivatives at tau = RNEA(q, qd, qdd): qdd back, A^-1, the identity
    with the reference torque derivatives, and central differences of the reference qdd."""
    function = "forward_dynamics_derivatives"
    q, qd, qdd = states["q"], states["qd"], states["qdd"]
    n = robot.n
    tau = rd.rnea(robot, q, qd, qdd)
    result = backend.call(function, manifest[function], {"q": q, "qd": qd, "tau": tau})
    out = result.outputs
    eye = np.broadcast_to(np.eye(n), A_ref.shape)
    rows = [
        worst_row(
            function,
            backend,
            "qdd(RNEA(q, qd, qdd)) = qdd",
            relative_error(out["qdd"], qdd),
            tol * CONDITION_ALLOWANCE,
        ),
        worst_row(
            function,
            backend,
            "A_ref Ainv = I",
            relative_error(A_ref @ out["Ainv"], eye),
            tol * CONDITION_ALLOWANCE,
        ),
        status_row(function, backend, result.status),
    ]
    # the identity at the reference's qdd, with the reference's A^-1 and torque derivatives
    A_inv = np.linalg.inv(A_ref)
    dq_ref, dqd_ref = _torque_derivatives(robot, q, qd, qdd)
    for key, expected, label in (("dqdd_dq", dq_ref, "q"), ("dqdd_dqd", dqd_ref, "qd")):
        rows.append(
            worst_row(
                function,
                backend,
                f"d qdd/d {label} = -A^-1 d tau/d {label} (FD of RNEA)",
                relative_error(out[key], -A_inv @ expected),
                tol_fd * FD_CONDITION_ALLOWANCE,
            )
        )
    # and directly: central differences of the reference's forward dynamics
    rigid_tau = tau - robot.coulomb * np.sign(qd)  # Coulomb's jump left out, as above

    def accelerations(q_: np.ndarray, qd_: np.ndarray) -> np.ndarray:
        return reference_qdd(robot, q_, qd_, rigid_tau + robot.coulomb * np.sign(qd_))

    for key, label, f, x in (
        ("dqdd_dq", "q", lambda x: accelerations(x, qd), q),
        ("dqdd_dqd", "qd", lambda x: accelerations(q, x), qd),
    ):
        rows.append(
            worst_row(
                function,
                backend,
                f"d qdd/d {label} vs central FD of the reference FD",
                relative_error(out[key], central(f, x)),
                tol_fd * FD_CONDITION_ALLOWANCE,
            )
        )
    return rows


def reference_jacobian_dot(robot: NumericRobot, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """J-dot of the reference: (J(q + h qd) - J(q - h qd)) / 2h."""
    ahead, behind = ref.jacobian0(robot, q + FD_STEP * qd), ref.jacobian0(robot, q - FD_STEP * qd)
    return (ahead - behind) / (2 * FD_STEP)


def status_row(function: str, backend: Backend, status: np.ndarray) -> Row:
    return Row(
        function,
        backend.name,
        "status 0 for the robot's A",
        float(np.count_nonzero(status)),
        0.0,
        f"{status.size} samples",
    )


def check_rates(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    states: dict[str, np.ndarray],
) -> list[Row]:
    """jacobian0_dot against the central difference of the reference Jacobian along qd,
    (J(q + h qd) - J(q - h qd)) / 2h, and jacobian_dot_qd against that times qd."""
    if not set(RATES) & set(manifest):
        return []
    double = backend.precision == "double"
    tol_fd = TOL_FD if double else TOL_FLOAT_DERIVATIVE
    q, qd = states["q"], states["qd"]
    Jd_ref = reference_jacobian_dot(robot, q, qd)
    bias_ref = np.einsum("nij,nj->ni", Jd_ref, qd)
    rows = []
    if "jacobian0_dot" in manifest:
        Jd = backend.call("jacobian0_dot", manifest["jacobian0_dot"], {"q": q, "qd": qd})
        rows.append(
            worst_row(
                "jacobian0_dot",
                backend,
                "J-dot vs central FD of J along qd",
                relative_error(Jd.outputs["Jd"], Jd_ref),
                tol_fd,
            )
        )
    if "jacobian_dot_qd" in manifest:
        a = backend.call("jacobian_dot_qd", manifest["jacobian_dot_qd"], {"q": q, "qd": qd})
        rows.append(
            worst_row(
                "jacobian_dot_qd",
                backend,
                "J-dot qd vs FD of J along qd, times qd",
                relative_error(a.outputs["a"], bias_ref),
                tol_fd,
            )
        )
    return rows
