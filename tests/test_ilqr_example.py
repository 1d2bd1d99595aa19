"""examples/c/ilqr: the iLQR on the generated PUMA discrete model builds with the strict
flags (gcc and clang, double and float), runs clean under ASan/UBSan, reaches its target,
and its torques, replayed on the generated forward_dynamics by the same semi-implicit Euler,
bring the arm there within the limits; and it converges on the Cortex-M4F under QEMU."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from bench import cortex_m4 as m4
from bench import ilqr_m4
from bench.manifest import load_module
from tests.conftest import GENERATED, SANITIZE, STRICT_C_FLAGS, compilers, require

EXAMPLE = ilqr_m4.EXAMPLE
# the example's problem, restated: replay and target
DT, HORIZON = 0.02, 75
Q_START = np.array([0.0, -0.6, 0.4, 0.0, 0.5, 0.0])
Q_GOAL = np.array([0.8, -0.2, -0.4, 0.6, 0.9, -0.5])
# the example's own acceptance: what its exit status certifies
POSITION_TOL, VELOCITY_TOL = 1e-2, 5e-2


def _build_and_run(tmp_path: Path, cc: str, real: str, extra: tuple[str, ...]) -> str:
    binary = tmp_path / f"ilqr_{cc}_{real}"
    command = [cc, *STRICT_C_FLAGS, *extra, f"-DPUMA560_REAL={real}", f"-I{GENERATED / 'c'}"]
    command += [str(EXAMPLE), str(GENERATED / "c" / "puma560.c"), "-lm", "-o", str(binary)]
    subprocess.run(command, check=True, capture_output=True, text=True)
    run = subprocess.run([str(binary)], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "target reached within the torque limits" in run.stdout
    return run.stdout


@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("cc", compilers())
def test_ilqr_reaches_the_target_under_the_sanitizers(tmp_path: Path, cc: str, real: str) -> None:
    _build_and_run(tmp_path, cc, real, (*SANITIZE, "-O0", "-g"))


@pytest.mark.parametrize("real", ["double", "float"])
def test_replayed_torques_reach_the_target_within_the_limits(tmp_path: Path, real: str) -> None:
    """The printed torques on the numpy forward_dynamics (not the step the iLQR used)."""
    printed = _build_and_run(tmp_path, "gcc", real, ("-O2", "-DILQR_PRINT_CONTROLS"))
    rows = [line.split()[2:] for line in printed.splitlines() if line.startswith("u ")]
    u = np.array(rows, dtype=float)
    assert u.shape == (HORIZON, 6)
    puma = load_module(GENERATED / "python" / "puma560_numpy.py")
    limits = puma.TORQUE_LIMIT
    assert np.all(np.abs(u) <= limits * (1 + 1e-6))
    q, qd = Q_START.copy(), np.zeros(6)
    for tau in u:
        qdd, status = puma.forward_dynamics(q, qd, tau)
        assert status == 0
        qd = qd + DT * qdd
        q = q + DT * qd
    # float torques replayed in double: the float solve's rounding moves the end a little
    slack = 1.0 if real == "double" else 10.0
    assert np.abs(q - Q_GOAL).max() < POSITION_TOL * slack / 10
    assert np.abs(qd).max() < VELOCITY_TOL * slack / 10
    iterations = re.search(r"^iterations (\d+)$", printed, re.M)
    assert iterations is not None and 1 < int(iterations.group(1)) < 60


def test_ilqr_converges_on_the_cortex_m4f() -> None:
    for tool in (m4.GCC, m4.QEMU):
        require(tool)
    run = ilqr_m4.run(GENERATED)
    assert run.reached, run.printed
    assert run.iterations > 1 and run.instructions_per_iteration > 0
