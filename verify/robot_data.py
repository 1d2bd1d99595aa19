"""Reads robot files numerically, independently of derive/ (its own expression evaluator)."""

from __future__ import annotations

import ast
import math
import re
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from verify.exact_numbers import Rounding

_DEG = re.compile(r"(\d(?:[\d.]*)(?:[eE][+-]?\d+)?|pi|\))\s*deg\b")


def evaluate(value: object) -> float:
    """A robot-file scalar as a float: numbers, or text such as 'pi/2' or '-90deg'."""
    if isinstance(value, bool):
        raise ValueError("boolean")
    if isinstance(value, int | float):
        return float(value)
    if not isinstance(value, str):
        raise ValueError(f"not a number: {value!r}")
    text = _DEG.sub(r"\1*(pi/180)", value)
    return _eval_node(ast.parse(text, mode="eval").body)


def _eval_node(node: ast.AST) -> float:
    if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
        return float(node.value)
    if isinstance(node, ast.Name) and node.id == "pi":
        return math.pi
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        operand = _eval_node(node.operand)
        return -operand if isinstance(node.op, ast.USub) else operand
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add | ast.Sub | ast.Mult | ast.Div):
        left, right = _eval_node(node.left), _eval_node(node.right)
        match node.op:
            case ast.Add():
                return left + right
            case ast.Sub():
                return left - right
            case ast.Mult():
                return left * right
        return left / right
    raise ValueError(f"unsupported expression element {ast.dump(node)}")


@dataclass(frozen=True)
class NumericRobot:
    """DH table, placements and inertial data as floats; prismatic[i] is True for a prismatic
    joint i.

    Dynamics: link i's body (mass[i], com[i] in link frame i, inertia[i] about the COM in
    link-frame axes, the full symmetric 3x3 built from the file's [xx, yy, zz, xy, xz, yz])
    is rigidly attached to DH frame i. gravity is the gravitational acceleration in the world
    frame (the frame of the base transform's parent). motor_inertia, viscous and coulomb are
    per joint (viscous and coulomb are 0 when the file omits them).
    """

    name: str
    modified: bool
    a: np.ndarray
    alpha: np.ndarray
    d: np.ndarray
    theta: np.ndarray
    prismatic: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    base: np.ndarray
    tool: np.ndarray
    gravity: np.ndarray
    mass: np.ndarray
    com: np.ndarray
    inertia: np.ndarray
    motor_inertia: np.ndarray
    viscous: np.ndarray
    coulomb: np.ndarray
    # a URDF's joints (verify.urdf_data) instead of the DH table (then a, alpha, d, theta are
    # NaN): link i's frame is origin[i] * motion about/along axis[i] in link i-1's frame
    joints: JointPlacements | None = None
    # named frames: {name: (link k, placement in frame k of frames())}, k = 1..n
    frames: dict[str, tuple[int, np.ndarray]] = field(default_factory=dict)
    # a tree (Khalil-Kleinfinger): the index of the link each link hangs from, -1 the base,
    # and each row's turn gamma about and shift b along that link's z before Rx(alpha);
    # None: a serial chain, gamma = b = 0
    parent: np.ndarray | None = None
    gamma: np.ndarray | None = None
    b: np.ndarray | None = None

    @property
    def n(self) -> int:
        return len(self.prismatic)

    @property
    def parents(self) -> np.ndarray:
        """parent, or i - 1 for every link of a chain."""
        return np.arange(self.n) - 1 if self.parent is None else self.parent

    def ancestors(self, link: int) -> list[int]:
        """The links from `link` (0-based, itself included) down to the base."""
        out = []
        while link >= 0:
            out.append(link)
            link = int(self.parents[link])
        return out

    def framed(self, name: str) -> NumericRobot:
        """The chain up to a named frame's link with the frame as its tool (its fk and
        Jacobians are the frame's)."""
        k, placement = self.frames[name]
        per_joint = {
            f.name: getattr(self, f.name)[:k]
            for f in fields(self)
            if f.name not in ("name", "modified", "base", "tool", "gravity", "joints", "frames")
            and getattr(self, f.name) is not None
        }
        joints = None
        if self.joints is not None:
            joints = JointPlacements(self.joints.origin[:k], self.joints.axis[:k])
        return replace(self, **per_joint, tool=placement, joints=joints, frames={})


@dataclass(frozen=True)
class JointPlacements:
    """General joints: the fixed transform (n, 4, 4) from link i-1's frame to joint i's frame
    at q = 0, and the unit joint axis (n, 3) in joint i's frame (= link i's frame)."""

    origin: np.ndarray
    axis: np.ndarray


def placement_matrix(
    spec: dict[str, list[object]] | None, snap: Rounding | None = None
) -> np.ndarray:
    """4x4 transform: translation xyz, rotation Rz(yaw) Ry(pitch) Rx(roll)."""
    spec = spec or {}
    snap = snap or Rounding()
    x, y, z = (snap.length_of(evaluate(v)) for v in spec.get("xyz", [0, 0, 0]))
    roll, pitch, yaw = (snap.angle_of(evaluate(v)) for v in spec.get("rpy", [0, 0, 0]))
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(roll, pitch, yaw)
    T[:3, 3] = (x, y, z)
    return T


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def inertia_matrix(
    values: list[object], snap: Rounding | None = None, mass: float = 0.0
) -> np.ndarray:
    """The symmetric 3x3 inertia tensor from a robot file's [xx, yy, zz, xy, xz, yz] of a
    link of `mass`."""
    snap = snap or Rounding()
    xx, yy, zz, xy, xz, yz = snap.inertia_of([evaluate(v) for v in values], mass)
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def read_robot(path: str | Path, snap: Rounding | None = None) -> NumericRobot:
    """Parse a robot YAML file (assumed valid: the generator has validated it), its geometry's
    numbers taken as exact values by the rule `snap` (default: as written)."""
    snap = snap or Rounding()
    data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    links = data["links"]
    rule = {
        "a": snap.length_of,
        "d": snap.length_of,
        "alpha": snap.angle_of,
        "theta": snap.angle_of,
    }
    column = {
        key: np.array([rule[key](evaluate(link[key])) for link in links])
        for key in ("a", "alpha", "d", "theta")
    }
    parent, gamma, b = _tree(links, snap)
    return NumericRobot(
        name=data["name"],
        modified=data["convention"] == "modified",
        prismatic=np.array([link["joint"] == "prismatic" for link in links]),
        lower=np.array([evaluate(_limits(link)[0]) for link in links]),
        upper=np.array([evaluate(_limits(link)[1]) for link in links]),
        base=placement_matrix(data.get("base"), snap),
        tool=placement_matrix(data.get("tool"), snap),
        gravity=np.array([evaluate(v) for v in data["gravity"]]),
        mass=np.array([evaluate(link["mass"]) for link in links]),
        com=np.array(
            [[snap.length_of(evaluate(v)) for v in link["com"]] for link in links]
        ).reshape(-1, 3),
        inertia=np.array(
            [inertia_matrix(link["inertia"], snap, evaluate(link["mass"])) for link in links]
        ).reshape(-1, 3, 3),
        motor_inertia=np.array([evaluate(link["motor_inertia"]) for link in links]),
        viscous=np.array([evaluate(link.get("viscous", 0)) for link in links]),
        coulomb=np.array([evaluate(link.get("coulomb", 0)) for link in links]),
        a=column["a"],
        alpha=column["alpha"],
        d=column["d"],
        theta=column["theta"],
        frames={
            name: (int(frame["link"]), placement_matrix(frame, snap))
            for name, frame in (data.get("frames") or {}).items()
        },
        parent=parent,
        gamma=gamma,
        b=b,
    )


def _tree(
    links: list[dict[str, Any]], snap: Rounding
) -> tuple[np.ndarray | None, np.ndarray | None, np.ndarray | None]:
    """A tree's parent, gamma and b (a file's `parent` k is link k, 0 the base); None for a
    chain."""
    if not any(key in link for link in links for key in ("parent", "gamma", "b")):
        return None, None, None
    return (
        np.array([int(link.get("parent", i)) - 1 for i, link in enumerate(links)]),
        np.array([snap.angle_of(evaluate(link.get("gamma", 0))) for link in links]),
        np.array([snap.length_of(evaluate(link.get("b", 0))) for link in links]),
    )


def _limits(link: dict[str, Any]) -> list[Any]:
    """A link's [lower, upper]: a continuous joint turns freely over [-pi, pi]."""
    return ["-pi", "pi"] if link.get("continuous") else list(link["limits"])
