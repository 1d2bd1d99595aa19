"""The verification harness on every robot, and proof that it catches a wrong model."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import GENERATED, ROBOT_FILES, ROOT, VERIFY


def run_verify(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*VERIFY, *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )


@pytest.mark.parametrize("robot", [p.stem for p in ROBOT_FILES])
def test_harness_passes(robot: str) -> None:
    result = run_verify(robot, "--samples", "600")
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr
    assert "FAIL" not in result.stdout
    for backend in ("C double", "C float", "CasADi", "numpy"):
        assert backend in result.stdout
    assert re.search(rf"{robot}: \d+ passed, 0 failed", result.stdout)


def _corrupt_copy(tmp_path: Path, relative: str, old: str, new: str) -> Path:
    copy = tmp_path / "generated"
    shutil.copytree(GENERATED, copy)
    target = copy / relative
    text = target.read_text()
    assert old in text
    target.write_text(text.replace(old, new, 1))
    return copy


@pytest.mark.parametrize(
    ("relative", "old", "new", "backend", "option"),
    [
        ("c/puma560.c", "PUMA560_K(0.4318)", "PUMA560_K(0.4319)", "C double", "c-double"),
        ("python/puma560_numpy.py", "np.sin(q[..., 1])", "np.sin(q[..., 2])", "numpy", "numpy"),
        ("python/puma560_casadi.py", "0.15005", "0.15006", "CasADi", "casadi"),
    ],
)
def test_harness_catches_a_wrong_model(
    tmp_path: Path, relative: str, old: str, new: str, backend: str, option: str
) -> None:
    """Each backend's harness run (--backends: that one alone) fails on a corrupted copy."""
    copy = _corrupt_copy(tmp_path, relative, old, new)
    result = run_verify(
        "puma560",
        "--generated",
        str(copy),
        "--samples",
        "100",
        "--fd-samples",
        "30",
        "--backends",
        option,
    )
    assert result.returncode == 1
    assert re.search(rf"{backend}\s.*FAIL", result.stdout), result.stdout[-3000:]


def test_unknown_backend_is_an_error() -> None:
    result = run_verify("puma560", "--backends", "fortran")
    assert result.returncode == 2
    assert "--backends: unknown fortran; expected some of c-double" in result.stderr


def test_unknown_robot_is_an_error() -> None:
    result = run_verify("no_such_robot")
    assert result.returncode == 2
    assert "no_such_robot" in result.stderr


TEST_ROBOTS = sorted((ROOT / "tests" / "data" / "robots").glob("*.yaml"))


# The PUMA variants are there for the closed-form inverses (ik, jacobian_inverse) in modified
# DH and behind base and tool transforms: their dynamics stage (two thirds of a PUMA's
# generation) is not derived; the oddball robots cover dynamics with offsets, odd twists,
# prismatic joints and rotated base and tool transforms.
KINEMATIC_FUNCTIONS = (
    "fk,link_transforms,link_frames,jacobian0,jacobianN,fk_pose,fk_pose_jacobian,"
    "ik,ik_nearest,jacobian_inverse,manipulability"
)
KINEMATICS_ONLY = {
    # in modified DH the inverse is by pivoted elimination: no singularity_factors
    "puma560_modified": KINEMATIC_FUNCTIONS,
    "puma560_tooled": KINEMATIC_FUNCTIONS + ",singularity_factors",
}


@pytest.mark.parametrize("robot_file", TEST_ROBOTS, ids=lambda p: p.stem)
def test_harness_passes_on_unusual_robots(robot_file: Path, tmp_path: Path) -> None:
    """Offsets, odd twists, three parallel axes, prismatic joints, base and tool transforms."""
    out = tmp_path / "generated"
    relative = robot_file.relative_to(ROOT).as_posix()
    functions = KINEMATICS_ONLY.get(robot_file.stem)
    only = ["--only", functions] if functions else []
    subprocess.run(
        [sys.executable, "-m", "derive", relative, "--out", str(out), "--quiet", *only],
        cwd=ROOT,
        check=True,
    )
    result = run_verify("--generated", str(out), "--samples", "300", "--fd-samples", "100")
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr
    assert "FAIL" not in result.stdout


def test_c_that_does_not_compile_is_one_clear_error(tmp_path: Path) -> None:
    """Generated C that the strict flags refuse stops the harness with the compiler's own
    message (the file, the line and the warning), not a traceback."""
    copy = _corrupt_copy(
        tmp_path,
        "c/puma560.c",
        "    puma560_real x0 = ",
        "    int unused = 0;\n    puma560_real x0 = ",
    )
    result = run_verify("puma560", "--generated", str(copy), "--backends", "c-double")
    assert result.returncode == 1
    assert "puma560.c: gcc refused the generated C (double)" in result.stderr
    assert "unused variable" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("robot", ["ur5", "iiwa14"])
def test_rank_deficient_configurations_are_singular(robot: str) -> None:
    """The task-space checks' fallback singularities, found from the reference alone by
    Newton on J^T u = 0, |u| = 1 (for arms whose candidates hold none): J loses rank at
    each, to rounding, and the starts are distinct."""
    import numpy as np

    from verify import reference
    from verify.robot_data import read_robot
    from verify.task_space_checks import SINGULAR_SIGMA, rank_deficient

    model = read_robot(ROOT / "robots" / f"{robot}.yaml")
    q = rank_deficient(model)
    sigma = np.linalg.svd(reference.jacobian0(model, q), compute_uv=False)[:, -1]
    assert (sigma < SINGULAR_SIGMA).all(), sigma
    assert len({tuple(np.round(row, 6)) for row in q}) == len(q)
