"""Joint-space controllers as pure step functions with caller-owned state (thesis eq. 5.1 and
model-based variants).

Every step function takes the gains, the state (the integral of the error), the measured q, qd,
the reference and the control period dt, and returns (tau, new_state); nothing is mutated.
Arrays may carry leading batch axes; gains broadcast against them. The update order, which a C
version reproduces operation by operation (elementwise, per joint j, left to right):

    e        = q_des - q
    de       = qd_des - qd
    integral = min(max(integral + e * dt, -ilim), ilim)
    u        = (Kp * e + Kd * de) + Ki * integral
    PID:              tau = sat(u)
    PID + gravity:    tau = sat(u + G(q))
    computed torque:  v = qdd_des + u;  w_i = sum_k A_ik(q) v_k (k = 0..n-1 in order,
                      starting from A_i0 v_0);  tau = sat(w + n(q, qd))
    sat(x) = min(max(x, -tau_max), tau_max), skipped when tau_max is None.

G is the generated gravity(q) and n(q, qd) = inverse_dynamics(q, qd, 0) (gravity, Coriolis and
centrifugal torques and friction as the robot file has it), A the generated mass_matrix(q)
(motor inertias included), all of the robot the step is given (sim.robot.SimRobot; the PUMA 560
when none is), whose torque limits are also the gain rules' tau_max. The integral is clamped
before it is used (anti-windup by clamping).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from sim.robot import SimRobot, resolve

PID_OMEGA = 10.0  # rad/s, closed-loop bandwidth of the PID-type designs
CT_OMEGA = 10.0  # rad/s, the same bandwidth for computed torque, so that only the structure differs
INTEGRAL_ERROR = 0.1  # rad: the integral term may give at most Kp times this error
CONTROLLERS = {"pid": "PID", "pid_gravity": "PID + gravity", "computed_torque": "computed torque"}


@dataclass(frozen=True)
class Gains:
    """Per-joint gains, integral clamp (rad s) and torque limit (N m, None = no saturation)."""

    kp: np.ndarray
    kd: np.ndarray
    ki: np.ndarray
    integral_limit: np.ndarray
    tau_max: np.ndarray | None

    def without_saturation(self) -> Gains:
        """The same gains with the output saturation switched off."""
        return replace(self, tau_max=None)


@dataclass(frozen=True)
class ControllerState:
    """The controller's memory: the clamped integral of the joint error (rad s)."""

    integral: np.ndarray

    @classmethod
    def zeros(cls, shape: tuple[int, ...]) -> ControllerState:
        """A fresh state (zero integral) for error vectors of the given shape."""
        return cls(np.zeros(shape))


def pid_gains(
    a_diag: np.ndarray,
    omega: float = PID_OMEGA,
    integral_error: float = INTEGRAL_ERROR,
    robot: SimRobot | None = None,
) -> Gains:
    """Gains placing a_jj s^3 + Kd s^2 + Kp s + Ki at a_jj (s^3 + 2w s^2 + w^2 s + w^3/10).

    That is a critically damped pair of bandwidth w (Kp = a w^2, Kd = 2 a w) plus a slow integral
    (Ki = Kp w / 10), on the diagonal a_jj of the mass matrix at the start configuration; the
    cubic is Hurwitz (2 w^3 > w^3 / 10). Integral clamp: Ki * ilim = Kp * integral_error.
    The torque limit is the robot's (without_saturation() for none).
    """
    a = np.asarray(a_diag, dtype=float)
    kp = a * omega**2
    kd = 2.0 * a * omega
    ki = kp * omega / 10.0
    tau_max = resolve(robot).tau_max
    return Gains(kp, kd, ki, kp * integral_error / ki, None if tau_max is None else tau_max.copy())


def computed_torque_gains(
    omega: float = CT_OMEGA,
    integral_error: float = INTEGRAL_ERROR,
    robot: SimRobot | None = None,
) -> Gains:
    """The pid_gains rule for the decoupled unit-inertia loops of computed torque."""
    return pid_gains(np.ones(resolve(robot).nq), omega, integral_error, robot)


def design_gains(controller: str, q_start: np.ndarray, robot: SimRobot | None = None) -> Gains:
    """The stated gain rules: PID-type on diag A(q_start), computed torque on unit inertia."""
    if controller == "computed_torque":
        return computed_torque_gains(robot=robot)
    return pid_gains(np.diag(resolve(robot).module.mass_matrix(q_start)), robot=robot)


def saturate(x: np.ndarray, tau_max: np.ndarray | None) -> np.ndarray:
    """Clamp each joint torque to [-tau_max, tau_max]; identity when tau_max is None."""
    if tau_max is None:
        return x
    return np.minimum(np.maximum(x, -tau_max), tau_max)


def pid_terms(
    gains: Gains,
    state: ControllerState,
    q: np.ndarray,
    qd: np.ndarray,
    q_des: np.ndarray,
    qd_des: np.ndarray,
    dt: float,
) -> tuple[np.ndarray, ControllerState]:
    """u = Kp e + Kd de + Ki clamp(integral + e dt) and the updated state (module doc order)."""
    e = q_des - q
    de = qd_des - qd
    ilim = gains.integral_limit
    integral = np.minimum(np.maximum(state.integral + e * dt, -ilim), ilim)
    u = (gains.kp * e + gains.kd * de) + gains.ki * integral
    return u, ControllerState(integral)


def pid_step(
    gains: Gains,
    state: ControllerState,
    q: np.ndarray,
    qd: np.ndarray,
    q_des: np.ndarray,
    qd_des: np.ndarray,
    dt: float,
) -> tuple[np.ndarray, ControllerState]:
    """Independent-joint PID, thesis eq. 5.1: tau = sat(u)."""
    u, new_state = pid_terms(gains, state, q, qd, q_des, qd_des, dt)
    return saturate(u, gains.tau_max), new_state


def pid_gravity_step(
    gains: Gains,
    state: ControllerState,
    q: np.ndarray,
    qd: np.ndarray,
    q_des: np.ndarray,
    qd_des: np.ndarray,
    dt: float,
    robot: SimRobot | None = None,
) -> tuple[np.ndarray, ControllerState]:
    """PID plus gravity compensation from the robot's generated model: tau = sat(u + G(q))."""
    u, new_state = pid_terms(gains, state, q, qd, q_des, qd_des, dt)
    gravity = resolve(robot).module.gravity(q)
    return saturate(u + gravity, gains.tau_max), new_state


def matvec(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """A v with each row summed over k in ascending order (a fixed order a C loop reproduces)."""
    w = a[..., :, 0] * v[..., None, 0]
    for k in range(1, v.shape[-1]):
        w = w + a[..., :, k] * v[..., None, k]
    return w


def computed_torque_step(
    gains: Gains,
    state: ControllerState,
    q: np.ndarray,
    qd: np.ndarray,
    q_des: np.ndarray,
    qd_des: np.ndarray,
    qdd_des: np.ndarray,
    dt: float,
    robot: SimRobot | None = None,
) -> tuple[np.ndarray, ControllerState]:
    """Computed torque: tau = sat(A(q) (qdd_des + u) + n(q, qd)), n = inverse_dynamics(q, qd, 0)."""
    u, new_state = pid_terms(gains, state, q, qd, q_des, qd_des, dt)
    v = qdd_des + u
    model = resolve(robot).module
    n = model.inverse_dynamics(q, qd, np.zeros_like(qd))
    return saturate(matvec(model.mass_matrix(q), v) + n, gains.tau_max), new_state


def controller_step(
    controller: str,
    gains: Gains,
    state: ControllerState,
    q: np.ndarray,
    qd: np.ndarray,
    q_des: np.ndarray,
    qd_des: np.ndarray,
    qdd_des: np.ndarray,
    dt: float,
    robot: SimRobot | None = None,
) -> tuple[np.ndarray, ControllerState]:
    """The step of a controller named as in CONTROLLERS (qdd_des is used by computed torque)."""
    if controller == "pid":
        return pid_step(gains, state, q, qd, q_des, qd_des, dt)
    if controller == "pid_gravity":
        return pid_gravity_step(gains, state, q, qd, q_des, qd_des, dt, robot)
    if controller == "computed_torque":
        return computed_torque_step(gains, state, q, qd, q_des, qd_des, qdd_des, dt, robot)
    raise ValueError(f"unknown controller {controller!r}; known: {', '.join(CONTROLLERS)}")
