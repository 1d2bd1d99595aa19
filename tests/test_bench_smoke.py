"""Smoke test of the benchmark (`make bench`): `python -m bench --quick` on two PUMA 560
functions, C timing, callgrind, numpy and CasADi's code generation, without Pinocchio; the
figures written must be well-formed. No timing is asserted. Also: the Pinocchio model built
from a robot file composes to the same forward kinematics as the DH chain."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bench import report, urdf_survey
from bench.pinocchio_model import joints
from tests.conftest import ROBOT_FILES, ROOT, require
from verify import reference
from verify.robot_data import read_robot

FUNCTIONS = ["fk", "forward_dynamics"]  # a void function and one returning a status


def _positive(value: Any) -> bool:
    """A finite number above zero."""
    return isinstance(value, int | float) and math.isfinite(value) and value > 0


@pytest.fixture(scope="module")
def bench_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[str, dict[str, Any], Path]:
    """Run the quick benchmark once; its stdout, bench.json and the output directory."""
    require("gcc")
    require("valgrind")
    out = tmp_path_factory.mktemp("bench")
    command = [
        sys.executable,
        "-m",
        "bench",
        "--quick",
        "--robots",
        "puma560",
        "--functions",
        ",".join(FUNCTIONS),
        "--no-pinocchio",
        "--no-generation",
        "--no-cortex-m4",  # tests/test_cortex_m4.py builds and runs it
        "--no-scaling",  # tests/test_bench_smoke.py::test_scaling_chain runs one chain
        "--no-ik-solve",  # test_ik_solve_figures runs it on a few poses
        "--no-urdf-survey",  # test_urdf_survey_reads_every_file runs it
        "--out",
        str(out),
    ]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-3000:]
    results = json.loads((out / "bench.json").read_text(encoding="utf-8"))
    return done.stdout, results, out


def test_ops_and_figures_are_well_formed(
    bench_run: tuple[str, dict[str, Any], Path], manifest: dict[str, Any]
) -> None:
    """The ops are the manifest's and every C, callgrind, numpy and CasADi figure is positive."""
    _, results, _ = bench_run
    assert list(results["robots"]) == ["puma560"]
    entry = results["robots"]["puma560"]
    assert list(entry["functions"]) == sorted(FUNCTIONS)
    for name, figures in entry["functions"].items():
        assert figures["ops"] == manifest["puma560"]["functions"][name]["ops"]
        assert set(figures["c_ns"]) == set(entry["flag_labels"]) == {"O2", "O3-native"}
        assert all(_positive(v) for v in figures["c_ns"].values()), figures
        assert _positive(figures["instructions"]), figures
        # examples/c/poly_sincos.c on the SINCOS hook: both functions take sines and cosines
        poly = figures["instructions_poly_sincos"]
        assert _positive(poly) and poly < figures["instructions"], figures
        assert _positive(figures["numpy_single_us"]), figures
        assert _positive(figures["numpy_batch_ns_per_sample"]), figures
        casadi = figures["casadi"]
        assert _positive(casadi["ns"]) and _positive(casadi["instructions"]), casadi
        assert _positive(casadi["ratio_ns"]) and _positive(casadi["ratio_instructions"]), casadi
        assert casadi["max_rel_diff"] is not None and casadi["max_rel_diff"] <= 1e-12, casadi
    assert entry["pinocchio"] is None
    assert entry["generation"] is None


def test_tables_printed_and_written(bench_run: tuple[str, dict[str, Any], Path]) -> None:
    """The table is printed and in bench.md, one row per function of positive figures."""
    stdout, results, out = bench_run
    text = (out / "bench.md").read_text(encoding="utf-8")
    assert "## puma560" in stdout and "## puma560" in text
    assert "### puma560 with examples/c/poly_sincos.c on the SINCOS hook" in text
    for name in FUNCTIONS:
        ops = results["robots"]["puma560"]["functions"][name]["ops"]["total"]
        row = next(line for line in text.splitlines() if line.startswith(f"| {name} |"))
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[1] == str(ops)
        for cell in cells[2:]:  # every figure a positive number, a ratio, or '-' (none here)
            assert float(cell.removesuffix("x")) > 0, row


TEST_ROBOTS = [*ROBOT_FILES, *sorted((ROOT / "tests" / "data" / "robots").glob("*.yaml"))]


@pytest.mark.parametrize("path", TEST_ROBOTS, ids=lambda p: p.stem)
def test_pinocchio_model_composes_to_the_dh_forward_kinematics(path: Path) -> None:
    """The Pinocchio model's placements and z motions give the DH frames, base and tool."""
    robot = read_robot(path)
    specs, tool = joints(robot)
    rng = np.random.default_rng(3)
    for q in rng.uniform(robot.lower, robot.upper, size=(5, robot.n)):
        frames = reference.frames(robot, q[None])[0]  # base, DH frames 1..n, tool
        placed: list[np.ndarray] = []  # each joint's frame (a tree's from its parent's)
        for i, (spec, value) in enumerate(zip(specs, q, strict=True)):
            motion = np.eye(4)
            if spec.prismatic:
                motion[2, 3] = value
            else:
                c, s = math.cos(value), math.sin(value)
                motion[:2, :2] = [[c, -s], [s, c]]
            before = np.eye(4) if spec.parent < 0 else placed[spec.parent]
            placed.append(before @ spec.placement @ motion)
            # the link's inertia is attached where its DH frame is
            np.testing.assert_allclose(placed[-1] @ spec.body, frames[i + 1], atol=1e-12)
        np.testing.assert_allclose(placed[-1] @ tool, frames[-1], atol=1e-12)


def test_scaling_chain_generates_and_fits() -> None:
    """Two random chains of bench/scaling.py generate (valid robot files, mixed joints
    allowed) with every scaled function; the line fit is exact on linear data only."""
    from bench import report, scaling

    points = scaling.run(ROOT, (2, 3))
    assert [p.n for p in points] == [2, 3]
    assert all(set(p.ops) == set(scaling.FUNCTIONS) for p in points)
    assert all(p.ops["inverse_dynamics"] > 0 and p.wall_s > 0 for p in points)
    sizes = (2, 3, 4, 5, 6)
    line = [scaling.Point(n, "R" * n, {"inverse_dynamics": 40 * n + 7}, 1.0, 1.0) for n in sizes]
    fit = scaling.linearity(line)
    assert fit["slope_ops_per_joint"] == pytest.approx(40)
    assert fit["max_added"] == fit["mean_added_first_half"] == fit["mean_added_second_half"] == 40
    curved = [scaling.Point(n, "R" * n, {"inverse_dynamics": 5 * n * n}, 1.0, 1.0) for n in sizes]
    grows = scaling.linearity(curved)
    assert grows["mean_added_second_half"] > grows["mean_added_first_half"]
    squares = [
        scaling.Point(n, "R" * n, {f: 3 * n * n for f in scaling.FUNCTIONS}, 0.5 * n, 1.0)
        for n in sizes
    ]
    orders = scaling.growth_orders(squares)
    assert orders == {
        **dict.fromkeys(scaling.FUNCTIONS, pytest.approx(2)),
        "generation time": pytest.approx(1),
    }
    table = report.scaling_table(
        {
            "scaling": {
                "seed": scaling.SEED,
                "functions": list(scaling.FUNCTIONS),
                "points": [p.__dict__ for p in points],
                "inverse_dynamics_fit": scaling.linearity(points),
            }
        }
    )
    assert table[0].startswith("## Scaling") and len(table) == 2 + 2 + len(points) + 3
    assert "Each added joint costs inverse_dynamics at most" in table[-2]


def test_control_cycle_table_sums_the_separate_calls() -> None:
    """The control-cycle table adds up the separate calls' figures and divides by model's."""
    from bench import report

    def f(ops: int, ns: float, instructions: float) -> dict[str, Any]:
        return {"ops": {"total": ops}, "c_ns": {"O2": ns}, "instructions": instructions}

    functions = {name: f(10, 2.0, 100.0) for name in report.SEPARATE_CALLS}
    functions["model"] = f(30, 5.0, 250.0)
    entry = {"flag_labels": {"O2": "-O2"}, "functions": functions}
    lines = report.control_cycle_table("arm", entry)
    separate = next(line for line in lines if line.startswith("| fk + "))
    assert "| 50 | 10.0 | 500 | 2.00x |" in separate


def test_ik_solve_figures() -> None:
    """bench/ik_solve.py on the SCARA: rates, instructions and time of ik_solve, and its
    ikpy chain (when ikpy is installed) is the same robot; the report prints a row."""
    require("gcc")
    from bench import ik_solve, report

    figures = ik_solve.results(ROOT / "generated", ROOT, ["scara"], poses=50, ikpy_poses=3)
    scara = figures["scara"]
    assert scara["poses"] == 50 and scara["solved_offset"] == scara["native_solved"] == 50
    assert scara["mean_us"] > 0
    if scara["ikpy"] is not None:
        assert scara["ikpy"]["fk_agreement"] < 1e-12
    lines = report.ik_solve_table({"ik_solve": figures})
    assert lines[0].startswith("## ik_solve: 50 reachable poses") and "| scara | 4 |" in lines[4]


def test_urdf_survey_reads_every_file() -> None:
    """Every URDF of example-robot-data is modelled or refused in one line naming the cause
    (no internal error: iris_simple.urdf, fixed joints only, once stopped in an assert), and
    the table shows both and the generation figures."""
    root = urdf_survey.package_root()
    assert root is not None, "example-robot-data is in the test extra"
    entries = {e.file: e for e in urdf_survey.survey(root, ROOT, generate=False)}
    assert len(entries) >= 60
    assert "at least one revolute" in entries["iris_description/robots/iris_simple.urdf"].refused
    centauro = entries["centauro_description/urdf/centauro.urdf"].refused
    assert "'39 moving joints in the tree'" in centauro and "--tip LINK" in centauro
    pendulum = entries["double_pendulum_description/urdf/double_pendulum.urdf"]
    assert (pendulum.joints, pendulum.warnings) == (2, 2)  # both revolutes free, warned
    assert entries["icub_description/robots/icub.urdf"].joints == 32
    made = urdf_survey.Entry("arm.urdf", 6, False, 3, 0, wall_s=12.5, peak_rss_mib=150.0)
    table = report.urdf_survey_table(
        {
            "urdf_survey": {
                "generated_up_to_joints": urdf_survey.GENERATE_JOINTS,
                "entries": [made.__dict__, entries["ur_description/urdf/ur3.urdf"].__dict__],
            }
        }
    )
    text = "\n".join(table)
    assert "| arm.urdf | 6 joints, chain, 3 snapped, 0 warned | 12.5 s, 150 MiB |" in text
    assert "| ur_description/urdf/ur3.urdf | FILE: line 6 <robot>: expected at least" in text
