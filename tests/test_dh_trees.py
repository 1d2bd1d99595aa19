"""Trees in the robot file (Khalil-Kleinfinger: a parent per link, a row's turn gamma and
shift b about the parent's z): the loader's rules, a chain written with parents is the same
chain, and tests/data/robots/tree5.yaml (two arms on a turning torso) against Pinocchio built
from the same table, a second opinion written apart from dhgen and from verify's reference."""

from __future__ import annotations

import math
import re
from pathlib import Path
from types import ModuleType

import numpy as np
import pinocchio
import pytest
import yaml

from derive import pipeline
from derive.errors import RobotFileError
from derive.model.robot import load_robot, parse_robot
from verify.backends import load_module

TREE = Path(__file__).parent / "data" / "robots" / "tree5.yaml"
FUNCTIONS = (
    "fk",
    "fk_pose",
    "jacobian0",
    "link_frames",
    "mass_matrix",
    "gravity",
    "inverse_dynamics",
    "forward_dynamics",
)
# both models are exact; double rounding through three links stays near 1e-15
AGREEMENT = 1e-12


def _data() -> dict[str, object]:
    return yaml.safe_load(TREE.read_text(encoding="utf-8"))


def test_a_tree_has_parents_and_paths() -> None:
    robot = load_robot(TREE)
    assert robot.is_tree
    assert robot.parents == (-1, 0, 1, 0, 3)
    assert robot.path(4) == (0, 3, 4) and robot.path(2) == (0, 1, 2)


def test_a_chain_written_with_parents_is_the_same_chain() -> None:
    data = _data()
    links = data["links"]
    assert isinstance(links, list)
    for i, link in enumerate(links):
        link.pop("gamma", None), link.pop("b", None)
        link["parent"] = i  # the link before it
    chain = parse_robot(data, "chain.yaml")
    assert not chain.is_tree
    assert chain.links == parse_robot(_without_parents(data), "chain.yaml").links


def _without_parents(data: dict[str, object]) -> dict[str, object]:
    links = data["links"]
    assert isinstance(links, list)
    return {**data, "links": [{k: v for k, v in link.items() if k != "parent"} for link in links]}


@pytest.mark.parametrize(
    ("link", "value", "expected"),
    [
        (3, 4, "links[3].parent: expected the number of an earlier link it hangs from (1 to 3)"),
        (3, -1, "or 0 for the base"),
        (3, True, "links[3].parent"),
        (0, 1, "links[0].parent: expected 0, the base"),
    ],
)
def test_a_bad_parent_is_one_clear_line(link: int, value: object, expected: str) -> None:
    data = _data()
    links = data["links"]
    assert isinstance(links, list)
    links[link]["parent"] = value
    with pytest.raises(RobotFileError, match=re.escape(expected)):
        parse_robot(data, "tree.yaml")


def test_a_tree_needs_the_modified_convention() -> None:
    data = {**_data(), "convention": "standard"}
    with pytest.raises(RobotFileError, match=r"links\[3\].parent: expected convention: modified"):
        parse_robot(data, "tree.yaml")


class _Pinocchio:
    """The tree as Pinocchio builds it from the table: joint i at its parent's joint frame
    times Rz(gamma) Tz(b) Rx(alpha) Tx(a) Rz(theta) Tz(d), turning about (revolute) or
    sliding along (prismatic) its own z; the rotor inertia as Pinocchio's armature."""

    def __init__(self, data: dict[str, object]) -> None:
        model = pinocchio.Model()
        links = data["links"]
        assert isinstance(links, list)
        ids = [0]
        for i, link in enumerate(links):
            value = {k: _number(link.get(k, 0)) for k in ("gamma", "b", "alpha", "a", "theta", "d")}
            placement = (
                _rz(value["gamma"])
                * _translation(0, 0, value["b"])
                * _rx(value["alpha"])
                * _translation(value["a"], 0, 0)
                * _rz(value["theta"])
                * _translation(0, 0, value["d"])
            )
            joint = (
                pinocchio.JointModelRZ()
                if link["joint"] == "revolute"
                else pinocchio.JointModelPZ()
            )
            parent = ids[int(link.get("parent", i))]
            ids.append(model.addJoint(parent, joint, placement, f"j{i + 1}"))
            xx, yy, zz, xy, xz, yz = link["inertia"]
            inertia = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]], dtype=float)
            body = pinocchio.Inertia(float(link["mass"]), np.array(link["com"], float), inertia)
            model.appendBodyToJoint(ids[-1], body, pinocchio.SE3.Identity())
        model.armature = np.array([float(link["motor_inertia"]) for link in links])
        model.gravity.linear = np.array(data["gravity"], dtype=float)
        self.model, self.data = model, model.createData()
        self.tool = ids[-1]
        self.viscous = np.array([float(link.get("viscous", 0)) for link in links])
        self.coulomb = np.array([float(link.get("coulomb", 0)) for link in links])
        tool = data["tool"]
        assert isinstance(tool, dict)
        self.tool_offset = _translation(*(float(v) for v in tool["xyz"]))


def _number(value: object) -> float:
    if isinstance(value, str):
        return {"pi/2": math.pi / 2, "-pi/2": -math.pi / 2}[value]
    assert isinstance(value, int | float)
    return float(value)


def _rz(angle: float) -> pinocchio.SE3:
    c, s = math.cos(angle), math.sin(angle)
    return pinocchio.SE3(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]), np.zeros(3))


def _rx(angle: float) -> pinocchio.SE3:
    c, s = math.cos(angle), math.sin(angle)
    return pinocchio.SE3(np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]]), np.zeros(3))


def _translation(x: float, y: float, z: float) -> pinocchio.SE3:
    return pinocchio.SE3(np.eye(3), np.array([x, y, z]))


@pytest.fixture(scope="module")
def generated(tmp_path_factory: pytest.TempPathFactory) -> ModuleType:
    out = tmp_path_factory.mktemp("tree5")
    robot = load_robot(TREE)
    pipeline.generate(robot, FUNCTIONS, targets=["numpy"]).write(out)
    return load_module(out / "python" / "tree5_numpy.py")


def _close(actual: np.ndarray, expected: np.ndarray, what: str) -> None:
    scale = max(1.0, float(np.abs(expected).max()))
    error = float(np.abs(actual - expected).max()) / scale
    assert error <= AGREEMENT, f"{what}: {error:.2e}"


def test_the_tree_agrees_with_pinocchio(generated: ModuleType) -> None:
    """fk and the Jacobian of the tool (on link 5: joints 2 and 3 do not move it), every link
    frame, A (zero between the arms), G, tau with friction, and qdd, at random states."""
    pin = _Pinocchio(_data())
    model, data = pin.model, pin.data
    rng = np.random.default_rng(11)
    for _ in range(20):
        q, qd, qdd = rng.uniform(-1.0, 1.0, 5), rng.uniform(-2, 2, 5), rng.uniform(-3, 3, 5)
        q[2] = abs(q[2]) * 0.25
        pinocchio.forwardKinematics(model, data, q)
        tool = data.oMi[pin.tool] * pin.tool_offset
        _close(np.array(generated.fk(q)).reshape(4, 4), tool.homogeneous, "fk")
        for i in range(5):
            frame = np.array(generated.link_frames(q)).reshape(5, 4, 4)[i]
            _close(frame, data.oMi[i + 1].homogeneous, f"link frame {i + 1}")
        pinocchio.computeJointJacobians(model, data, q)
        J = pinocchio.getFrameJacobian(model, data, pin.tool, pin.tool_offset, pinocchio.WORLD)
        # Pinocchio's WORLD Jacobian gives the velocity of the point at the world origin;
        # moved to the tool point: v_tool = v_origin + w x p_tool
        p = tool.translation
        J_point = J.copy()
        J_point[:3] += np.cross(J[3:].T, p).T
        _close(np.array(generated.jacobian0(q)).reshape(6, 5), J_point, "jacobian0")
        A = pinocchio.crba(model, data, q)
        A = np.triu(A) + np.triu(A, 1).T
        _close(np.array(generated.mass_matrix(q)).reshape(5, 5), A, "mass_matrix")
        assert np.all(A[1:3, 3:] == 0)
        zero = np.zeros(5)
        G = pinocchio.rnea(model, data, q, zero, zero)
        _close(np.array(generated.gravity(q)), G, "gravity")
        friction = pin.viscous * qd + pin.coulomb * np.sign(qd)
        tau = pinocchio.rnea(model, data, q, qd, qdd) + friction
        _close(np.array(generated.inverse_dynamics(q, qd, qdd)), tau, "inverse_dynamics")
        acc, status = generated.forward_dynamics(q, qd, tau)  # (qdd, status code)
        assert int(status) == 0
        _close(np.array(acc), qdd, "forward_dynamics")


def test_info_shows_the_parents(capsys: pytest.CaptureFixture[str]) -> None:
    from derive.cli.main import main

    assert main(["info", str(TREE)]) == 0
    text = capsys.readouterr().out
    assert "the tool on link 5, moved by joints 1, 4, 5" in text
    header = next(line for line in text.splitlines() if line.startswith("joint"))
    assert header.split()[:5] == ["joint", "type", "parent", "gamma", "(deg)"]
    row4 = next(line for line in text.splitlines() if line.startswith("4 "))
    assert row4.split()[:5] == ["4", "revolute", "1", "131.78", "-0.12"]


def test_the_hmi_reads_a_tree(generated: ModuleType) -> None:
    """The page's state for a tree: no manipulability (not generated for a tree), and the
    frames in order (the page draws each link from its parent's, model.parents)."""
    from hmi import kinematics
    from hmi.robots import RobotModel
    from verify.robot_data import read_robot

    numeric = read_robot(TREE)
    model = RobotModel(
        name="tree5",
        description="tree",
        module=generated,
        functions=frozenset(FUNCTIONS),
        nq=5,
        lower=numeric.lower,
        upper=numeric.upper,
        prismatic=numeric.prismatic,
        modified=True,
        base=numeric.base,
        parents=numeric.parents,
        torque_limit=None,
        branches=(),
    )
    q = np.array([0.3, -0.2, 0.1, 0.5, -0.4])
    state = kinematics.state(model, q)
    assert state["manipulability"] is None and state["singularity_factors"] is None
    frames = np.array(state["frames"])
    np.testing.assert_allclose(frames[1:6], np.array(generated.link_frames(q)).reshape(5, 4, 4))
    assert model.parents.tolist() == [-1, 0, 1, 0, 3]
