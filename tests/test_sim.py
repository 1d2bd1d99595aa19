"""The closed-loop simulation package sim/: integrator, controllers, references, the CLI."""

from __future__ import annotations

import csv
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sim.controllers import (
    ControllerState,
    Gains,
    computed_torque_gains,
    computed_torque_step,
    matvec,
    pid_gains,
    pid_gravity_step,
    pid_step,
)
from sim.integrator import SimConfig, rk4_step, simulate
from sim.references import (
    cartesian_reference,
    clamp_target,
    cubic,
    limit_report,
    poses,
    reachable,
    shifted_ellipse,
    step_reference,
    thesis_ellipse,
    thesis_exponential,
    track_branch,
    workspace_report,
)
from sim.robot import load_robot, max_reach
from tests.conftest import ROOT

PUMA = load_robot("puma560")  # the default robot of sim's functions
puma = PUMA.module
assert PUMA.tau_max is not None
PUMA_TAU_MAX: np.ndarray = PUMA.tau_max


def _oscillator(q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """qdd = -q + tau: unit harmonic oscillator, solution q = cos t from (1, 0) with tau = 0."""
    return -q + tau, np.zeros(q.shape[:-1], dtype=int)


def test_rk4_step_error_falls_16_fold_when_the_step_halves() -> None:
    errors = []
    for h in (0.1, 0.05, 0.025):
        q, qd = np.array([1.0]), np.array([0.0])
        for _ in range(round(2.0 / h)):
            q, qd, _ = rk4_step(_oscillator, q, qd, np.zeros(1), h)
        errors.append(abs(q[0] - np.cos(2.0)) + abs(qd[0] + np.sin(2.0)))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 14.0) & (ratios < 18.0)), ratios


def test_simulate_is_fourth_order_on_the_robot_with_zero_torque() -> None:
    """Self-convergence of a free swing: successive differences shrink 16-fold per halving."""
    q0 = np.array([[0.2, -0.4, 0.3, 0.5, -0.6, 0.1]])
    finals = []
    for h in (4e-3, 2e-3, 1e-3):
        config = SimConfig(duration=0.2, step=h, control_period=h)
        result = simulate(q0, np.zeros_like(q0), lambda k, t, q, qd: np.zeros_like(q), config)
        finals.append(np.concatenate([result.q[-1, 0], result.qd[-1, 0]]))
    ratio = np.linalg.norm(finals[0] - finals[1]) / np.linalg.norm(finals[1] - finals[2])
    assert 13.0 < ratio < 19.0, ratio


def test_simulate_holds_the_torque_between_control_updates() -> None:
    """A 10 ms control period over 1 ms steps: the controller runs once per period."""
    calls = []

    def control(k: int, t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        calls.append(t)
        return np.ones_like(q)  # qdd = -q + 1 with q(0) = 1, qd(0) = 0: q stays at 1

    config = SimConfig(duration=0.1, step=1e-3, control_period=1e-2)
    result = simulate(np.ones((1, 1)), np.zeros((1, 1)), control, config, dynamics=_oscillator)
    assert len(calls) == 11 and np.allclose(calls, np.arange(11) * 1e-2)
    assert np.allclose(result.q[:, 0, 0], 1.0, atol=1e-12)
    with pytest.raises(ValueError, match="multiple"):
        SimConfig(step=1e-3, control_period=1.5e-3).substeps()


def test_limit_crossings_are_recorded_not_clamped() -> None:
    def constant(q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.ones_like(q), np.zeros(q.shape[:-1], dtype=int)  # q = t^2 / 2

    config = SimConfig(duration=2.0)
    result = simulate(
        np.zeros((1, 2)),
        np.zeros((1, 2)),
        lambda k, t, q, qd: np.zeros_like(q),
        config,
        lower=np.array([-1.0, -1.0]),
        upper=np.array([0.5, 10.0]),
        dynamics=constant,
    )
    assert 0.999 < result.first_crossing[0, 0] <= 1.0015  # q = t^2 / 2 = 0.5 at t = 1 s
    assert np.isnan(result.first_crossing[0, 1])
    assert result.q[-1, 0, 0] == pytest.approx(2.0, abs=1e-9)  # went on past the limit
    assert result.worst_excursion[0, 0] == pytest.approx(1.5, abs=1e-9)
    assert result.stop_reason == [None]


def test_failing_dynamics_stop_only_their_batch_element() -> None:
    def failing(q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        bad = (q[:, 0] > 0.5) & (q[:, 0] < 1.0)  # not at the inf that element 1 produces
        status = np.where(bad, puma.STATUS["E_NOT_POSITIVE_DEFINITE"], 0)
        qdd = np.where((q[:, 1] > 0.5)[:, None], np.inf, 1.0) * np.ones_like(q)
        return qdd, status

    q0 = np.array([[0.4, -10.0], [-10.0, 0.4], [-10.0, -10.0]])
    result = simulate(
        q0,
        np.zeros_like(q0),
        lambda k, t, q, qd: np.zeros_like(q),
        SimConfig(1.0),
        dynamics=failing,
    )
    assert "status -2 (E_NOT_POSITIVE_DEFINITE)" in str(result.stop_reason[0])
    assert "non-finite" in str(result.stop_reason[1])
    assert result.stop_reason[2] is None and np.isnan(result.stop_time[2])
    assert 0.4 < result.stop_time[0] < 0.5 and 0.4 < result.stop_time[1] < 0.5
    assert np.isnan(result.q[-1, :2]).all() and np.isfinite(result.q[-1, 2]).all()


GAINS = Gains(
    kp=np.array([2.0, 3.0]),
    kd=np.array([0.5, 1.0]),
    ki=np.array([4.0, 10.0]),
    integral_limit=np.array([0.1, 0.05]),
    tau_max=np.array([1.0, 100.0]),
)


def test_pid_step_against_hand_computed_values() -> None:
    state = ControllerState(np.array([0.09, -0.04]))
    q, qd = np.array([0.0, 0.0]), np.array([0.1, 0.0])
    tau, new = pid_step(GAINS, state, q, qd, np.array([0.5, -0.2]), np.array([0.0, 0.3]), 0.1)
    # integral 0.09 + 0.05 -> clamped 0.1; -0.04 - 0.02 -> clamped -0.05
    assert new.integral.tolist() == [0.1, -0.05]
    # u1 = 2 (0.5) + 0.5 (-0.1) + 4 (0.1) = 1.35 -> saturated to 1; u2 = -0.6 + 0.3 - 0.5
    assert tau == pytest.approx([1.0, -0.8], abs=1e-15)
    assert state.integral.tolist() == [0.09, -0.04]  # the caller's state is not mutated
    q_des, qd_des = np.array([0.5, -0.2]), np.array([0.0, 0.3])
    unsaturated, _ = pid_step(GAINS.without_saturation(), state, q, qd, q_des, qd_des, 0.1)
    assert unsaturated == pytest.approx([1.35, -0.8], abs=1e-15)


def test_gravity_and_computed_torque_steps_add_the_model() -> None:
    rng = np.random.default_rng(5)
    q, qd, q_des, qd_des, qdd_des = rng.uniform(-1, 1, (5, 3, 6))
    zero = Gains(*(np.zeros(6),) * 4, tau_max=None)
    state = ControllerState.zeros((3, 6))
    tau, _ = pid_gravity_step(zero, state, q, qd, q_des, qd_des, 1e-3)
    assert np.allclose(tau, puma.gravity(q), atol=1e-12)
    tau, _ = computed_torque_step(zero, state, q, qd, q_des, qd_des, qdd_des, 1e-3)
    assert np.allclose(tau, puma.inverse_dynamics(q, qd, qdd_des), atol=1e-9)
    limited = Gains(*(np.zeros(6),) * 4, tau_max=np.full(6, 0.5))
    tau, _ = computed_torque_step(limited, state, q, qd, q_des, qd_des, 100 * qdd_des, 1e-3)
    assert np.abs(tau).max() == 0.5
    a, v = puma.mass_matrix(q), qdd_des
    assert np.allclose(matvec(a, v), np.einsum("bij,bj->bi", a, v), atol=1e-13)


def test_gain_rules() -> None:
    a = np.diag(puma.mass_matrix(np.zeros(6)))
    g = pid_gains(a, omega=10.0)
    assert np.allclose(g.kp, 100 * a) and np.allclose(g.kd, 20 * a) and np.allclose(g.ki, 100 * a)
    assert np.allclose(g.ki * g.integral_limit, 0.1 * g.kp)
    assert g.tau_max is not None and np.array_equal(g.tau_max, PUMA_TAU_MAX)
    ct = computed_torque_gains(omega=10.0)
    assert np.allclose([ct.kp[0], ct.kd[0], ct.ki[0]], [100.0, 20.0, 100.0])
    roots = np.roots([1.0, ct.kd[0], ct.kp[0], ct.ki[0]])
    assert np.all(roots.real < 0)


def test_computed_torque_tracks_a_cubic_on_the_exact_model() -> None:
    """Bound 2e-4 rad. The plant is the controller's own model, so the error loop is linear and
    decoupled, e''' + 2w e'' + w^2 e' + w^3/10 e = d, from e = 0; d comes only from the zero-order
    hold (torque held for 1 ms while the state and qdd_des move), so the error is O(Tc): about
    6.5e-5 rad at 1 kHz, halving with the period. PID on the same motion errs ~1000x more."""
    config = SimConfig(duration=1.5)
    t = np.arange(config.updates() + 1) * config.control_period
    q_a = np.array([0.0, 0.3, -0.5, 0.2, 0.6, -0.4])
    q_b = np.array([0.8, -0.2, 0.4, -0.6, -0.3, 0.9])
    q_des, qd_des, qdd_des = cubic(t, q_a, q_b, 0.25, 1.0)
    ct, pid = computed_torque_gains(), pid_gains(np.diag(puma.mass_matrix(q_a)))
    states = [ControllerState.zeros((1, 6)), ControllerState.zeros((1, 6))]
    dt = config.control_period

    def control(k: int, _t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        a, states[0] = computed_torque_step(
            ct, states[0], q[:1], qd[:1], q_des[k], qd_des[k], qdd_des[k], dt
        )
        b, states[1] = pid_step(pid, states[1], q[1:], qd[1:], q_des[k], qd_des[k], dt)
        return np.vstack([a, b])

    result = simulate(np.stack([q_a, q_a]), np.zeros((2, 6)), control, config)
    error = np.abs(result.q - q_des[:, None]).max(axis=(0, 2))
    assert error[0] < 2e-4, error
    assert error[1] > 100 * error[0], error
    assert np.all(np.abs(result.tau) < PUMA_TAU_MAX)  # the bound assumes no saturation


def test_cubic_has_zero_end_velocities_and_consistent_derivatives() -> None:
    t = np.linspace(0.0, 3.0, 3001)
    q, qd, qdd = cubic(t, np.zeros(2), np.array([1.0, -2.0]), 1.0, 1.5)
    assert q[0].tolist() == [0, 0] and q[-1] == pytest.approx([1.0, -2.0])
    assert np.abs(qd[[0, 1000, 2500, -1]]).max() < 1e-12
    assert np.allclose(np.gradient(q, t, axis=0), qd, atol=2e-3)
    inside = (t > 1.01) & (t < 2.49)
    assert np.allclose(np.gradient(qd, t, axis=0)[inside], qdd[inside], atol=1e-6)


def test_step_reference_reports_the_joints_that_leave_their_limits() -> None:
    lower, upper = PUMA.lower, PUMA.upper
    report = limit_report(np.full(6, 2.0), lower, upper)
    assert [line.split(":")[0] for line in report] == ["joint 3", "joint 5"]
    t = np.linspace(0.0, 10.0, 101)
    handled = step_reference(t, lower, upper)
    target = handled.q[-1]
    assert np.all(target > lower) and np.all(target < upper)
    assert target[[0, 1, 3, 5]].tolist() == [2.0] * 4
    assert target[2] == pytest.approx(np.deg2rad(40.0)) and target[4] == pytest.approx(
        np.deg2rad(95.0)
    )
    assert np.all(handled.q[t < 1.5] == 0) and np.array_equal(
        clamp_target(np.full(6, 2.0), lower, upper), target
    )
    raw = step_reference(t, lower, upper, clamp=False)
    assert np.all(raw.q[-1] == 2.0) and len(raw.notes) == 2


def test_thesis_cartesian_references_as_printed_are_detected() -> None:
    t = np.linspace(0.0, 10.0, 1001)
    assert not reachable(thesis_ellipse(t)[0]).any()
    positions = thesis_exponential(t)[0]
    ok = reachable(positions)
    assert not ok[0] and ok[20] and not ok[t > 0.56].any()
    report = " ".join(workspace_report("exp", t, positions, reach=max_reach()))
    leaves = re.search(
        rf"beyond the {max_reach():.3f} m reach from the shoulder from t = (\S+) s", report
    )
    assert leaves is not None and 0.54 <= float(leaves.group(1)) <= 0.56, report
    assert "first sample without one at t = 0.000 s" in report
    with pytest.raises(ValueError, match="in-limit IK solution"):
        cartesian_reference("exp", "as printed", t, thesis_exponential, np.zeros(6))


def test_branch_tracking_sweeps_equal_sample_by_sample_ik_nearest() -> None:
    t = np.linspace(0.0, 10.0, 401)
    T = poses(shifted_ellipse(t)[0])
    q = track_branch("ellipse", t, T, np.zeros(6))
    previous = np.zeros(6)
    for k in range(len(t)):
        previous, status = puma.ik_nearest(T[k], previous)
        assert status == 0 and np.array_equal(q[k], previous), k
    ref = cartesian_reference("ellipse", "", t, shifted_ellipse, np.zeros(6))
    assert np.allclose(np.gradient(ref.q, t, axis=0, edge_order=2), ref.qd, atol=1e-3)


def test_quick_cli_run_writes_figures_and_tables(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "sim", "--quick", "--out", str(tmp_path)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    names = {p.name for p in tmp_path.glob("*.png")}
    assert len(names) == 26 and "workspace.png" in names
    for stem in (
        "joints_step_raw_pid",
        "cartesian_ellipse_computed_torque",
        "path3d_exponential_pid",
    ):
        assert f"{stem}.png" in names
    assert all((tmp_path / n).stat().st_size > 10_000 for n in names)
    rows = list(csv.DictReader((tmp_path / "summary.csv").open(encoding="utf-8")))
    assert len(rows) == 13
    raw = next(r for r in rows if r["reference"] == "step_raw")
    assert "q3 at" in raw["limit crossings"] and "q5 at" in raw["limit crossings"]
    ct = next(
        r for r in rows if r["reference"] == "ellipse" and r["controller"] == "computed torque"
    )
    assert float(ct["max cart err (mm)"]) < 0.1
    assert all(r["stop"] == "ran to the end" for r in rows)
    assert "| controller | reference |" in (tmp_path / "summary.md").read_text(encoding="utf-8")
    assert "joint 3: target 114.6 deg is outside its limits" in result.stdout
    assert "thesis exponential as printed: beyond the 0.877 m reach" in result.stdout
