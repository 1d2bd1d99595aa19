"""The robot file as a Pinocchio model description: per DH link a joint about z with its
placement in the parent joint's frame (the joint before it, or a tree's parent), the link's
inertia in its DH frame, and the tool."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from verify.robot_data import NumericRobot


def _rz(angle: float) -> np.ndarray:
    """Homogeneous rotation about z."""
    c, s = math.cos(angle), math.sin(angle)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def _rx(angle: float) -> np.ndarray:
    """Homogeneous rotation about x."""
    c, s = math.cos(angle), math.sin(angle)
    T = np.eye(4)
    T[1:3, 1:3] = [[c, -s], [s, c]]
    return T


def _translation(x: float, y: float, z: float) -> np.ndarray:
    """Homogeneous translation."""
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


@dataclass(frozen=True)
class JointSpec:
    """One Pinocchio joint: its placement in the parent joint's frame (4x4) and the placement
    of the link's DH frame, where its inertia is given, in this joint's frame."""

    prismatic: bool
    placement: np.ndarray
    body: np.ndarray
    parent: int = -1  # the joint this one hangs from (-1 the base; i - 1 in a chain)


def split_link(robot: NumericRobot, i: int) -> tuple[np.ndarray, np.ndarray]:
    """(P, L) with T(i-1,i)(q) = P * motion(q) about/along z * L, for a Pinocchio joint."""
    a, alpha, d, theta = robot.a[i], robot.alpha[i], robot.d[i], robot.theta[i]
    if robot.modified:  # Rx(alpha) Tx(a) Rz(theta + q) Tz(d): Rz(q) and Tz(d) commute
        row = _rx(alpha) @ _translation(a, 0, 0) @ _rz(theta) @ _translation(0, 0, d)
        if robot.gamma is not None and robot.b is not None:  # a tree's Rz(gamma) Tz(b) first
            row = _rz(robot.gamma[i]) @ _translation(0, 0, robot.b[i]) @ row
        return row, np.eye(4)
    if robot.prismatic[i]:  # Rz(theta) Tz(d + q) Tx(a) Rx(alpha)
        return _rz(theta) @ _translation(0, 0, d), _translation(a, 0, 0) @ _rx(alpha)
    return np.eye(4), _rz(theta) @ _translation(0, 0, d) @ _translation(a, 0, 0) @ _rx(alpha)


def joints(robot: NumericRobot) -> tuple[list[JointSpec], np.ndarray]:
    """The joints of the Pinocchio model and the tool frame's placement in the last joint."""
    specs: list[JointSpec] = []
    for i, parent in enumerate(int(p) for p in robot.parents):
        before, after = split_link(robot, i)
        previous = robot.base if parent < 0 else specs[parent].body
        specs.append(JointSpec(bool(robot.prismatic[i]), previous @ before, after, parent))
    return specs, specs[-1].body @ robot.tool


def _se3_text(T: np.ndarray) -> str:
    """Rotation row-major then translation, as the C++ reader expects."""
    return " ".join(f"{v:.17g}" for v in (*T[:3, :3].reshape(-1), *T[:3, 3]))


def model_text(robot: NumericRobot) -> str:
    """The model file read by bench/cpp/pinocchio_bench.cpp (a serial chain)."""
    specs, tool = joints(robot)
    if any(spec.parent != i - 1 for i, spec in enumerate(specs)):
        raise ValueError(f"{robot.name}: the Pinocchio benchmark's model file is for chains")
    lines = [f"{robot.n} " + " ".join(f"{g:.17g}" for g in robot.gravity)]
    for i, spec in enumerate(specs):
        inertia = " ".join(f"{v:.17g}" for v in robot.inertia[i].reshape(-1))
        com = " ".join(f"{v:.17g}" for v in robot.com[i])
        lines.append(
            f"{int(spec.prismatic)} {_se3_text(spec.placement)} {robot.mass[i]:.17g} {com} "
            f"{inertia} {_se3_text(spec.body)} {robot.motor_inertia[i]:.17g}"
        )
    lines.append(_se3_text(tool))
    return "\n".join(lines) + "\n"


def write_model(path: Path, robot: NumericRobot) -> Path:
    """Write the model file for a robot."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(model_text(robot), encoding="utf-8")
    return path
