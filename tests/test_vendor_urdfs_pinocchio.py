"""Vendor URDFs as shipped (example-robot-data) against Pinocchio built from the same file,
a second opinion written apart from dhgen: fk of the tip and of every named frame, the
Jacobian, A, G, tau and qdd of the generated numpy code. URDF damping and friction are
dhgen's viscous and Coulomb friction (docs/robot-file.md), which Pinocchio's RNEA and ABA
leave out, so they are added to its torques."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

import numpy as np
import pinocchio
import pytest

from derive import pipeline
from derive.model.urdf import load_urdf
from tests.conftest import example_robot_data
from verify.backends import load_module

# both models are exact; double rounding through a chain of 6-7 links stays near 1e-14 of
# the largest entry, the issue's 1e-9 leaves room for the URDFs' 7-digit inputs and their
# snapped forms (derive/model/urdf.py snaps rpy within 1e-12 rad of a multiple of 15 deg)
AGREEMENT = 1e-9
FUNCTIONS = ("fk", "jacobian0", "mass_matrix", "gravity", "inverse_dynamics", "forward_dynamics")


def _generated(path: Path, tip: str | None, frames: list[str] | None, out: Path) -> ModuleType:
    robot = load_urdf(path, tip, None, frames)
    pipeline.generate(robot, FUNCTIONS, targets=["numpy"]).write(out)
    return load_module(out / "python" / f"{robot.name}_numpy.py")


def _close(
    actual: np.ndarray, expected: np.ndarray, what: str, tolerance: float = AGREEMENT
) -> None:
    scale = max(1.0, float(np.abs(expected).max()))
    error = float(np.abs(actual - expected).max()) / scale
    assert error <= tolerance, f"{what}: {error:.2e}"


class _Pinocchio:
    """Pinocchio's model of the file with the joints off the chain locked at 0."""

    def __init__(self, path: Path, chain_joints: int) -> None:
        full = pinocchio.buildModelFromUrdf(str(path))
        names = list(full.names)[1:]
        off = [full.getJointId(name) for name in names[chain_joints:]]
        self.model = (
            pinocchio.buildReducedModel(full, off, pinocchio.neutral(full)) if off else full
        )
        self.data = self.model.createData()
        assert self.model.nv == chain_joints
        self.damping = np.array(self.model.damping)
        self.friction = np.array(self.model.friction)

    def config(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio's configuration of joint angles q: a continuous joint's is (cos, sin)."""
        out: list[float] = []
        for joint, angle in zip(list(self.model.joints)[1:], q, strict=True):
            out += [np.cos(angle), np.sin(angle)] if joint.nq == 2 else [angle]
        return np.array(out)

    def friction_torque(self, qd: np.ndarray) -> np.ndarray:
        return self.damping * qd + self.friction * np.sign(qd)

    def frame(self, link: str, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A link's world pose and its geometric Jacobian [v; w] in world axes."""
        fid = self.model.getFrameId(link)
        q = self.config(q)
        pinocchio.framesForwardKinematics(self.model, self.data, q)
        pose = self.data.oMf[fid].homogeneous
        J = pinocchio.computeFrameJacobian(
            self.model, self.data, q, fid, pinocchio.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return pose, J


@pytest.mark.parametrize(
    ("relative", "tip", "frames", "joints"),
    [
        ("ur_description/urdf/ur5_robot.urdf", None, None, 6),
        ("panda_description/urdf/panda.urdf", "panda_hand_tcp", ["panda_link8", "panda_hand"], 7),
        # as shipped: the fingers modelled, a tree (each finger hangs from the hand)
        ("panda_description/urdf/panda.urdf", None, ["panda_hand_tcp", "panda_leftfinger"], 9),
        # general twists, three continuous joints, pi/2 written as 1.57079632679
        ("kinova_description/robots/kinova.urdf", None, None, 6),
    ],
)
def test_generated_code_agrees_with_pinocchio(
    relative: str, tip: str | None, frames: list[str] | None, joints: int, tmp_path: Path
) -> None:
    path = example_robot_data(relative)
    robot = load_urdf(path, tip, None, frames)
    assert robot.urdf is not None
    named = dict(robot.urdf.frames)
    if frames is None and "ur5" in relative:  # the UR5's fixed leaves on its last link
        assert sorted(named.values()) == ["ee_link", "tool0"]
    module = _generated(path, tip, frames, tmp_path)
    pin = _Pinocchio(path, joints)
    # Pinocchio reads the numbers as written, dhgen models the snapped ones (the manifest's
    # largest change of A and G, relative): A^-1 tau moves by up to cond(A) times that
    snapped = robot.snapped
    change = max(snapped.mass_matrix, snapped.gravity) if snapped is not None else 0.0
    rng = np.random.default_rng(5)
    count = 20
    q = rng.uniform(module.LOWER, module.UPPER, (count, joints))
    qd = rng.uniform(-1.0, 1.0, (count, joints))
    qdd = rng.uniform(-1.0, 1.0, (count, joints))
    T = module.fk(q)
    J = module.jacobian0(q)
    A = module.mass_matrix(q)
    G = module.gravity(q)
    tau = module.inverse_dynamics(q, qd, qdd)
    qdd_back = module.forward_dynamics(q, qd, tau)
    qdd_ours = qdd_back[0] if isinstance(qdd_back, tuple) else qdd_back
    for i in range(count):
        pose, jacobian = pin.frame(robot.urdf.tip, q[i])
        _close(T[i], pose, "fk")
        _close(J[i], jacobian, "jacobian0")
        for name, link in named.items():
            pose, jacobian = pin.frame(link, q[i])
            _close(getattr(module, f"fk_{name}")(q[i : i + 1])[0], pose, f"fk_{name}")
            _close(getattr(module, f"jacobian0_{name}")(q[i : i + 1])[0], jacobian, f"J {name}")
        config = pin.config(q[i])
        _close(A[i], pinocchio.crba(pin.model, pin.data, config), "mass_matrix")
        gravity = pinocchio.computeGeneralizedGravity(pin.model, pin.data, config)
        _close(G[i], gravity, "gravity")
        expected = pinocchio.rnea(pin.model, pin.data, config, qd[i], qdd[i])
        _close(tau[i], expected + pin.friction_torque(qd[i]), "inverse_dynamics")
        _close(qdd_ours[i], qdd[i], "forward_dynamics(inverse_dynamics)")
        applied = tau[i] - pin.friction_torque(qd[i])
        accelerations = pinocchio.aba(pin.model, pin.data, config, qd[i], applied)
        conditioned = AGREEMENT + float(np.linalg.cond(A[i])) * change
        _close(qdd_ours[i], accelerations, "aba", conditioned)


def test_a_tree_of_four_legs_agrees_with_pinocchio(tmp_path: Path) -> None:
    """solo12.urdf as shipped: four legs hang from the fixed base (each root link reaches
    its hip axis with gamma and b), every foot a named frame; fk of the last leg's shank and
    of each foot, their Jacobians, A (zero between legs), G, tau and qdd against Pinocchio.
    Its q order is the file's, which here is urdfdom's too."""
    path = example_robot_data("solo_description/robots/solo12.urdf")
    robot = load_urdf(path)
    assert robot.urdf is not None and robot.urdf.tree
    assert robot.parents == (-1, 0, 1, -1, 3, 4, -1, 6, 7, -1, 9, 10)
    module = _generated(path, None, None, tmp_path)
    pin = _Pinocchio(path, 12)
    assert list(pin.model.names)[1:4] == ["FL_HAA", "FL_HFE", "FL_KFE"]
    rng = np.random.default_rng(7)
    q = rng.uniform(module.LOWER, module.UPPER, (10, 12))
    qd, qdd = rng.uniform(-1.0, 1.0, (10, 12)), rng.uniform(-1.0, 1.0, (10, 12))
    tau = module.inverse_dynamics(q, qd, qdd)
    qdd_back = module.forward_dynamics(q, qd, tau)
    qdd_ours = qdd_back[0] if isinstance(qdd_back, tuple) else qdd_back
    for i in range(len(q)):
        pose, jacobian = pin.frame(robot.urdf.tip, q[i])
        _close(module.fk(q[i]), pose, "fk")
        _close(module.jacobian0(q[i]), jacobian, "jacobian0")
        for name, link in robot.urdf.frames:
            pose, jacobian = pin.frame(link, q[i])
            _close(getattr(module, f"fk_{name}")(q[i]), pose, f"fk_{name}")
            _close(getattr(module, f"jacobian0_{name}")(q[i]), jacobian, f"J {name}")
        A = pinocchio.crba(pin.model, pin.data, q[i])
        _close(module.mass_matrix(q[i]), np.triu(A) + np.triu(A, 1).T, "mass_matrix")
        assert np.all(np.asarray(module.mass_matrix(q[i]))[:3, 3:] == 0)
        gravity = pinocchio.computeGeneralizedGravity(pin.model, pin.data, q[i])
        _close(module.gravity(q[i]), gravity, "gravity")
        expected = pinocchio.rnea(pin.model, pin.data, q[i], qd[i], qdd[i])
        _close(tau[i], expected + pin.friction_torque(qd[i]), "inverse_dynamics")
        _close(qdd_ours[i], qdd[i], "forward_dynamics(inverse_dynamics)")


@pytest.mark.parametrize(
    "relative",
    ["kinova_description/robots/kinova.urdf", "z1_description/urdf/z1.urdf"],
)
def test_the_task_space_model_of_a_general_arm_agrees_with_pinocchio(
    relative: str, tmp_path: Path
) -> None:
    """Kinova's j2s6s200 and Unitree's Z1 as shipped, whose twists are general: their
    gravity and torques both take Newton-Euler's substituted form, and the task-space model
    joins both programs' steps (each name bound once). Lambda = (J A^-1 J^T)^-1 and
    p = Lambda J A^-1 G against Pinocchio's J, A and G of the same file."""
    path = example_robot_data(relative)
    robot = load_urdf(path)
    assert robot.urdf is not None
    pipeline.generate(robot, ["task_space_dynamics"], targets=["numpy"]).write(tmp_path)
    module = load_module(tmp_path / "python" / f"{robot.name}_numpy.py")
    pin = _Pinocchio(path, robot.n)
    rng = np.random.default_rng(7)
    q = rng.uniform(module.LOWER, module.UPPER, (10, robot.n))
    Lambda, _, p, status = module.task_space_dynamics(q, np.zeros_like(q))
    for i in range(len(q)):
        _, J = pin.frame(robot.urdf.tip, q[i])
        A = pinocchio.crba(pin.model, pin.data, pin.config(q[i]))
        G = pinocchio.computeGeneralizedGravity(pin.model, pin.data, pin.config(q[i]))
        expected = np.linalg.inv(J @ np.linalg.solve(A, J.T))
        assert status[i] == module.STATUS["OK"]
        # Lambda inverts J A^-1 J^T: its rounding grows with that matrix's condition number
        scale = float(np.linalg.cond(J @ np.linalg.solve(A, J.T)))
        tolerance = AGREEMENT * max(1.0, scale * 1e-6)
        assert np.abs(Lambda[i] - expected).max() <= tolerance * np.abs(expected).max()
        gravity_force = expected @ J @ np.linalg.solve(A, G)
        assert np.abs(p[i] - gravity_force).max() <= tolerance * max(
            1.0, float(np.abs(gravity_force).max())
        )
    # mid-range, Kinova's arm stands stretched out: J's rows v_x, v_z and w_y are zero, and
    # so are M's, pivots and diagonal alike (0/0 against M_jj); E_SINGULAR with zero Lambda
    mid = (module.LOWER + module.UPPER) / 2
    _, J = pin.frame(robot.urdf.tip, mid)
    if np.linalg.svd(J, compute_uv=False)[-1] < 1e-10:
        Lambda, _, p, status = module.task_space_dynamics(mid[None], np.zeros((1, robot.n)))
        assert status[0] == module.STATUS["E_SINGULAR"] and not Lambda.any()
    else:
        assert "kinova" not in relative
