"""A URDF read directly into the numeric reference (verify.reference with general joints),
independently of derive/model/urdf.py's conversion to DH: each link frame is the parent's
times the joint's <origin> times the motion about/along its <axis>; fixed joints fold their
child's inertial into the moving link before them, as do the subtrees off the chain (their
moving joints at the frozen values the manifest records); fk ends at the chain's tip."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from verify.exact_numbers import Rounding
from verify.robot_data import JointPlacements, NumericRobot, rpy_matrix

GRAVITY = np.array([0.0, 0.0, -9.81])  # derive/model/urdf.py's default: a URDF names none


def _floats(element: ET.Element | None, attr: str, default: str) -> np.ndarray:
    text = default if element is None else element.get(attr, default)
    return np.array([float(v) for v in text.split()])


def _origin(element: ET.Element, snap: Rounding) -> np.ndarray:
    origin = element.find("origin")
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(*(snap.angle_of(v) for v in _floats(origin, "rpy", "0 0 0")))
    T[:3, 3] = [snap.length_of(v) for v in _floats(origin, "xyz", "0 0 0")]
    return T


def _axis(joint: ET.Element, snap: Rounding) -> np.ndarray:
    """A joint's unit axis."""
    axis = _floats(joint.find("axis"), "xyz", "1 0 0")
    axis = np.array([snap.direction_of(v) for v in axis / np.linalg.norm(axis)])
    return axis / np.linalg.norm(axis)


# a revolute's limits beyond +-1e6 rad both ways mean none (SDF writes +-1e16)
FREE_TURNS = 1e6


def _turns_freely(joint: ET.Element) -> bool:
    """A continuous joint, or a revolute whose <limit> gives no range: lower and upper absent
    or both 0 (urdfdom's defaults) or both beyond FREE_TURNS."""
    if joint.get("type") == "continuous":
        return True
    limit = joint.find("limit")
    if joint.get("type") != "revolute" or limit is None:
        return False
    lower, upper = float(limit.get("lower", "0")), float(limit.get("upper", "0"))
    return (lower == upper == 0) or (lower <= -FREE_TURNS and upper >= FREE_TURNS)


def _body(link: ET.Element, T: np.ndarray, snap: Rounding) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, first moment m c and inertia about the frame origin, in the frame where the
    link's frame is T."""
    inertial = link.find("inertial")
    if inertial is None:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    mass_element = inertial.find("mass")
    mass = float(mass_element.get("value", "0")) if mass_element is not None else 0.0
    values = inertial.find("inertia")

    def get(key: str) -> float:
        return float(values.get(key, "0")) if values is not None else 0.0

    names = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
    xx, yy, zz, xy, xz, yz = snap.inertia_of([get(k) for k in names], mass)
    I_com = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    frame = T @ _origin(inertial, snap)
    R, c = frame[:3, :3], frame[:3, 3]
    about_origin = R @ I_com @ R.T + mass * (c @ c * np.eye(3) - np.outer(c, c))
    return mass, mass * c, about_origin


def _motion(joint: ET.Element, value: float, snap: Rounding) -> np.ndarray:
    """A joint's motion by `value` about or along its unit axis (Rodrigues)."""
    T = np.eye(4)
    if joint.get("type") == "fixed":
        return T
    axis = _axis(joint, snap)
    if joint.get("type") == "prismatic":
        T[:3, 3] = axis * value
        return T
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    T[:3, :3] = np.eye(3) + math.sin(value) * K + (1 - math.cos(value)) * K @ K
    return T


def read_urdf(
    path: str | Path,
    tip: str | None = None,
    frozen: dict[str, float] | None = None,
    frames: dict[str, str] | None = None,
    snap: Rounding | None = None,
    tree: bool = False,
) -> NumericRobot:
    """The chain from the root link to `tip` (default: the one chain, without branches),
    the joints off it at their `frozen` values, and the named `frames` ({name: URDF link})
    (assumed valid: the generator has validated the file and recorded all three), the
    file's numbers taken as exact values by the rule `snap` (default: as written). With
    `tree`, every moving joint instead, depth first in the file's order, each hanging from
    the last moving joint above it; `tip` is then the last one's link."""
    snap = snap or Rounding()
    root = ET.parse(path).getroot()
    links = {link.get("name"): link for link in root.findall("link")}
    by_child = {j.find("child").get("link"): j for j in root.findall("joint")}  # type: ignore[union-attr]
    below: dict[str | None, list[ET.Element]] = {}
    for j in root.findall("joint"):
        below.setdefault(j.find("parent").get("link"), []).append(j)  # type: ignore[union-attr]
    start = next(name for name in links if name not in by_child)
    if tip is None:  # a serial chain: follow the one child joint of each link
        tip = start
        while tip in below:
            (only,) = below[tip]
            tip = only.find("child").get("link")  # type: ignore[union-attr]
    path_joints: list[ET.Element] = []
    link_name: str | None = tip
    while link_name != start:
        joint = by_child[link_name]
        path_joints.insert(0, joint)
        link_name = joint.find("parent").get("link")  # type: ignore[union-attr]
    if tree:  # every joint, depth first (a joint before the joints below its child link)
        path_joints = []
        stack = list(reversed(below.get(start, [])))
        while stack:
            joint = stack.pop()
            path_joints.append(joint)
            stack += reversed(below.get(joint.find("child").get("link"), []))  # type: ignore[union-attr]
    on_path = {id(j) for j in path_joints}
    values = frozen or {}

    def lumped(name: str | None, T: np.ndarray) -> list[object]:
        """The link's body and its subtrees off the chain, in the frame where it is at T."""
        total: list[object] = list(_body(links[name], T, snap))
        for joint in below.get(name, []):
            if id(joint) not in on_path:
                child_T = (
                    T
                    @ _origin(joint, snap)
                    @ _motion(joint, values.get(joint.get("name", ""), 0.0), snap)
                )
                part = lumped(joint.find("child").get("link"), child_T)  # type: ignore[union-attr]
                total = [a + b for a, b in zip(total, part, strict=True)]  # type: ignore[operator]
        return total

    origins, axes, kinds, lower, upper, viscous, coulomb = [], [], [], [], [], [], []
    bodies: list[list[object]] = []  # per moving link: mass, m c, inertia about the origin
    parents: list[int] = []  # the moving joint each hangs from (-1: the root), for a tree
    # each link reached: (the moving joint that carries it, its pose in that joint's frame)
    carried: dict[str | None, tuple[int, np.ndarray]] = {start: (-1, np.eye(4))}
    offset = np.eye(4)
    for joint in path_joints:
        current = joint.find("child").get("link")  # type: ignore[union-attr]
        if tree:
            holder, offset = carried[joint.find("parent").get("link")]  # type: ignore[union-attr]
        placement = offset @ _origin(joint, snap)
        name = joint.get("name", "")
        if joint.get("type") == "fixed" or name in values:
            # a joint of the chain that is frozen (a mimic following its frozen master)
            offset = placement @ _motion(joint, values.get(name, 0.0), snap)
            if tree:
                carried[current] = (holder, offset)
                if holder >= 0:
                    for k, part in enumerate(_body(links[current], offset, snap)):
                        bodies[holder][k] = bodies[holder][k] + part  # type: ignore[operator]
            elif bodies:
                for k, part in enumerate(lumped(current, offset)):
                    bodies[-1][k] = bodies[-1][k] + part  # type: ignore[operator]
            continue
        if tree:
            parents.append(holder)
            carried[current] = (len(parents) - 1, np.eye(4))
        axis = _axis(joint, snap)
        limit = joint.find("limit")
        dynamics = joint.find("dynamics")
        continuous = _turns_freely(joint)
        origins.append(placement)
        axes.append(axis)
        kinds.append(joint.get("type") == "prismatic")
        lower.append(-math.pi if continuous else float(limit.get("lower")))  # type: ignore[union-attr, arg-type]
        upper.append(math.pi if continuous else float(limit.get("upper")))  # type: ignore[union-attr, arg-type]
        viscous.append(float(dynamics.get("damping", "0")) if dynamics is not None else 0.0)
        coulomb.append(float(dynamics.get("friction", "0")) if dynamics is not None else 0.0)
        bodies.append(
            list(_body(links[current], np.eye(4), snap)) if tree else lumped(current, np.eye(4))
        )
        offset = np.eye(4)
    if tree:
        offset = np.eye(4)  # the tool: the last moving joint's own link
    mass = np.array([float(b[0]) for b in bodies])  # type: ignore[arg-type]
    first = np.array([b[1] for b in bodies])
    com = np.where(mass[:, None] > 0, first / np.where(mass > 0, mass, 1.0)[:, None], 0.0)
    inertia = np.array(
        [
            np.asarray(b[2]) - m * (c @ c * np.eye(3) - np.outer(c, c))
            for b, m, c in zip(bodies, mass, com, strict=True)
        ]
    )
    n = len(origins)
    nan = np.full(n, np.nan)
    moving = [j for j in path_joints if j.get("type") != "fixed" and j.get("name") not in values]
    named = {}
    for name, link in (frames or {}).items():
        # the link's pose in the frame of the last chain joint that moves it
        route: list[ET.Element] = []
        above: str | None = link
        while above != start and by_child[above] not in moving:
            route.insert(0, by_child[above])
            above = by_child[above].find("parent").get("link")  # type: ignore[union-attr]
        pose = np.eye(4)
        for joint in route:
            pose = (
                pose
                @ _origin(joint, snap)
                @ _motion(joint, values.get(joint.get("name", ""), 0.0), snap)
            )
        k = moving.index(by_child[above]) + 1 if above != start else 0
        named[name] = (k, pose)
    return NumericRobot(
        name=root.get("name", ""),
        modified=True,
        a=nan,
        alpha=nan,
        d=nan,
        theta=nan,
        prismatic=np.array(kinds),
        lower=np.array(lower),
        upper=np.array(upper),
        base=np.eye(4),
        tool=offset,
        gravity=GRAVITY,
        mass=mass,
        com=com,
        inertia=inertia,
        motor_inertia=np.zeros(n),
        viscous=np.array(viscous),
        coulomb=np.array(coulomb),
        joints=JointPlacements(np.array(origins), np.array(axes)),
        frames=named,
        parent=np.array(parents) if tree else None,
    )
