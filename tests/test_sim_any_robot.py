"""sim/ on robots other than the PUMA 560: the robot found by name, its controllers, integrator,
references and torque limits, and the HMI's simulation of such a robot going through sim."""

from __future__ import annotations

import numpy as np
import pytest

from hmi import robots, simulation
from hmi.references import reference
from sim.controllers import (
    PID_OMEGA,
    ControllerState,
    Gains,
    controller_step,
    design_gains,
    pid_gravity_step,
)
from sim.experiments import build_references
from sim.integrator import SimConfig, SimResult, simulate, unbatched
from sim.references import home
from sim.robot import SimRobot, available_robots, load_robot

PERIOD = 2e-3  # s: w * T = 0.02 at w = 10 rad/s, the hold changes the errors by < 1 %
STEP_AT = 0.5  # s
DURATION = 3.0  # s
COUPLING_MARGIN = 2.0  # allowed ratio of the simulated to the decoupled linear error


def run_steps(
    robot: SimRobot, controllers: tuple[str, ...], height: np.ndarray
) -> tuple[SimResult, np.ndarray]:
    """One batched run per controller on a step from home to home + height at STEP_AT, with
    the gains of the thesis' rule; the result and the sampled q_des."""
    config = SimConfig(duration=DURATION, step=PERIOD, control_period=PERIOD)
    t = np.arange(config.updates() + 1) * PERIOD
    start = home(robot)
    q_des = np.where((t >= STEP_AT)[:, None], start + height, start)
    gains = [design_gains(c, start, robot) for c in controllers]
    states = [ControllerState.zeros((robot.nq,)) for _ in controllers]
    zero = np.zeros(robot.nq)

    def control(k: int, _t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        tau = np.empty_like(q)
        for b, controller in enumerate(controllers):
            tau[b], states[b] = controller_step(
                controller, gains[b], states[b], q[b], qd[b], q_des[k], zero, zero, PERIOD, robot
            )
        return tau

    batch = np.tile(start, (len(controllers), 1))
    result = simulate(
        batch, np.zeros_like(batch), control, config, robot.lower, robot.upper, robot=robot
    )
    return result, q_des


def linear_step_error(omega: float, after: float) -> float:
    """|e| / step height of the decoupled linear loop `after` seconds after the step.

    The loop is a qdd = Kp e - Kd qd + Ki int(e) (derivative on the measurement, as the step's
    qd_des = 0) with the gain rule's Kp = a w^2, Kd = 2 a w, Ki = a w^3 / 10, so
    E(s) / H = (s^2 + 2 w s) / (s^3 + 2 w s^2 + w^2 s + w^3 / 10): a sum of residues r_i e^(p_i t)
    over the three real poles p_i (-1.33, -5.87, -12.8 rad/s at w = 10).
    """
    p = np.array([1.0, 2.0 * omega, omega**2, omega**3 / 10.0])
    poles = np.roots(p)
    residues = np.polyval([1.0, 2.0 * omega, 0.0], poles) / np.polyval(np.polyder(p), poles)
    return float(abs(np.sum(residues * np.exp(poles * after)).real))


def test_robots_are_found_by_name() -> None:
    names = available_robots()
    assert {"puma560", "scara", "stanford", "ur5"} <= set(names)
    scara = load_robot("scara")
    assert scara.module.__name__ == "generated.python.scara_numpy"
    assert scara.nq == 4 and scara.prismatic.tolist() == [False, False, True, False]
    assert scara.tau_max is None  # the robot file gives no actuator limits
    assert load_robot("scara") is scara  # cached
    with pytest.raises(ValueError, match="unknown robot"):
        load_robot("os")


def test_pid_gravity_step_on_the_scara_settles_as_the_linear_loop_predicts() -> None:
    """The SCARA (RRPR, gravity along its prismatic joint 3) after a step of 0.3 rad per revolute
    joint and 0.05 m for joint 3. The decoupled linear loop (linear_step_error) predicts the
    error 2.5 s after the step, 0.017 H (the slowest pole, -1.33 rad/s, left). The arm's coupling
    (off-diagonal and configuration-dependent A, Coriolis; joint 3 is decoupled) is not in that
    prediction: the bound is COUPLING_MARGIN times it. PID without G(q) misses it on joint 3,
    where its clamped integral only just outweighs the links' weight."""
    scara = load_robot("scara")
    height = np.where(scara.prismatic, 0.05, 0.3)
    bound = COUPLING_MARGIN * linear_step_error(PID_OMEGA, DURATION - STEP_AT) * height
    result, q_des = run_steps(scara, ("pid_gravity", "computed_torque", "pid"), height)
    assert result.stop_reason == [None] * 3
    assert np.isfinite(result.q).all() and np.isfinite(result.qd).all()
    final = np.abs(q_des[-1] - result.q[-1])
    assert np.all(final[0] < bound), (final[0], bound)
    assert np.all(final[0] > 0.25 * bound), (final[0], bound)  # a settling loop, not a frozen one
    # computed torque makes the loops linear and decoupled: the prediction itself, to 1 %
    np.testing.assert_allclose(final[1], bound / COUPLING_MARGIN, rtol=0.01)
    assert final[2, 2] > 2 * bound[2]  # PID alone on joint 3


def test_ur5_gains_carry_its_torque_limits_and_the_torques_stay_within() -> None:
    """A 1 rad step on every joint of the UR5 from rest: at the first update PID + gravity asks
    Kp e + Ki e dt + G(q) with e = 1 rad (the arm is at rest, the integral was 0), which
    saturates exactly the joints where that exceeds the limit (150 N m for the base joints,
    28 N m for the wrist)."""
    ur5 = load_robot("ur5")
    assert ur5.tau_max is not None and ur5.tau_max.tolist() == [150.0] * 3 + [28.0] * 3
    for controller in ("pid", "pid_gravity", "computed_torque"):
        gains = design_gains(controller, home(ur5), ur5)
        assert gains.tau_max is not None and np.array_equal(gains.tau_max, ur5.tau_max)
    config = SimConfig(duration=0.1, step=PERIOD, control_period=PERIOD)
    start = np.array([0.0, -1.2, 1.0, -0.5, 0.8, 0.0])
    gains = design_gains("pid_gravity", start, ur5)
    state = [ControllerState.zeros((1, 6))]
    zero = np.zeros((1, 6))

    def control(k: int, _t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        tau, state[0] = pid_gravity_step(gains, state[0], q, qd, start + 1.0, zero, PERIOD, ur5)
        return tau

    result = simulate(start[None], zero, control, config, ur5.lower, ur5.upper, robot=ur5)
    assert result.stop_reason == [None] and np.isfinite(result.q).all()
    tau = np.abs(result.tau[:, 0])
    assert np.all(tau <= ur5.tau_max)
    demand = np.abs(gains.kp * 1.0 + gains.ki * 1.0 * PERIOD + ur5.module.gravity(start))
    saturated = demand > ur5.tau_max
    assert saturated.any() and not saturated.all(), demand
    np.testing.assert_array_equal(tau[0] == ur5.tau_max, saturated)
    np.testing.assert_allclose(tau[0, ~saturated], demand[~saturated], rtol=1e-12)


def test_gravity_compensation_is_the_robots_own() -> None:
    """With zero gains pid_gravity_step returns G(q) of the robot it is given."""
    rng = np.random.default_rng(4)
    for name in ("scara", "stanford"):
        robot = load_robot(name)
        q = rng.uniform(robot.lower, robot.upper, (3, robot.nq))
        zero = Gains(*(np.zeros(robot.nq),) * 4, tau_max=None)
        tau, _ = pid_gravity_step(
            zero, ControllerState.zeros(q.shape), q, q, q, q, 1e-3, robot=robot
        )
        np.testing.assert_allclose(tau, robot.module.gravity(q), rtol=0, atol=1e-12)


def test_a_batch_of_one_gives_the_same_numbers_unbatched() -> None:
    """unbatched evaluates the generated dynamics on (n,) rows: the same numbers as (1, n)."""
    stanford = load_robot("stanford")
    q0 = home(stanford)[None] + 0.2
    config = SimConfig(duration=0.04, step=PERIOD, control_period=PERIOD)

    def control(k: int, _t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return np.full_like(q, 0.5)

    runs = [
        simulate(q0, np.zeros_like(q0), control, config, dynamics=dynamics, robot=stanford)
        for dynamics in (None, unbatched(stanford.module.forward_dynamics))
    ]
    np.testing.assert_array_equal(runs[0].q, runs[1].q)
    np.testing.assert_array_equal(runs[0].qd, runs[1].qd)


def test_experiment_references_for_another_robot() -> None:
    """The joint references from home (inside the limits), in metres for a prismatic joint;
    the thesis' Cartesian ones are the PUMA's only."""
    stanford = load_robot("stanford")
    t = np.linspace(0.0, 3.0, 31)
    refs, reports = build_references(t, stanford)
    assert [r.name for r in refs] == ["step", "cubic", "step_raw"]
    start = home(stanford)
    assert start[2] == pytest.approx(stanford.lower[2] + 0.05 * (1.27 - 0.3048))
    for ref in refs[:2]:
        assert np.array_equal(ref.q[0], start)
        assert np.all(ref.q >= stanford.lower) and np.all(ref.q <= stanford.upper)
    assert "thesis step: joint 3: target 2.000 m is outside its limits [0.305, 1.270] m" in reports


def test_hmi_runs_another_robot_through_sim() -> None:
    """The page's run of the SCARA equals sim's controller and integrator on the same reference,
    and in two chunks it equals one run."""
    model = robots.load("scara")
    run = simulation.run_chunk(model, "step", "pid_gravity", 0.4, 0.0, 0.4, None)
    assert run["done"] and run["stop_reason"] is None
    ref = reference(model, "step", 0.4)
    scara = load_robot("scara")
    gains = design_gains("pid_gravity", ref.q[0], scara)
    state = [ControllerState.zeros((4,))]

    def control(k: int, _t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        tau, state[0] = controller_step(
            "pid_gravity",
            gains,
            state[0],
            q[0],
            qd[0],
            ref.q[k],
            ref.qd[k],
            ref.qdd[k],
            1e-3,
            scara,
        )
        return tau[None]

    config = SimConfig(duration=0.4, step=1e-3, control_period=1e-3)
    direct = simulate(ref.q[:1], ref.qd[:1], control, config, scara.lower, scara.upper, robot=scara)
    index = np.arange(0, 401, simulation.OUTPUT_EVERY)
    np.testing.assert_allclose(run["q"], direct.q[index, 0], rtol=1e-8, atol=0)
    first = simulation.run_chunk(model, "step", "pid_gravity", 0.4, 0.0, 0.2, None)
    begin = simulation.RunState(*(np.array(first["state"][k]) for k in ("q", "qd", "integral")))
    second = simulation.run_chunk(model, "step", "pid_gravity", 0.4, 0.2, 0.4, begin)
    np.testing.assert_allclose(first["q"][:-1] + second["q"], run["q"], rtol=1e-8, atol=1e-12)
