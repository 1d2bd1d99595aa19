"""The significance-pruned inverse dynamics (`dhgen generate --prune`): the pruning rule on
its own, the command line's checks of the request, and the PUMA 560's pruned model against
the harness's independent check of its certified bounds (which fails for a false bound)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import sympy as sp

from derive.dynamics.pruning import prune
from derive.model.robot import load_robot
from tests.conftest import ROOT
from verify import pruning_checks
from verify.backends import NumpyBackend
from verify.robot_data import read_robot

q0, q1, a0 = sp.symbols("q_0 q_1 qdd_0")


def test_smallest_terms_dropped_within_the_budget() -> None:
    """Terms go smallest bound first while their bounds add up to at most the budget; a
    prismatic variable's bound is its largest |limit|, a sine's 1."""
    rows = [[(3 * sp.sin(q0) + 0.2 * sp.cos(q0) + 0.05 * q1**2, a0, 2.0)]]
    result = prune(rows, [sp.Integer(7)], {q1: 2.0}, [100.0], 0.01)
    # bounds: 6 (3 sin * 2), 0.4 (0.2 cos * 2), 0.4 (0.05 * 2^2 * 2); budget 1
    assert result.dropped == 2 and result.kept == 1
    assert result.bounds[0] == pytest.approx(0.8)
    assert result.torques[0] == 3 * sp.sin(q0) * a0 + 7
    nothing = prune(rows, [sp.Integer(0)], {q1: 2.0}, [100.0], 0.001)
    assert nothing.dropped == 0 and nothing.bounds[0] == 0.0


def _generate(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "derive", "generate", *map(str, args)],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )


@pytest.mark.parametrize(
    ("robot", "options", "message"),
    [
        ("scara", ["--prune", "0.01"], "links[0].torque_limit: needed"),
        ("panda", ["--prune", "0.01"], "7 joints; the explicit model is built for at most 6"),
        ("puma560", ["--prune", "1.5"], "--prune: expected a fraction between 0 and 1"),
        ("puma560", ["--prune", "0.01", "--prune-velocity", "0"], "--prune-velocity: expected"),
    ],
)
def test_bad_pruning_requests_are_refused(
    robot: str, options: list[str], message: str, tmp_path: Path
) -> None:
    done = _generate(ROOT / "robots" / f"{robot}.yaml", "--out", tmp_path / "out", *options)
    assert done.returncode == 2
    assert message in done.stderr
    assert not (tmp_path / "out").exists()


def test_puma_pruned_model_keeps_its_certified_bounds(tmp_path: Path) -> None:
    """Pruned to 1% of the torque limits, the PUMA's model is smaller than the exact one and
    within its stated bounds on 20000 workspace states; a bound the model does not meet is
    caught by the same check."""
    out = tmp_path / "out"
    only = "inverse_dynamics,inverse_dynamics_pruned"
    done = _generate(
        ROOT / "robots" / "puma560.yaml", "--out", out, "--prune", "0.01", "--only", only, "-q"
    )
    assert done.returncode == 0, done.stderr
    entry = json.loads((out / "manifest.json").read_text(encoding="utf-8"))["puma560"]
    functions = entry["functions"]
    pruned = functions["inverse_dynamics_pruned"]
    assert pruned["ops"]["total"] < functions["inverse_dynamics"]["ops"]["total"]
    assert pruned["pruning"]["terms_dropped"] > 0
    limits = [
        float(link.torque_limit or 0) for link in load_robot(ROOT / "robots" / "puma560.yaml").links
    ]
    robot = read_robot(ROOT / "robots" / "puma560.yaml")
    assert all(
        b <= 0.01 * t + 1e-12
        for b, t in zip(pruned["pruning"]["certified_bounds"], limits, strict=True)
    )
    backend = NumpyBackend("puma560", out / "python")
    (row,) = pruning_checks.certified_bounds(robot, backend, functions)
    assert row.passed, row
    shrunk = dict(
        pruned,
        pruning={
            **pruned["pruning"],
            "certified_bounds": [b / 10 for b in pruned["pruning"]["certified_bounds"]],
        },
    )
    (false_row,) = pruning_checks.certified_bounds(
        robot, backend, {**functions, "inverse_dynamics_pruned": shrunk}
    )
    assert not false_row.passed
