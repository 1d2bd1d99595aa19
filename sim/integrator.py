"""Fixed-step RK4 of the state (q, qd) under a sampled controller with zero-order hold.

The plant is the generated forward dynamics qdd = A^-1 (tau - n(q, qd)). Every array carries a
leading batch axis B, so several experiments advance together (the generated numpy functions are
vectorised over leading axes, which is what keeps a full run of experiments fast).

Timing: the controller is evaluated at t_k = k * control_period, k = 0..K, with the state at
t_k; its torque is held constant (zero-order hold) over [t_k, t_k+1), which RK4 integrates in
control_period / step sub-steps (an integer, checked). Samples are recorded at the control
instants. Joint limits are only observed: the first time each joint is outside its limits after
an RK4 step is recorded, nothing is clamped and the run goes on. A batch element whose forward
dynamics returns a non-zero status or whose state stops being finite is stopped and frozen (its
later samples are NaN) with the reason recorded; the other elements go on, and the run ends
early once every element has stopped.

The plant is a robot's (sim.robot.SimRobot, the PUMA 560 unless given) or any dynamics function;
`unbatched` adapts a generated function for a batch of one (the HMI's single runs).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sim.robot import SimRobot, resolve

Dynamics = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
"""(q, qd, tau) -> (qdd, status); status 0 is OK, as the generated forward_dynamics."""

Control = Callable[[int, float, np.ndarray, np.ndarray], np.ndarray]
"""(k, t_k, q, qd) -> tau of shape (B, n): one controller update at control instant k."""


def unbatched(dynamics: Dynamics) -> Dynamics:
    """dynamics for a batch of one, evaluated on the row without its batch axis.

    The generated functions are elementwise, so the numbers are those of the (1, n) call, while
    on (n,) arrays they do scalar arithmetic, which numpy does with less overhead per operation.
    """

    def one(q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        qdd, status = dynamics(q[0], qd[0], tau[0])
        return np.asarray(qdd)[None], np.asarray(status).reshape(1)

    return one


@dataclass(frozen=True)
class SimConfig:
    """Integration settings: 1 ms RK4 step and a 1 kHz controller by default."""

    duration: float = 10.0  # s
    step: float = 1e-3  # s, RK4 step
    control_period: float = 1e-3  # s, 1 kHz controller, a multiple of step

    def substeps(self) -> int:
        """RK4 steps per control period; the period must be an integer multiple of the step."""
        ratio = self.control_period / self.step
        n = round(ratio)
        if n < 1 or abs(ratio - n) > 1e-9:
            raise ValueError(f"control_period {self.control_period} is not a multiple of step")
        return n

    def updates(self) -> int:
        """Number K of control periods in the run (K + 1 recorded samples)."""
        return round(self.duration / self.control_period)


@dataclass
class SimResult:
    """Recorded trajectories (at the control instants) and the per-element events."""

    t: np.ndarray  # (K+1,) s
    q: np.ndarray  # (K+1, B, n) rad, NaN after a stop
    qd: np.ndarray  # (K+1, B, n) rad/s
    tau: np.ndarray  # (K+1, B, n) N m, the torque applied from t_k on
    first_crossing: np.ndarray  # (B, n) s, first time outside the joint limits, NaN if never
    worst_excursion: np.ndarray  # (B, n) rad, largest distance beyond a limit (0 if none)
    stop_time: np.ndarray  # (B,) s, NaN when the element ran to the end
    stop_reason: list[str | None]


def rk4_step(
    dynamics: Dynamics, q: np.ndarray, qd: np.ndarray, tau: np.ndarray, h: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One classical RK4 step of (q, qd) with tau held; status is the first non-zero stage's."""
    a1, s1 = dynamics(q, qd, tau)
    v2 = qd + 0.5 * h * a1
    a2, s2 = dynamics(q + 0.5 * h * qd, v2, tau)
    v3 = qd + 0.5 * h * a2
    a3, s3 = dynamics(q + 0.5 * h * v2, v3, tau)
    v4 = qd + h * a3
    a4, s4 = dynamics(q + h * v3, v4, tau)
    q_new = q + (h / 6.0) * (qd + 2.0 * v2 + 2.0 * v3 + v4)
    qd_new = qd + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    status = np.asarray(s1)
    for s in (s2, s3, s4):
        status = np.where(status != 0, status, s)
    return q_new, qd_new, status


def simulate(
    q0: np.ndarray,
    qd0: np.ndarray,
    control: Control,
    config: SimConfig = SimConfig(),
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
    dynamics: Dynamics | None = None,
    robot: SimRobot | None = None,
) -> SimResult:
    """Simulate B experiments from (q0, qd0) of shape (B, n) under control (see module doc).

    The plant is `dynamics`, by default the robot's forward_dynamics; the robot (default the
    PUMA 560) also names the status codes. Limits are observed only where given (lower, upper).
    """
    plant = resolve(robot).module.forward_dynamics if dynamics is None else dynamics
    q = np.array(q0, dtype=float, ndmin=2)
    qd = np.array(qd0, dtype=float, ndmin=2)
    batch, n = q.shape
    lo = np.full(n, -np.inf) if lower is None else np.asarray(lower, dtype=float)
    hi = np.full(n, np.inf) if upper is None else np.asarray(upper, dtype=float)
    substeps, updates, h = config.substeps(), config.updates(), config.step
    t = np.arange(updates + 1) * config.control_period
    rec_q = np.full((updates + 1, batch, n), np.nan)
    rec_qd = np.full_like(rec_q, np.nan)
    rec_tau = np.full_like(rec_q, np.nan)
    first = np.full((batch, n), np.nan)
    worst = np.zeros((batch, n))
    stop_time = np.full(batch, np.nan)
    reasons: list[str | None] = [None] * batch
    active = np.ones(batch, dtype=bool)
    _observe_limits(q, lo, hi, 0.0, active, first, worst)
    for k in range(updates + 1):
        rec_q[k, active], rec_qd[k, active] = q[active], qd[active]
        tau = np.array(control(k, float(t[k]), q, qd), dtype=float).reshape(batch, n)
        rec_tau[k, active] = tau[active]
        if k == updates:
            break
        for i in range(substeps):
            time = float(t[k]) + (i + 1) * h
            q_new, qd_new, status = rk4_step(plant, q, qd, tau, h)
            finite = np.isfinite(q_new).all(-1) & np.isfinite(qd_new).all(-1)
            for b in np.flatnonzero(active & ((status != 0) | ~finite)):
                code = int(status[b])
                reasons[b] = (
                    f"forward_dynamics status {code} ({resolve(robot).status_name(code)})"
                    if code != 0
                    else "non-finite state"
                ) + f" in the step ending at t = {time:.4f} s"
                stop_time[b] = time
                active[b] = False
            q = np.where(active[:, None], q_new, q)
            qd = np.where(active[:, None], qd_new, qd)
            _observe_limits(q, lo, hi, time, active, first, worst)
        if not active.any():
            break
    return SimResult(t, rec_q, rec_qd, rec_tau, first, worst, stop_time, reasons)


def _observe_limits(
    q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    time: float,
    active: np.ndarray,
    first: np.ndarray,
    worst: np.ndarray,
) -> None:
    """Record (in place) the first limit crossing time and the largest excursion per joint."""
    excursion = np.maximum(lower - q, q - upper)
    outside = (excursion > 0) & active[:, None]
    first[outside & np.isnan(first)] = time
    np.maximum(worst, np.where(outside, excursion, 0.0), out=worst)
