"""Exact numbers from approximate files (derive/model/snapping.py): a URDF's rounding noise
(pi/2 as 1.57079632679, 1e-17 for a zero length or product of inertia, an axis off by
1e-12) and a datasheet's 1.5708 are taken as exact values, each reported by `generate` and
recorded in the manifest with its change to fk, A and G; `--no-snap` keeps them as written.
The harness checks the generated model against the file read by the same rule and the
record against the file as written (verify/exact_numbers.py)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from derive import pipeline
from derive.model import load_robot_file
from tests.conftest import ROOT, VERIFY

FUNCTIONS = ("fk", "jacobian0", "mass_matrix", "gravity", "inverse_dynamics")


def _arm(twist: str, length: str, product: str, axis: str) -> str:
    """A three-joint URDF arm with the given noise in its numbers."""
    inertial = (
        '<inertial><origin xyz="0.1 0.01 0.02"/><mass value="2"/>'
        f'<inertia ixx="0.02" iyy="0.03" izz="0.04" ixy="{product}" ixz="0" iyz="0"/></inertial>'
    )
    links = "".join(f'<link name="l{i}">{inertial}</link>' for i in range(4))
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
        f'<origin xyz="{0.3 * (i > 1)} {length} 0.1" rpy="{twist if i == 2 else 0} 0 0"/>'
        f'<axis xyz="{axis}"/><limit lower="-2" upper="2"/></joint>'
        for i in range(1, 4)
    )
    return f'<?xml version="1.0"?><robot name="noisy">{links}{joints}</robot>\n'


@pytest.fixture
def noisy(tmp_path: Path) -> Path:
    path = tmp_path / "noisy.urdf"
    path.write_text(_arm("1.57079632679", "1e-17", "1e-17", "0 1e-12 1"))
    return path


def _ops(robot_file: Path, out: Path, snap: bool = True) -> dict[str, int]:
    robot = load_robot_file(robot_file, snap=snap)
    made = pipeline.generate(robot, FUNCTIONS, targets=["numpy"])
    made.write(out)
    entry = made.manifest[robot.name]
    return {name: f["ops"]["total"] for name, f in entry["functions"].items()}


def test_rounding_noise_is_snapped_reported_and_recorded(noisy: Path, tmp_path: Path) -> None:
    robot = load_robot_file(noisy)
    assert robot.snapped is not None
    fields = [" ".join(s.field.split()[-2:]) for s in robot.snapped.snaps]
    # the twist, the y of each origin, each link's ixy and each axis' y component
    assert fields.count("<origin> rpy[0]") == 1 and fields.count("<origin> xyz[1]") == 3
    assert fields.count("<inertia> ixy") == 4 and fields.count("<axis> xyz[1]") == 3
    assert robot.snapped.fk_position < 1e-10 and robot.snapped.fk_rotation < 1e-10
    assert load_robot_file(noisy, snap=False).snapped is None
    clean = tmp_path / "clean.urdf"
    clean.write_text(_arm("1.5707963267948966", "0", "0", "0 0 1"))
    snapped = _ops(noisy, tmp_path / "a")
    assert snapped == _ops(clean, tmp_path / "b")
    as_written = _ops(noisy, tmp_path / "c", snap=False)
    assert all(as_written[f] >= snapped[f] for f in FUNCTIONS)
    assert as_written["mass_matrix"] > snapped["mass_matrix"]
    record = json.loads((tmp_path / "a" / "manifest.json").read_text())["noisy"]["snapped"]
    assert record["tolerances"]["angle_rad"] == 1e-5 and len(record["numbers"]) == 11
    assert set(record["largest_change"]) == {
        "fk_position_m",
        "fk_rotation_rad",
        "mass_matrix_relative",
        "gravity_relative",
    }


def test_generate_prints_each_snap_and_the_harness_checks_it(noisy: Path, tmp_path: Path) -> None:
    def generate(out: Path, *options: str) -> str:
        command = [sys.executable, "-m", "derive", "generate", str(noisy), "--out", str(out)]
        done = subprocess.run(
            [*command, *options], cwd=ROOT, capture_output=True, text=True, timeout=600
        )
        assert done.returncode == 0, done.stderr
        return done.stdout

    printed = generate(tmp_path / "snapped")
    assert "11 numbers of the file taken as exact values" in printed
    assert "rpy[0]: 1.57079632679 -> 90deg" in printed, printed
    verify = [*VERIFY, "--generated", str(tmp_path / "snapped")]
    checked = subprocess.run(
        [*verify, "--samples", "50", "--backends", "numpy"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert checked.returncode == 0, checked.stdout[-3000:]
    assert "snapped file vs as written" in checked.stdout
    printed = generate(tmp_path / "written", "--no-snap", "--only", "fk")
    assert "taken as exact values" not in printed
    entry = json.loads((tmp_path / "written" / "manifest.json").read_text())["noisy"]
    assert "snapped" not in entry


def test_a_datasheet_twist_is_snapped_with_its_change(tmp_path: Path) -> None:
    """1.5708 is 3.7e-6 rad off pi/2: snapped, and the change is of that order at the arm's
    reach (0.43 m and more)."""
    data = yaml.safe_load((ROOT / "robots" / "puma560.yaml").read_text())
    data["links"][0]["alpha"] = 1.5708
    path = tmp_path / "datasheet.yaml"
    path.write_text(yaml.safe_dump(data))
    robot = load_robot_file(path)
    assert robot.snapped is not None
    assert [(s.field, s.written, s.exact) for s in robot.snapped.snaps] == [
        ("links[0].alpha", "1.5708", "90deg")
    ]
    assert 1e-7 < robot.snapped.fk_position < 1e-5
    assert 1e-6 < robot.snapped.fk_rotation < 1e-5
    assert robot.links[0].alpha == load_robot_file(ROOT / "robots" / "puma560.yaml").links[0].alpha
