"""step and step_derivatives by RK4 (`--integrator rk4`; the harness checks the default
Euler on every robot), and the task-space functions' skip and singular status."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bench.manifest import load_module
from derive.model import load_robot_file
from derive.pipeline import derive_functions
from tests.conftest import GENERATED, ROOT, VERIFY


def test_rk4_step_and_its_jacobians_pass_the_harness(tmp_path: Path) -> None:
    """On the SCARA (a prismatic joint, and the smallest model): the harness compares the
    step with its own RK4 on the reference dynamics, and Fx, Fu with its differences."""
    out = tmp_path / "rk4"
    command = [sys.executable, "-m", "derive", "robots/scara.yaml", "--out", str(out), "-q"]
    command += ["--only", "step,step_derivatives", "--integrator", "rk4"]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    functions = json.loads((out / "manifest.json").read_text("utf-8"))["scara"]["functions"]
    assert {functions[f]["integrator"] for f in ("step", "step_derivatives")} == {"rk4"}
    checked = subprocess.run(
        [*VERIFY, "scara", "--generated", str(out), "--samples", "50", "--fd-samples", "50"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert checked.returncode == 0, checked.stdout[-3000:] + checked.stderr
    for check in ("vs rk4 on the reference FD", "Fx vs central FD", "Fu vs central FD"):
        assert check in checked.stdout


def test_an_unknown_integrator_is_refused() -> None:
    command = [sys.executable, "-m", "derive", "robots/scara.yaml", "--integrator", "rk45"]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert "--integrator: invalid choice: 'rk45'" in done.stderr


def test_task_space_is_skipped_below_six_joints() -> None:
    robot = load_robot_file(ROOT / "robots" / "scara.yaml")
    with pytest.raises(ValueError, match=r"J A\^-1 J\^T \(6x6\) has rank 4 < 6"):
        derive_functions(robot, frozenset({"task_space_inertia"}))


def test_task_space_reports_the_puma_wrist_singularity() -> None:
    """q5 = 0 aligns axes 4 and 6: E_SINGULAR and a zero Lambda, a regular pose beside it."""
    puma = load_module(GENERATED / "python" / "puma560_numpy.py")
    q = np.array([[0.3, -0.5, 0.4, 0.2, 0.0, 0.1], [0.3, -0.5, 0.4, 0.2, 0.6, 0.1]])
    Lambda, status = puma.task_space_inertia(q)
    assert status.tolist() == [-1, 0]
    assert not Lambda[0].any()
    assert np.all(np.linalg.eigvalsh(Lambda[1]) > 0)
