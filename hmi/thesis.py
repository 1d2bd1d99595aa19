"""Typed access to the simulation code of sim/ (robot, gain rules, controllers, integrator,
references) for the HMI's robots.

sim/ and the generated numpy modules it uses carry no type annotations (pyproject.toml tells
mypy not to follow into them); every piece the HMI uses is re-exported here with its types.
sim finds a robot's generated module by name (sim.robot.load_robot), the name of the HMI's
RobotModel, so both work on the same module. No other hmi module imports sim.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from hmi.robots import RobotModel
from sim import controllers as _controllers
from sim import integrator as _integrator
from sim import references as _references
from sim import robot as _robot

STEP_TIME = float(_references.STEP_TIME)  # s, thesis reference 1
STEP_HEIGHT = float(_references.STEP_HEIGHT)  # rad, thesis reference 1
MAX_SWEEPS = int(_references.MAX_SWEEPS)  # batched branch-tracking sweeps
CARTESIAN_OFFSET = np.asarray(_references.CARTESIAN_OFFSET, dtype=float)  # m
THESIS_ROBOT = str(_robot.DEFAULT_ROBOT)  # the PUMA 560, the robot of the thesis' references
CONTROLLERS: dict[str, str] = {str(k): str(v) for k, v in _controllers.CONTROLLERS.items()}

Control = Callable[[int, np.ndarray, np.ndarray], np.ndarray]
"""(k, q, qd) -> tau for (n,) arrays: one controller update at control instant k of the run."""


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


@dataclass(frozen=True)
class Trajectory:
    """One integrated run (sim.integrator.simulate, batch of one): NaN after a stop."""

    q: np.ndarray  # (K + 1, n) at the control instants
    qd: np.ndarray  # (K + 1, n)
    tau: np.ndarray  # (K + 1, n), applied from t_k on
    first_crossing: np.ndarray  # (n,) s from the run's start, NaN if never outside the limits
    stop_reason: str | None


def sim_robot(model: RobotModel) -> Any:
    """sim's SimRobot of the same name (the same generated module, limits and joint types)."""
    return _robot.load_robot(model.name)


def margins(model: RobotModel) -> np.ndarray:
    """Per joint, the distance kept from the limits: 5° or 5% of a prismatic joint's travel."""
    return np.asarray(_references.limit_margins(sim_robot(model)), dtype=float)


def home(model: RobotModel) -> np.ndarray:
    """The thesis' start: zero clamped inside the limits (sim.references.home)."""
    return np.asarray(_references.home(sim_robot(model)), dtype=float)


def gains_for(model: RobotModel, controller: str, q_start: np.ndarray) -> Gains:
    """The thesis gain rules (sim.controllers.design_gains) with the robot's torque limit."""
    gains: Gains = _controllers.design_gains(controller, q_start, sim_robot(model))
    return gains


def controller_step(
    model: RobotModel,
    controller: str,
    gains: Gains,
    integral: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    ref: tuple[np.ndarray, np.ndarray, np.ndarray],
    dt: float,
) -> tuple[np.ndarray, np.ndarray]:
    """tau and the new integral of one update of sim's controller on ref = (q, qd, qdd)_des."""
    tau, state = _controllers.controller_step(
        controller,
        gains,
        _controllers.ControllerState(integral),
        q,
        qd,
        *ref,
        dt,
        sim_robot(model),
    )
    return np.asarray(tau), np.asarray(state.integral)


def simulate(
    model: RobotModel,
    control: Control,
    q0: np.ndarray,
    qd0: np.ndarray,
    updates: int,
    period: float,
) -> Trajectory:
    """sim.integrator.simulate of one run over `updates` control periods (RK4 step = period).

    The plant and the controller are evaluated on (n,) arrays (sim.integrator.unbatched): the
    generated functions give the same numbers as on the batch of one, with less overhead."""
    robot = sim_robot(model)
    config = _integrator.SimConfig(duration=updates * period, step=period, control_period=period)

    def batched(k: int, _t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return np.asarray(control(k, q[0], qd[0]))[None]

    result = _integrator.simulate(
        np.asarray(q0, dtype=float)[None],
        np.asarray(qd0, dtype=float)[None],
        batched,
        config,
        robot.lower,
        robot.upper,
        dynamics=_integrator.unbatched(robot.module.forward_dynamics),
        robot=robot,
    )
    reason = result.stop_reason[0]
    return Trajectory(
        np.asarray(result.q[:, 0]),
        np.asarray(result.qd[:, 0]),
        np.asarray(result.tau[:, 0]),
        np.asarray(result.first_crossing[0]),
        None if reason is None else str(reason),
    )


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


def thesis_ellipse(
    model: RobotModel, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """q, qd, qdd and notes of sim's shifted thesis ellipse from home, for the thesis' robot."""
    robot = sim_robot(model)
    ref = _references.cartesian_reference(
        "ellipse", "thesis ellipse", t, _references.shifted_ellipse, _references.home(robot), robot
    )
    return np.asarray(ref.q), np.asarray(ref.qd), np.asarray(ref.qdd), [str(n) for n in ref.notes]
