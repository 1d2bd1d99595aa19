"""Inverse differential kinematics checks: jacobian_inverse against numpy's inverse of the
reference Jacobian and J J^-1 = I, the status at exact shoulder, elbow and wrist
singularities, manipulability and the singularity factors against det J."""

from __future__ import annotations

import numpy as np

from verify import reference as ref
from verify.backends import Backend, Result, Signature
from verify.checks import TOL_DOUBLE, TOL_FLOAT, Row, relative_error, worst_row
from verify.robot_data import NumericRobot

# J^-1 is compared where every factor of det J exceeds WELL_CONDITIONED; there cond(J) stays
# below ~1e3, which the rounding of the inverse multiplies (CONDITION_ALLOWANCE).
WELL_CONDITIONED = 1e-2
CONDITION_ALLOWANCE = 1e3
STATUS = {"shoulder": -5, "elbow": -6, "wrist": -7, "det J": -1}
# Near a singularity (every joint moved by NEAR_STEP) the inverse must still be returned and
# exact to the rounding amplified by cond(J) ~ 1/NEAR_STEP. The step is 10x the point where
# the status turns singular (|factor| < 1e-6 in double, 1e-3 in float: SINGULAR_TOL squared).
NEAR_STEP = {"double": 1e-3, "float": 1e-2}
NEAR_TOL = {"double": 1e-8, "float": 1e-2}


def against_reference(
    robot: NumericRobot, backend: Backend, manifest: dict[str, Signature], q: np.ndarray
) -> list[Row]:
    if "jacobian_inverse" not in manifest:
        return []
    tol = TOL_FLOAT if backend.precision == "float" else TOL_DOUBLE
    J = ref.jacobian0(robot, q)
    detJ = np.linalg.det(J)
    result = backend.call("jacobian_inverse", manifest["jacobian_inverse"], {"q": q})
    closed_form = "singularity_factors" in manifest
    if closed_form:
        factors = backend.call(
            "singularity_factors", manifest["singularity_factors"], {"q": q}
        ).outputs["f"]
        regular = np.abs(factors).min(axis=1) > WELL_CONDITIONED
    else:
        regular = np.linalg.cond(J) < CONDITION_ALLOWANCE
    Jinv = result.outputs["Jinv"]
    J_safe = np.where(regular[:, None, None], J, np.eye(6))  # inv only where J is regular
    inverse_error = np.where(regular, relative_error(Jinv, np.linalg.inv(J_safe)), 0.0)
    identity_error = np.where(
        regular, relative_error(J @ Jinv, np.broadcast_to(np.eye(6), J.shape)), 0.0
    )
    rows = [
        worst_row(
            "jacobian_inverse",
            backend,
            "Jinv vs inv(J0 reference)",
            inverse_error,
            tol * CONDITION_ALLOWANCE,
        ),
        worst_row(
            "jacobian_inverse", backend, "J0 Jinv = I", identity_error, tol * CONDITION_ALLOWANCE
        ),
        worst_row(
            "jacobian_inverse",
            backend,
            "status 0 where regular",
            ((status_of(result) != 0) & regular).astype(float),
            0.0,
        ),
    ]
    if "manipulability" in manifest:  # generated with it (not with --only jacobian_inverse)
        w = backend.call("manipulability", manifest["manipulability"], {"q": q}).outputs["w"]
        # compare w^2 with det(J J^T): the square root would amplify the reference's rounding
        # near singular configurations (det ~ 1e-18 gives sqrt ~ 1e-9 of noise)
        w2_ref = np.linalg.det(J @ np.swapaxes(J, 1, 2))
        error = relative_error((w[:, 0] ** 2)[:, None], w2_ref[:, None])
        rows.append(worst_row("manipulability", backend, "w^2 vs det(J J^T)", error, tol))
    if closed_form:
        prod = factors.prod(axis=1)
        if robot.joints is None:
            scale = -np.sin(robot.alpha[0]) * robot.a[1]
        else:  # a URDF has no DH alpha1, a2: the constant factor is fitted
            scale = float(np.median(detJ[regular] / prod[regular]))
        product = scale * prod
        rows.append(
            worst_row(
                "singularity_factors",
                backend,
                "-sin(alpha1) a2 f0 f1 f2 = det J",
                relative_error(product[:, None], detJ[:, None]),
                tol,
            )
        )
    return rows


def status_of(result: Result) -> np.ndarray:
    """The status of jacobian_inverse: the C return value of the closed form's guards, or the
    returned `status` of the pivoted elimination."""
    if "status" in result.outputs:
        return np.rint(result.outputs["status"]).astype(int)
    return result.status


def singular_configurations(
    robot: NumericRobot, count: int, closed_form: bool, seed: int = 3
) -> dict[str, np.ndarray]:
    """The singular configurations to check: by kind for the closed form, else roots of
    det J along each joint in turn from random configurations."""
    if closed_form:
        return _factor_singularities(robot, count, seed)
    rng = np.random.default_rng(seed)
    base = robot.lower + (robot.upper - robot.lower) * rng.random((count, robot.n))
    roots = np.array([_root_along(robot, q, k % robot.n, False) for k, q in enumerate(base)])
    roots = roots[~np.isnan(roots).any(axis=1)]
    # keep simple roots: a float step away, det J must be as regular as a single vanishing
    # factor allows (cond ~ 1/step), not near a second singularity as well
    step = max(NEAR_STEP.values())
    near = roots + step * np.where(robot.prismatic, 0.0, 1.0)
    return {"det J": roots[np.linalg.cond(ref.jacobian0(robot, near)) < 10 / step]}


def _factor_singularities(robot: NumericRobot, count: int, seed: int) -> dict[str, np.ndarray]:
    """Exact singular configurations found from the reference alone: the wrist with q5 = 0;
    the elbow and the shoulder as sign changes of det J along q3 and then q2 (det J factors
    into a q3-only elbow term and a shoulder term), refined by bisection."""
    rng = np.random.default_rng(seed)
    base = robot.lower + (robot.upper - robot.lower) * rng.random((count, robot.n))
    wrist = base.copy()
    wrist[:, 4] = np.clip(0.0, robot.lower[4], robot.upper[4])
    elbow = np.array([_root_along(robot, q, 2) for q in base])
    # a root along q3 is an elbow root only if it stays one when q2 changes (the shoulder
    # term depends on q2 as well)
    moved = elbow.copy()
    moved[:, 1] = np.clip(moved[:, 1] + 0.7, robot.lower[1], robot.upper[1])
    scale = np.abs(_det(robot, base)).max()
    elbow[np.abs(_det(robot, np.nan_to_num(moved))) > 1e-9 * scale] = np.nan
    shoulder = np.array([_root_along(robot, q, 1) for q in base])
    return {
        "wrist": wrist,
        "elbow": elbow[~np.isnan(elbow).any(axis=1)],
        "shoulder": shoulder[~np.isnan(shoulder).any(axis=1)],
    }


def _det(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    return np.linalg.det(ref.jacobian0(robot, q))


def _root_along(
    robot: NumericRobot, q: np.ndarray, joint: int, wrist_regular: bool = True
) -> np.ndarray:
    """A configuration where det J changes sign along `joint` (others as in q), or NaN."""
    grid = np.linspace(robot.lower[joint], robot.upper[joint], 721)
    qs = np.tile(q, (len(grid), 1))
    qs[:, joint] = grid
    if wrist_regular:
        qs[:, 4] = 1.0  # keep the spherical wrist regular (q5 = 1 rad)
    d = _det(robot, qs)
    changes = np.nonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0)[0]
    if len(changes) == 0:
        return np.full(robot.n, np.nan)
    lo, hi = qs[changes[0]].copy(), qs[changes[0] + 1].copy()
    for _ in range(80):
        mid = (lo + hi) / 2
        if np.sign(_det(robot, mid[None])[0]) == np.sign(_det(robot, lo[None])[0]):
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


def singular_status(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    singular: dict[str, np.ndarray],
) -> list[Row]:
    """At each exact singularity jacobian_inverse returns that factor's status, zero output,
    and no NaN; manipulability is (near) zero."""
    if "jacobian_inverse" not in manifest:
        return []
    rows = []
    for kind, q in singular.items():
        if len(q) == 0:
            rows.append(
                Row(
                    "jacobian_inverse",
                    backend.name,
                    f"{kind} singularities found",
                    1.0,
                    0.0,
                    "none found",
                )
            )
            continue
        result = backend.call("jacobian_inverse", manifest["jacobian_inverse"], {"q": q})
        wrong = (status_of(result) != STATUS[kind]) | (
            np.abs(result.outputs["Jinv"]).reshape(len(q), -1).max(axis=1) != 0
        )
        rows.append(
            Row(
                "jacobian_inverse",
                backend.name,
                f"{kind}: status {STATUS[kind]}, zero Jinv",
                float(wrong.sum()),
                0.0,
                f"{len(q)} singular configurations",
            )
        )
        step = NEAR_STEP[backend.precision]
        near = q + step * np.where(robot.prismatic, 0.0, 1.0)
        close = backend.call("jacobian_inverse", manifest["jacobian_inverse"], {"q": near})
        J = ref.jacobian0(robot, near)
        error = relative_error(J @ close.outputs["Jinv"], np.broadcast_to(np.eye(6), J.shape))
        error = np.where(status_of(close) == 0, error, np.inf)
        rows.append(
            Row(
                "jacobian_inverse",
                backend.name,
                f"near {kind}: status 0, J Jinv = I",
                float(error.max()),
                NEAR_TOL[backend.precision],
                f"{step:g} rad from {len(q)} singularities",
            )
        )
        if "manipulability" not in manifest:
            continue
        w = backend.call("manipulability", manifest["manipulability"], {"q": q}).outputs["w"][:, 0]
        tol = 1e-5 if backend.precision == "float" else 1e-12
        rows.append(
            Row(
                "manipulability",
                backend.name,
                f"w = 0 at {kind} singularity",
                float(np.abs(w).max()),
                tol,
                f"{len(q)} singular configurations",
            )
        )
    return rows
