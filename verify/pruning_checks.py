"""The pruned inverse dynamics (`dhgen generate --prune`): its certified error bounds, as the
manifest states them, against the independent RNEA over many random states of the stated
workspace (q within the limits, |qd| <= V, |qdd| <= W)."""

from __future__ import annotations

import numpy as np

from verify import reference_dynamics as rd
from verify.backends import Backend, Signature
from verify.checks import TOL_DOUBLE, TOL_FLOAT, Row
from verify.robot_data import NumericRobot

FUNCTION = "inverse_dynamics_pruned"
SAMPLES = 20000
SEED = 11


def workspace_states(
    robot: NumericRobot, velocity: float, acceleration: float
) -> dict[str, np.ndarray]:
    """SAMPLES random states of the workspace; a quarter of them at its corners in qd and qdd
    (where the bounds of the velocity and acceleration terms are reached)."""
    rng = np.random.default_rng(SEED)
    q = robot.lower + (robot.upper - robot.lower) * rng.random((SAMPLES, robot.n))
    qd = rng.uniform(-velocity, velocity, (SAMPLES, robot.n))
    qdd = rng.uniform(-acceleration, acceleration, (SAMPLES, robot.n))
    corners = SAMPLES // 4
    qd[:corners] = velocity * np.sign(qd[:corners])
    qdd[:corners] = acceleration * np.sign(qdd[:corners])
    return {"q": q, "qd": qd, "qdd": qdd}


def certified_bounds(
    robot: NumericRobot, backend: Backend, manifest: dict[str, Signature]
) -> list[Row]:
    """|tau_pruned - RNEA| within the certified bound of each joint, on every sample; the
    allowance for rounding is the backend's tolerance times the torque's size."""
    if FUNCTION not in manifest:
        return []
    record = manifest[FUNCTION]["pruning"]
    states = workspace_states(robot, record["velocity"], record["acceleration"])
    tau = backend.call(FUNCTION, manifest[FUNCTION], states).outputs["tau"]
    exact = rd.rnea(robot, states["q"], states["qd"], states["qdd"])
    tol = TOL_FLOAT if backend.precision == "float" else TOL_DOUBLE
    bounds = np.array(record["certified_bounds"])
    allowance = tol * np.maximum(1.0, np.abs(exact).max(axis=1, keepdims=True))
    error = np.abs(tau - exact)
    excess = (error - bounds - allowance).max()
    worst = error.max(axis=0)
    joint = int(np.argmax(worst / np.maximum(bounds, 1e-300)))
    where = (
        f"{SAMPLES} states; joint {joint + 1}: worst {worst[joint]:.3g} of the bound "
        f"{bounds[joint]:.3g} ({record['fraction']:g} of the torque limit)"
    )
    return [
        Row(
            FUNCTION,
            backend.name,
            "|tau - RNEA| <= certified bound",
            float(max(excess, 0.0)),
            0.0,
            where,
        )
    ]
