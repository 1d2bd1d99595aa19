"""Typed access to the thesis simulation code of sim/ (controllers, RK4 step, references).

sim/ and the generated numpy modules it imports carry no type annotations (pyproject.toml
tells mypy not to follow into them); every piece the HMI uses is re-exported here with its
types. No other hmi module imports sim.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from sim import controllers as _controllers
from sim import integrator as _integrator
from sim import references as _references

Dynamics = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
"""(q, qd, tau) -> (qdd, status), as the generated forward_dynamics."""

STEP_TIME = float(_references.STEP_TIME)  # s, thesis reference 1
STEP_HEIGHT = float(_references.STEP_HEIGHT)  # rad, thesis reference 1
LIMIT_MARGIN = float(_references.LIMIT_MARGIN)  # rad kept from each limit by the step target
MAX_SWEEPS = int(_references.MAX_SWEEPS)  # batched branch-tracking sweeps
CARTESIAN_OFFSET = np.asarray(_references.CARTESIAN_OFFSET, dtype=float)  # m
STATUS_NAMES: dict[int, str] = {int(k): str(v) for k, v in _integrator.STATUS_NAMES.items()}


class Gains(Protocol):
    """sim.controllers.Gains: per-joint gains, integral clamp (rad s), torque limit or None."""

    @property
    def kp(self) -> np.ndarray: ...
    @property
    def kd(self) -> np.ndarray: ...
    @property
    def ki(self) -> np.ndarray: ...
    @property
    def integral_limit(self) -> np.ndarray: ...
    @property
    def tau_max(self) -> np.ndarray | None: ...


def pid_gains(a_diag: np.ndarray, tau_max: np.ndarray | None) -> Gains:
    """The thesis PID rule on the mass-matrix diagonal (sim.controllers.pid_gains)."""
    gains: Gains = _controllers.pid_gains(a_diag, tau_max=tau_max)
    return gains


def computed_torque_gains(n: int, tau_max: np.ndarray | None) -> Gains:
    """The PID rule on unit inertia, for computed torque (sim.controllers)."""
    gains: Gains = _controllers.computed_torque_gains(n=n, tau_max=tau_max)
    return gains


def pid_terms(
    gains: Gains,
    integral: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    q_des: np.ndarray,
    qd_des: np.ndarray,
    dt: float,
) -> tuple[np.ndarray, np.ndarray]:
    """u = Kp e + Kd de + Ki clamp(integral + e dt) and the new integral (sim.controllers)."""
    u, state = _controllers.pid_terms(
        gains, _controllers.ControllerState(integral), q, qd, q_des, qd_des, dt
    )
    return np.asarray(u), np.asarray(state.integral)


def saturate(x: np.ndarray, tau_max: np.ndarray | None) -> np.ndarray:
    """Each torque clamped to [-tau_max, tau_max] (identity for None)."""
    return np.asarray(_controllers.saturate(x, tau_max))


def matvec(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """A v in sim's fixed summation order."""
    return np.asarray(_controllers.matvec(a, v))


def rk4_step(
    dynamics: Dynamics, q: np.ndarray, qd: np.ndarray, tau: np.ndarray, h: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One RK4 step of (q, qd) with tau held and its status (sim.integrator.rk4_step)."""
    q_new, qd_new, status = _integrator.rk4_step(dynamics, q, qd, tau, h)
    return q_new, qd_new, status


def cubic(
    t: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray, t_start: float, duration: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, qd, qdd of the thesis cubic from q_start to q_goal over [t_start, t_start + duration]."""
    q, qd, qdd = _references.cubic(t, q_start, q_goal, t_start, duration)
    return np.asarray(q), np.asarray(qd), np.asarray(qdd)


def ellipse(t: np.ndarray, offset: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The thesis ellipse plus offset: positions and velocities (K, 3)."""
    p, v = _references.ellipse(t, offset)
    return np.asarray(p), np.asarray(v)


def puma_ellipse(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """q, qd, qdd and notes of sim's shifted thesis ellipse for the PUMA 560, from home."""
    ref = _references.cartesian_reference(
        "ellipse", "thesis ellipse", t, _references.shifted_ellipse, np.zeros(6)
    )
    return np.asarray(ref.q), np.asarray(ref.qd), np.asarray(ref.qdd), [str(n) for n in ref.notes]
