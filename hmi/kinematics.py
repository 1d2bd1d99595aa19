"""What the page shows for a configuration, and the Cartesian jog, from the generated numpy
functions of one robot (hmi.robots.RobotModel).

Roll-pitch-yaw is the generated fk_pose's: R = Rz(yaw) Ry(pitch) Rx(roll), about fixed axes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from hmi.robots import RobotModel

WORKSPACE_SEED = 560
AXES = ("x", "y", "z", "roll", "pitch", "yaw")


def as_list(array: Any) -> Any:
    """A numpy array (or scalar) as plain JSON-ready Python floats."""
    return np.asarray(array, dtype=float).tolist()


def frames(model: RobotModel, q: np.ndarray) -> np.ndarray:
    """Frame 0 (the base), every DH frame 1..n and the tool frame: batch + (n + 2, 4, 4)."""
    links = np.asarray(model.module.link_frames(q))
    tool = np.asarray(model.module.fk(q))
    base = np.broadcast_to(model.base, (*links.shape[:-3], 1, 4, 4))
    return np.concatenate([base, links, tool[..., None, :, :]], axis=-3)


def state(model: RobotModel, q: np.ndarray) -> dict[str, Any]:
    """Tool pose, frames, manipulability and singularity factors (None where not generated),
    gravity and cond(A) at q."""
    mod = model.module
    pose = np.asarray(mod.fk_pose(q))
    mass = np.asarray(mod.mass_matrix(q))
    factors = (
        as_list(mod.singularity_factors(q)) if "singularity_factors" in model.functions else None
    )
    return {
        "q": as_list(q),
        "T": as_list(mod.fk(q)),
        "position": as_list(pose[:3]),
        "rpy": as_list(pose[3:]),
        "frames": as_list(frames(model, q)),
        # not generated for every robot (a SCARA, a tree): none then
        "manipulability": float(np.asarray(mod.manipulability(q)).reshape(-1)[0])
        if "manipulability" in model.functions
        else None,
        "singularity_factors": factors,
        "gravity": as_list(mod.gravity(q)),
        "cond_A": float(np.linalg.cond(mass)),
    }


@dataclass(frozen=True)
class IkAnswer:
    """The joint vector the arm should take and why: ok False keeps the arm at q_ref."""

    ok: bool
    q: np.ndarray
    status: str
    message: str


def solve(model: RobotModel, T: np.ndarray, q_ref: np.ndarray, branch: int | None) -> IkAnswer:
    """ik_nearest(T, q_ref) (branch None) or ik's branch k; the arm stays at q_ref on failure."""
    mod = model.module
    solutions, status = (np.asarray(a) for a in mod.ik(T)[:2])
    codes = [int(c) for c in status]
    if branch is None:
        q, code = mod.ik_nearest(T, q_ref)
        if int(code) == 0:
            return _accepted(model, np.asarray(q), codes, solutions, "nearest solution")
        if all(c == mod.STATUS["E_UNREACHABLE"] for c in codes):
            return IkAnswer(
                False, q_ref, "E_UNREACHABLE", "target unreachable: out of the arm's reach"
            )
        return IkAnswer(
            False,
            q_ref,
            "E_JOINT_LIMIT",
            "target reachable only outside the joint limits ("
            + _limit_text(model, solutions, codes)
            + ")",
        )
    code = codes[branch]
    name = model.branches[branch]
    row = solutions[branch : branch + 1]
    if code in (0, mod.STATUS["IK_WRIST_SINGULAR"]):
        return _accepted(model, solutions[branch], codes, solutions, f"branch {branch} ({name})")
    if code == mod.STATUS["E_UNREACHABLE"]:
        return IkAnswer(False, q_ref, "E_UNREACHABLE", f"target unreachable on branch {name}")
    return IkAnswer(
        False,
        q_ref,
        model.status_name(code),
        f"branch {name} leaves the joint limits ({_limit_text(model, row, [code])})",
    )


def _accepted(
    model: RobotModel, q: np.ndarray, codes: list[int], solutions: np.ndarray, how: str
) -> IkAnswer:
    """An accepted solution, flagged when it sits at the wrist singularity."""
    singular = np.any(
        [
            c == model.module.STATUS["IK_WRIST_SINGULAR"] and np.allclose(s, q)
            for c, s in zip(codes, solutions, strict=True)
        ]
    )
    if singular:
        return IkAnswer(True, q, "IK_WRIST_SINGULAR", f"{how}: at the wrist singularity (q4 kept)")
    return IkAnswer(True, q, "OK", how)


def _limit_text(model: RobotModel, solutions: np.ndarray, codes: list[int]) -> str:
    """Which joints leave their limits in the out-of-limit solutions, e.g. 'q3 at -231.0°'."""
    parts = []
    for q, code in zip(solutions, codes, strict=True):
        if code != model.module.STATUS["E_JOINT_LIMIT"]:
            continue
        for j in (
            int(i) for i in np.flatnonzero((q < model.lower - 1e-9) | (q > model.upper + 1e-9))
        ):
            parts.append(f"q{j + 1} at {_joint_text(model, j, float(q[j]))}")
    return ", ".join(dict.fromkeys(parts)) or "no in-limit solution"


def _joint_text(model: RobotModel, j: int, value: float) -> str:
    """A joint value in the page's units: metres for prismatic joints, degrees otherwise."""
    return f"{value:.3f} m" if model.prismatic[j] else f"{np.rad2deg(value):.1f}°"


def pose_matrix(pose: np.ndarray) -> np.ndarray:
    """4x4 transform from x, y, z, roll, pitch, yaw with R = Rz(yaw) Ry(pitch) Rx(roll)."""
    x, y, z, roll, pitch, yaw = (float(v) for v in pose)
    cr, sr, cp, sp, cy, sy = (
        np.cos(roll),
        np.sin(roll),
        np.cos(pitch),
        np.sin(pitch),
        np.cos(yaw),
        np.sin(yaw),
    )
    T = np.eye(4)
    T[:3, :3] = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    T[:3, 3] = (x, y, z)
    return T


def jog(
    model: RobotModel, q: np.ndarray, axis: str, delta: float, branch: int | None
) -> tuple[np.ndarray, IkAnswer]:
    """The target pose one step along a Cartesian axis (or roll-pitch-yaw angle) and its ik."""
    pose = np.asarray(model.module.fk_pose(q), dtype=float)
    pose[AXES.index(axis)] += delta
    target = pose_matrix(pose)
    return target, solve(model, target, q, branch)


def workspace(model: RobotModel, count: int) -> np.ndarray:
    """Tool positions (count, 3) of fk over uniformly random in-limit q (fixed seed)."""
    rng = np.random.default_rng(WORKSPACE_SEED)
    q = rng.uniform(model.lower, model.upper, (count, model.nq))
    return np.asarray(model.module.fk(q))[:, :3, 3]
