"""Which closed-form IK each robot gets (derive/inverse: spherical wrist, UR class, SCARA,
S-R-S 7-joint arm in the arm angle),
the SCARA's refusal of a pose it cannot reach by tilting, and the UR class on the vendor's
URDF as shipped (the harness checks the robots of robots/: FK(IK(T)) = T on every branch,
the original q among them, no solution beyond them)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from derive.inverse import closed_form_ik as ikm
from derive.model.robot import load_robot
from generated.python import scara_numpy as scara
from tests.conftest import GENERATED, ROOT, VERIFY, example_robot_data, generate_ur5_one_turn
from verify.backends import load_module

MANIFEST = json.loads((GENERATED / "manifest.json").read_text("utf-8"))


def test_each_robot_of_robots_has_a_closed_form_or_says_why() -> None:
    expected = {"puma560": 3, "stanford": 3, "ur5": 5, "scara": None, "iiwa14": 4, "panda": None}
    for name, entry in MANIFEST.items():
        robot = load_robot(ROOT / entry["source"])
        reason = ikm.ik_reason(robot)
        if name in expected:
            assert reason is None, (name, reason)
            assert entry["functions"]["ik"]["wrist_free_joint"] == expected[name]
            assert ikm.free_joint(robot) == expected[name]
        else:
            assert "ik" not in entry["functions"]
            assert robot.n != 6 or "UR-class arm where" in str(reason), (name, reason)
            assert robot.n != 7 or "S-R-S 7-joint arm" in str(reason), (name, reason)


def test_the_panda_takes_q7_as_its_free_parameter() -> None:
    """The Panda is not S-R-S (its elbow is offset) but gets ik(T, q7), and every branch at
    a sweep of q7 values reproduces T."""
    from generated.python import panda_numpy as panda

    panda_robot = load_robot(ROOT / "robots" / "panda.yaml")
    assert ikm.ik_reason(panda_robot) is None
    assert MANIFEST["panda"]["functions"]["ik"]["free_parameter"] == 6
    q = np.array([[0.4, 0.7, -0.3, -1.2, 0.5, 1.9, -0.2]])
    q7 = np.linspace(-0.4, 0.1, 11)[:, None]  # reachable about the original q7 = -0.2
    solutions, status, count = panda.ik(np.repeat(panda.fk(q), len(q7), axis=0), q7)
    reachable = status != -3
    assert (count == (status >= 0).sum(axis=1)).all() and reachable.any(axis=1).all()
    for k in range(8):
        rows = reachable[:, k]
        assert np.allclose(panda.fk(solutions[rows, k]), panda.fk(q), atol=1e-10)
        assert np.allclose(solutions[rows, k, 6], q7[rows, 0])


def test_arm_angle_ik_keeps_the_elbow_turning_with_psi() -> None:
    """ik(T, psi) of the iiwa14 over a sweep of psi: every valid branch reproduces T, and
    arm_angle of each returned configuration is psi again (the parameter means the same
    going in and coming out)."""
    from generated.python import iiwa14_numpy as iiwa

    q = np.array([[0.4, 0.7, -0.3, -1.2, 0.5, 0.9, -0.2]])
    T = iiwa.fk(q)
    psi = np.linspace(-3.0, 3.0, 25)[:, None]
    solutions, status, ranges, count = iiwa.ik(np.repeat(T, len(psi), axis=0), psi)
    valid = status == 0
    assert valid.any(axis=1).all() and (count == valid.sum(axis=1)).all()
    for k in range(8):
        rows = valid[:, k]
        assert np.allclose(iiwa.fk(solutions[rows, k]), T, atol=1e-10)
        assert np.allclose(iiwa.arm_angle(solutions[rows, k])[:, 0], psi[rows, 0], atol=1e-9)
        inside = (ranges[rows, k, 0] <= psi[rows, 0]) & (psi[rows, 0] <= ranges[rows, k, 1])
        assert inside.all()


def test_jaco6_is_told_which_condition_fails() -> None:
    reason = ikm.ik_reason(load_robot(ROOT / "robots" / "jaco6.yaml"))
    assert reason is not None
    assert "UR-class arm where alpha1, alpha4 and alpha5 are +-pi/2" in reason
    assert "SCARA where its joints are R R P R" in reason


def test_scara_two_branches_and_a_tilted_pose_is_out_of_reach() -> None:
    q = np.array([[0.3, -0.8, 0.1, 1.2]])
    T = scara.fk(q)
    solutions, status, count = scara.ik(T)
    assert solutions.shape == (1, 2, 4) and int(count[0]) == 2
    assert np.allclose(scara.fk(solutions[0]), np.repeat(T, 2, axis=0), atol=1e-12)
    tilt = 1e-3  # rad about x: no SCARA configuration has this orientation
    c, s = np.cos(tilt), np.sin(tilt)
    tilted = T.copy()
    tilted[0, :3, :3] = tilted[0, :3, :3] @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    _, status, count = scara.ik(tilted)
    assert int(count[0]) == 0 and (status == -3).all()


def test_the_vendors_ur5_urdf_gets_the_closed_form(tmp_path: Path) -> None:
    """example-robot-data's ur5_robot.urdf as shipped (modified DH after import, regrouped
    as standard DH for the UR-class solver): every reachable branch reproduces the pose and
    ik_nearest returns the configuration it came from."""
    urdf = example_robot_data("ur_description/urdf/ur5_robot.urdf")
    out = tmp_path / "gen"
    command = [sys.executable, "-m", "derive", "generate", str(urdf), "--out", str(out), "-q"]
    command += ["--only", "fk,ik,ik_nearest"]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    entry = json.loads((out / "manifest.json").read_text("utf-8"))["ur5"]
    assert entry["functions"]["ik"]["wrist_free_joint"] == 5
    module = load_module(out / "python" / "ur5_numpy.py")
    rng = np.random.default_rng(2)
    q = rng.uniform(module.LOWER, module.UPPER, (200, 6))
    T = module.fk(q)
    solutions, status, count = module.ik(T)
    assert (count >= 2).all()
    for k in range(solutions.shape[1]):
        reachable = status[:, k] != -3
        error = np.abs(module.fk(solutions[:, k]) - T).max(axis=(1, 2))
        assert error[reachable].max() < 1e-10
    nearest, found = module.ik_nearest(T, q)
    assert (found == 0).all() and np.abs(nearest - q).max() < 1e-8


def test_the_vendors_panda_urdf_gets_q7_as_its_free_parameter(tmp_path: Path) -> None:
    """example-robot-data's panda.urdf to panda_hand_tcp as shipped (its DH after import
    has pi offsets on four joints): the q7 closed form, and the harness on it (numpy and C
    double), the shoulder singularity included."""
    urdf = example_robot_data("panda_description/urdf/panda.urdf")
    out = tmp_path / "gen"
    command = [sys.executable, "-m", "derive", "generate", str(urdf), "--out", str(out), "-q"]
    command += ["--tip", "panda_hand_tcp", "--only", "fk,ik,ik_nearest"]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    entry = json.loads((out / "manifest.json").read_text("utf-8"))["panda"]
    assert entry["functions"]["ik"]["free_parameter"] == 6
    verify = [*VERIFY, "--generated", str(out), "--samples", "200"]
    checked = subprocess.run(
        [*verify, "--backends", "c-double,numpy"], cwd=ROOT, capture_output=True, text=True
    )
    assert checked.returncode == 0, checked.stdout[-3000:] + checked.stderr
    assert "q2 = 0: keeps q1, = q" in checked.stdout


def test_the_ur_class_within_limits_of_one_turn(tmp_path: Path) -> None:
    """Joints limited to [-pi, pi] (a URDF's continuous joints: example-robot-data's UR3):
    th1 and th2 as one atan2 each and th4 brought into (-pi, pi], so that every branch lands
    inside the window (th4 = th234 - th2 - th3 had reached 4 pi away)."""
    out = generate_ur5_one_turn(tmp_path, "ur5_one_turn", "fk,ik,ik_nearest")
    module = load_module(out / "python" / "ur5_one_turn_numpy.py")
    q = np.random.default_rng(4).uniform(module.LOWER, module.UPPER, (500, 6))
    T = module.fk(q)
    solutions, status, _ = module.ik(T)
    found = np.abs(solutions - q[:, None, :]).max(axis=2) < 1e-8
    assert (found & (status >= 0)).any(axis=1).all()
    nearest, ok = module.ik_nearest(T, q)
    assert (ok == 0).all() and np.abs(nearest - q).max() < 1e-8
    # the harness in float: over [-pi, pi] its 10,000 poses include one with q5 within float's
    # wrist band of pi, flagged singular (status 1), which must not count as a miss
    checked = subprocess.run(
        [*VERIFY, "--generated", str(out), "--samples", "2000", "--backends", "c-float"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert checked.returncode == 0, checked.stdout[-3000:] + checked.stderr
