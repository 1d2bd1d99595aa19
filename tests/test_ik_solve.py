"""The numerical inverse kinematics of every robot (generated/c/<robot>_ik_solve.c), beyond
the harness (tests/test_harness.py runs verify/ik_solve_checks.py on every robot: the solve
rate over 10,000 reachable poses from a seed 0.5 rad away, at least 99.9%, and the statuses
on poses out of reach and on invalid targets, in C double and float): the seed and the
solution in one buffer, and runs under AddressSanitizer and UndefinedBehaviorSanitizer."""

from __future__ import annotations

import ctypes
import json
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from tests.conftest import GENERATED, ROOT, STRICT_C_FLAGS, generate_ur5_one_turn, require
from verify import reference as ref
from verify.backends import compile_shared_library, load_module
from verify.ik_solve_checks import offset_seeds, pose_errors
from verify.robot_data import NumericRobot, read_robot
from verify.samples import random_configurations

MANIFEST: dict[str, Any] = json.loads((GENERATED / "manifest.json").read_text("utf-8"))
ROBOTS = sorted(name for name, entry in MANIFEST.items() if "ik_solve" in entry["solvers"])


def numeric_robot(name: str) -> NumericRobot:
    return read_robot(ROOT / MANIFEST[name]["source"])


@pytest.fixture(scope="module", params=["double", "float"])
def real(request: pytest.FixtureRequest) -> str:
    return str(request.param)


def test_every_robot_has_ik_solve() -> None:
    assert set(ROBOTS) == set(MANIFEST)


def test_seed_and_solution_may_share_a_buffer(tmp_path: Path) -> None:
    """ik_solve(T, q, q), the tracking call, gives what separate buffers give."""
    require("gcc")
    robot = numeric_robot("puma560")
    c_dir = GENERATED / "c"
    library = compile_shared_library(
        c_dir / "puma560.c", "PUMA560", "double", tmp_path, extra=(c_dir / "puma560_ik_solve.c",)
    )
    fn = ctypes.CDLL(str(library)).puma560_ik_solve
    fn.restype = ctypes.c_int
    pointer = ctypes.POINTER(ctypes.c_double)
    q_true = random_configurations(robot, 20, seed=3)
    seeds = offset_seeds(robot, q_true, np.random.default_rng(3))
    T = ref.fk(robot, q_true)
    for k in range(len(q_true)):
        target = np.ascontiguousarray(T[k])
        apart = np.zeros(robot.n)
        shared = np.ascontiguousarray(seeds[k].copy())
        status_apart = fn(
            target.ctypes.data_as(pointer),
            np.ascontiguousarray(seeds[k]).ctypes.data_as(pointer),
            apart.ctypes.data_as(pointer),
        )
        status_shared = fn(
            target.ctypes.data_as(pointer),
            shared.ctypes.data_as(pointer),
            shared.ctypes.data_as(pointer),
        )
        assert status_apart == status_shared == 0
        assert np.array_equal(apart, shared)
    position, angle = pose_errors(robot, shared[None], T[-1:])
    assert position[0] <= 1e-9 and angle[0] <= 1e-9


DRIVER = """
#include <math.h>
#include <stdio.h>
#include "{robot}_ik_solve.h"

int main(void)
{{
    static const double lower[{n}] = {{ {lower} }}, upper[{n}] = {{ {upper} }};
    {robot}_real T[16], q[{n}], seed[{n}], start[{n}];
    int counts[16] = {{0}};
    for (int k = 0; k < {count}; ++k) {{
        for (int j = 0; j < {n}; ++j) {{
            const double fraction = (double)((k * 7 + j * 3) % 11) / 10.0;
            start[j] = ({robot}_real)(lower[j] + fraction * (upper[j] - lower[j]));
            seed[j] = start[j] + ({robot}_real)((k + j) % 2 ? 0.5 : -0.5);
        }}
        {robot}_fk(start, T);
        if (k % 5 == 4) {{
            T[3] += ({robot}_real)10; /* out of reach */
        }}
        if (k % 17 == 16) {{
            T[5] = ({robot}_real)NAN; /* invalid */
        }}
        const int status = {robot}_ik_solve(T, seed, q);
        counts[-status & 15] += 1;
        for (int j = 0; j < {n}; ++j) {{
            if (!isfinite(q[j])) {{
                printf("non-finite q at pose %d\\n", k);
                return 1;
            }}
        }}
    }}
    printf("ok %d solved %d\\n", {count}, counts[0]);
    return 0;
}}
"""


@pytest.mark.parametrize("robot", ["puma560", "panda", "scara"])
def test_under_sanitizers(robot: str, real: str, tmp_path: Path) -> None:
    """Solvable, unreachable and invalid targets under ASan and UBSan: no report, q finite."""
    require("gcc")
    source = tmp_path / "driver.c"
    numeric = numeric_robot(robot)
    lower, upper = (
        ", ".join(repr(float(v)) for v in limits) for limits in (numeric.lower, numeric.upper)
    )
    text = DRIVER.format(robot=robot, n=numeric.n, count=60, lower=lower, upper=upper)
    source.write_text(text, "utf-8")
    binary = tmp_path / "driver"
    command = [
        "gcc",
        *STRICT_C_FLAGS,
        "-Wno-conversion",  # the driver's own int arithmetic, not the generated code's
        "-O0",  # compiles the large <robot>.c ten times faster than -O1, every check in place
        "-g",
        "-fsanitize=address,undefined",
        "-fno-sanitize-recover=all",
        f"-D{robot.upper()}_REAL={real}",
        f"-I{GENERATED / 'c'}",
        str(source),
        str(GENERATED / "c" / f"{robot}.c"),
        str(GENERATED / "c" / f"{robot}_ik_solve.c"),
        "-o",
        str(binary),
        "-lm",
    ]
    build = subprocess.run(command, capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    run = subprocess.run([str(binary)], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.startswith("ok 60 solved "), run.stdout
    assert int(run.stdout.split()[-1]) > 0


def test_continuous_joints_turn_through_pi(tmp_path: Path) -> None:
    """Seeds 0.28 rad from the solution across +-pi (q = 3.0, seed -3.0 on every joint in
    turn): continuous joints step through pi and ik_solve returns that solution, in C and
    numpy, wrapped into [-pi, pi); with limits [-pi, pi] the same search is stopped at the
    limit (the control: the test tells the two apart)."""
    require("gcc")
    rng = np.random.default_rng(5)
    q_true = rng.uniform(-2.5, 2.5, (12, 6))
    for k in range(len(q_true)):
        q_true[k, k % 6] = 3.0
    seeds = q_true + rng.uniform(-0.05, 0.05, q_true.shape)
    for k in range(len(q_true)):
        seeds[k, k % 6] = -3.0
    returned = {}
    for name, continuous in (("ur5_turning", True), ("ur5_one_turn", False)):
        out = generate_ur5_one_turn(tmp_path, name, "fk,jacobian0", continuous)
        module = load_module(out / "python" / f"{name}_numpy.py")
        T = module.fk(q_true)
        q_numpy, status = module.ik_solve(T, seeds)
        library = compile_shared_library(
            out / "c" / f"{name}.c",
            name.upper(),
            "double",
            tmp_path,
            extra=(out / "c" / f"{name}_ik_solve.c",),
        )
        fn = getattr(ctypes.CDLL(str(library)), f"{name}_ik_solve")
        fn.restype = ctypes.c_int
        pointer = ctypes.POINTER(ctypes.c_double)
        q_c = np.zeros_like(q_true)
        for k in range(len(q_true)):
            target, seed = np.ascontiguousarray(T[k]), np.ascontiguousarray(seeds[k])
            row = np.zeros(6)
            code = fn(
                target.ctypes.data_as(pointer),
                seed.ctypes.data_as(pointer),
                row.ctypes.data_as(pointer),
            )
            assert code == 0 or not continuous, (name, k, code)
            q_c[k] = row
        if continuous:
            assert (status == 0).all(), status
            assert ((q_c >= -np.pi) & (q_c < np.pi)).all()
        returned[name] = (q_c, q_numpy)
    # converged to 1e-10 in pose: in q that times cond J (up to ~1e3 on these poses)
    q_c, q_numpy = returned["ur5_turning"]
    assert np.abs(q_c - q_true).max() < 1e-6
    assert np.abs(q_numpy - q_true).max() < 1e-6
    q_c, q_numpy = returned["ur5_one_turn"]
    # clamped at -pi, the search reaches q_true only from a restart, if at all (1 of 12)
    assert (np.abs(q_c - q_true).max(axis=1) < 1e-6).sum() < len(q_true) / 2
