"""The examples in examples/ and the README run and do what they say."""

from __future__ import annotations

import re
import subprocess
import sys

from tests.conftest import ROOT


def test_casadi_pose_ik_example_reaches_the_target() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "examples.python.casadi_pose_ik"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    match = re.search(r"max \|fk\(q\) - T_target\| = (\S+)", result.stdout)
    assert match is not None and float(match.group(1)) < 1e-9


def test_ellipse_tracking_example_follows_the_path() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "examples.python.ellipse_tracking"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert "thesis ellipse as printed: 0% of samples reachable" in result.stdout
    errors = [float(m) for m in re.findall(r"max path error (\S+) m", result.stdout)]
    assert len(errors) == 2 and errors[0] < 1e-9 and errors[1] < 1e-4
    # 10 ms between IK samples at joint speeds below ~1 rad/s: a branch jump is a step of
    # tenths of a radian or more
    step = re.search(r"largest joint step (\S+) rad", result.stdout)
    assert step is not None and float(step.group(1)) < 0.05


def test_trajectory_optimisation_agrees_with_ad_and_generated_jacobians() -> None:
    """Multiple shooting on `step`: with CasADi's AD and with step_derivatives as the
    Function's Jacobian, IPOPT (tol 1e-12) ends at the same optimum, costs within 1e-8."""
    result = subprocess.run(
        [sys.executable, "-m", "examples.python.puma_trajectory_optimisation"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    costs = [
        float(c)
        for c in re.findall(r"Solve_Succeeded, \d+ iterations, .*cost (\S+),", result.stdout)
    ]
    assert len(costs) == 2, result.stdout
    assert abs(costs[0] - costs[1]) <= 1e-8
    torque = re.search(r"max torque difference (\S+) N m", result.stdout)
    assert torque is not None and float(torque.group(1)) < 1e-6
