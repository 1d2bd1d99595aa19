"""The control-cycle model (`model`): each of its outputs against the independent reference
(T and J from the frame products, A by CRBA, G and h = RNEA(q, qd, 0) - G by Newton-Euler),
and A qdd + h + G against the generated inverse_dynamics."""

from __future__ import annotations

import numpy as np

from verify import reference as ref
from verify import reference_dynamics as rd
from verify.backends import Backend, Signature
from verify.checks import TOL_DOUBLE, TOL_FLOAT, Row, relative_error, worst_row
from verify.robot_data import NumericRobot


def against_reference(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    states: dict[str, np.ndarray],
) -> list[Row]:
    """Rows for `model` when it was generated (with inverse_dynamics for the identity)."""
    if "model" not in manifest:
        return []
    tol = TOL_FLOAT if backend.precision == "float" else TOL_DOUBLE
    q, qd, qdd = states["q"], states["qd"], states["qdd"]
    out = backend.call("model", manifest["model"], {"q": q, "qd": qd}).outputs
    G_ref = rd.gravity_torque(robot, q)
    expected = {
        "T": ref.fk(robot, q),
        "J": ref.jacobian0(robot, q),
        "A": rd.mass_matrix(robot, q),
        "h": rd.rnea(robot, q, qd, np.zeros_like(qd)) - G_ref,
        "G": G_ref,
    }
    rows = [
        worst_row("model", backend, f"{name} vs reference", relative_error(out[name], value), tol)
        for name, value in expected.items()
    ]
    if "inverse_dynamics" in manifest:
        tau = backend.call(
            "inverse_dynamics", manifest["inverse_dynamics"], {"q": q, "qd": qd, "qdd": qdd}
        ).outputs["tau"]
        cycle = np.einsum("nij,nj->ni", out["A"], qdd) + out["h"] + out["G"]
        rows.append(
            worst_row("model", backend, "A qdd + h + G = tau", relative_error(cycle, tau), tol)
        )
    return rows
