"""Checks of task_space_inertia and task_space_dynamics against the independent reference:
Lambda against numpy's inverse of J A^-1 J^T; the operational-space equation
Lambda xdd + mu + p = F for the motion that tau = J^T F produces (Khatib 1987), with
xdd = J qdd + J-dot qd and J-dot by central differences of the reference Jacobian; and
E_SINGULAR with zero output where the reference Jacobian loses rank."""

from __future__ import annotations

import numpy as np

from verify import reference as ref
from verify import reference_dynamics as rd
from verify.backends import Backend, Signature
from verify.checks import TOL_DOUBLE, TOL_FLOAT, Row, relative_error, worst_row
from verify.derivative_checks import (
    FD_CONDITION_ALLOWANCE,
    TOL_FD,
    TOL_FLOAT_DERIVATIVE,
    reference_jacobian_dot,
)
from verify.robot_data import NumericRobot

FUNCTIONS = ("task_space_inertia", "task_space_dynamics")
E_SINGULAR = -1
# Lambda = M^-1 with M = J A^-1 J^T: rounding in M grows by up to cond(M) relative to the
# largest entry of Lambda. The checks divide each sample's error by cond(M) / ALLOWED_CONDITION
# when cond(M) exceeds it, so a sample near a singularity is held to what its conditioning
# permits and a well-conditioned one to the plain tolerance times ALLOWED_CONDITION.
ALLOWED_CONDITION = 1e3
# sigma_min(J) below this counts as an exact singularity (double rounding of J is ~1e-16)
SINGULAR_SIGMA = 1e-10
# the generated TASK_TOL: E_SINGULAR when a pivot D_j of M = J A^-1 J^T is below it times
# the trace of row j's block of M (linear rows 0-2, angular 3-5). Off a factor PIVOT_MARGIN
# from it either way the reference's pivots decide the status; between, both are right (the
# generated pivots carry the precision's rounding).
TASK_TOL = {"double": 1e-9, "float": 1e-4}
PIVOT_MARGIN = 10.0
FORCE_SEED = 11


def _conditioned(errors: np.ndarray, condition: np.ndarray) -> np.ndarray:
    """Per-sample errors scaled down by the conditioning beyond ALLOWED_CONDITION."""
    return errors / np.maximum(1.0, condition / ALLOWED_CONDITION)


def check_task_space(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    states: dict[str, np.ndarray],
    singular_q: np.ndarray,
) -> list[Row]:
    """Both functions where present, on (q, qd) states, and their status at the singular
    configurations `singular_q` (singular_configurations)."""
    present = [f for f in FUNCTIONS if f in manifest]
    if not present:
        return []
    double = backend.precision == "double"
    tol = (TOL_DOUBLE if double else TOL_FLOAT) * ALLOWED_CONDITION
    # J-dot by differences: their tolerance, through Lambda as through A^-1
    tol_fd = (TOL_FD if double else TOL_FLOAT_DERIVATIVE) * FD_CONDITION_ALLOWANCE
    q, qd = states["q"], states["qd"]
    J = ref.jacobian0(robot, q)
    A = rd.mass_matrix(robot, q)
    M = J @ np.linalg.solve(A, np.swapaxes(J, 1, 2))
    Lambda_ref = np.linalg.inv(M)
    condition = np.linalg.cond(M)
    # the LDL^T pivots of M are the squared diagonal of its Cholesky factor; the status
    # compares each with the trace of its row's block of M
    diagonal = np.diagonal(M, axis1=1, axis2=2)
    blocks = np.repeat(
        np.stack([diagonal[:, :3].sum(axis=1), diagonal[:, 3:].sum(axis=1)], axis=1), 3, axis=1
    )
    pivots = (np.diagonal(np.linalg.cholesky(M), axis1=1, axis2=2) ** 2 / blocks).min(axis=1)
    rows: list[Row] = []
    for function in present:
        inputs = {"q": q} if function == "task_space_inertia" else {"q": q, "qd": qd}
        result = backend.call(function, manifest[function], inputs)
        errors = relative_error(result.outputs["Lambda"], Lambda_ref)
        rows.append(
            worst_row(
                function,
                backend,
                "Lambda vs inv(J A^-1 J^T) where OK, over cond/1e3",
                _conditioned(errors, condition)[result.status == 0],
                tol,
            )
        )
        rows.append(_status_row(function, backend, result.status, pivots, backend.precision))
        rows.append(_singular_row(backend, manifest, function, singular_q))
    if "task_space_dynamics" in manifest:
        rows.append(_equation_row(robot, backend, manifest, q, qd, J, A, condition, tol_fd))
    return rows


def _equation_row(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    q: np.ndarray,
    qd: np.ndarray,
    J: np.ndarray,
    A: np.ndarray,
    condition: np.ndarray,
    tol: float,
) -> Row:
    """F = Lambda xdd + mu + p for random forces F, with qdd = A^-1 (J^T F - RNEA(q, qd, 0))
    from the reference and xdd = J qdd + J-dot qd (J-dot by central differences)."""
    function = "task_space_dynamics"
    result = backend.call(function, manifest[function], {"q": q, "qd": qd})
    out, status = result.outputs, result.status
    F = np.random.default_rng(FORCE_SEED).normal(scale=50.0, size=(len(q), 6))
    rest = rd.rnea(robot, q, qd, np.zeros_like(q))
    qdd = np.linalg.solve(A, (np.einsum("nji,nj->ni", J, F) - rest)[..., None])[..., 0]
    Jd = reference_jacobian_dot(robot, q, qd)
    xdd = np.einsum("nij,nj->ni", J, qdd) + np.einsum("nij,nj->ni", Jd, qd)
    Lambda = out["Lambda"].reshape(len(q), 6, 6)
    force = np.einsum("nij,nj->ni", Lambda, xdd) + out["mu"] + out["p"]
    return worst_row(
        function,
        backend,
        "Lambda xdd + mu + p = F (tau = J^T F) where OK, over cond/1e3",
        _conditioned(relative_error(force, F), condition)[status == 0],
        tol,
    )


def _status_row(
    function: str, backend: Backend, status: np.ndarray, pivots: np.ndarray, precision: str
) -> Row:
    """The status the reference's smallest pivot decides: OK well above TASK_TOL,
    E_SINGULAR well below it."""
    tol = TASK_TOL[precision]
    wrong = ((pivots > PIVOT_MARGIN * tol) & (status != 0)) | (
        (pivots < tol / PIVOT_MARGIN) & (status != E_SINGULAR)
    )
    regular = int(np.count_nonzero(pivots > PIVOT_MARGIN * tol))
    return Row(
        function,
        backend.name,
        "status by the reference's pivots vs TASK_TOL",
        float(np.count_nonzero(wrong)),
        0.0,
        f"{status.size} samples, {regular} regular",
    )


def singular_configurations(robot: NumericRobot, candidates: np.ndarray) -> np.ndarray:
    """The candidates where the reference J loses rank, or, where none does (a redundant arm
    whose zero pose is not stretched), rank-deficient configurations found from the
    reference alone; chosen once per robot, for every backend."""

    def singular(q: np.ndarray) -> np.ndarray:
        return q[np.linalg.svd(ref.jacobian0(robot, q), compute_uv=False)[:, -1] < SINGULAR_SIGMA]

    q = singular(candidates)
    return q if len(q) else singular(rank_deficient(robot))


def _singular_row(
    backend: Backend, manifest: dict[str, Signature], function: str, q: np.ndarray
) -> Row:
    """E_SINGULAR and zero Lambda at the singular configurations q."""
    if not len(q):
        return Row(function, backend.name, "E_SINGULAR at singularities", 1.0, 0.0, "none found")
    inputs = {"q": q} if function == "task_space_inertia" else {"q": q, "qd": np.zeros_like(q)}
    result = backend.call(function, manifest[function], inputs)
    flagged = (result.status == E_SINGULAR) & (
        result.outputs["Lambda"].reshape(len(q), -1) == 0
    ).all(axis=1)
    return Row(
        function,
        backend.name,
        "E_SINGULAR, zero Lambda at singularities",
        float((~flagged).sum()),
        0.0,
        f"{len(q)} singular configurations",
    )


def rank_deficient(robot: NumericRobot, starts: int = 4, seed: int = 17) -> np.ndarray:
    """Configurations where the reference J (6 x n, n >= 6) loses rank, by Newton's method on
    J(q)^T u = 0, |u| = 1 from random q within the limits and u the left singular vector of
    J's smallest singular value: n + 1 equations in n + 6 unknowns, minimum-norm steps
    (lstsq), d(J^T u)/dq by central differences of the reference J. The last iterate of each
    start: the caller keeps those where J has lost rank."""
    rng = np.random.default_rng(seed)
    n, step = robot.n, 1e-6
    found = []
    for _ in range(starts):
        q = robot.lower + (robot.upper - robot.lower) * rng.random(n)
        u = np.linalg.svd(ref.jacobian0(robot, q[None])[0])[0][:, -1]
        for _ in range(30):
            J = ref.jacobian0(robot, q[None])[0]
            residual = np.concatenate([J.T @ u, [u @ u - 1.0]])
            if np.abs(residual).max() < 1e-14:
                break
            shifted = q + step * np.eye(n)
            dJ = (ref.jacobian0(robot, shifted) - ref.jacobian0(robot, q - step * np.eye(n))) / (
                2 * step
            )
            jacobian = np.zeros((n + 1, n + 6))
            jacobian[:n, :n] = np.einsum("kij,i->jk", dJ, u)  # d(J^T u)_j / dq_k
            jacobian[:n, n:] = J.T
            jacobian[n, n:] = 2 * u
            delta = np.linalg.lstsq(jacobian, residual, rcond=None)[0]
            q, u = q - delta[:n], u - delta[n:]
        found.append(q)
    return np.array(found)
