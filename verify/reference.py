"""Independent numeric kinematics, written from the textbook algorithms: the DH chain
product of 4x4 matrices and the geometric Jacobian by cross products. Batched over q (N, n)."""

from __future__ import annotations

import numpy as np

from verify.robot_data import NumericRobot


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b over the last axis of length 3, broadcast as np.cross, with the same products
    and differences (so the same bits), without np.cross's per-call axis handling, which
    dominated the reference's time on the harness's many small batches."""
    a, b = np.asarray(a), np.asarray(b)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0), axis=-1)


def dh_matrices(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    """T(i-1,i) for every joint: shape (N, n, 4, 4).

    Standard (Spong/Corke): Rz(theta) Tz(d) Tx(a) Rx(alpha).
    Modified (Craig): Rx(alpha) Tx(a) Rz(theta) Tz(d).
    """
    q = np.atleast_2d(q)
    if robot.joints is not None:
        return robot.joints.origin @ _joint_motion(robot, q)
    theta = np.where(robot.prismatic, robot.theta, q + robot.theta)
    d = np.where(robot.prismatic, q + robot.d, robot.d)
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(robot.alpha) + 0 * q, np.sin(robot.alpha) + 0 * q
    a = robot.a + 0 * q
    T = np.zeros((*q.shape, 4, 4))
    if robot.modified:
        rows = [
            [ct, -st, 0 * q, a],
            [st * ca, ct * ca, -sa, -d * sa],
            [st * sa, ct * sa, ca, d * ca],
        ]
    else:
        rows = [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0 * q, sa, ca, d],
        ]
    for i, row in enumerate(rows):
        for j, value in enumerate(row):
            T[..., i, j] = value
    T[..., 3, 3] = 1.0
    if robot.gamma is not None and robot.b is not None:
        # a tree's row (Khalil-Kleinfinger): Rz(gamma) Tz(b) before Rx(alpha) Tx(a) ...
        cg, sg = np.cos(robot.gamma), np.sin(robot.gamma)
        G = np.zeros((robot.n, 4, 4))
        G[:, 0, 0], G[:, 0, 1], G[:, 1, 0], G[:, 1, 1] = cg, -sg, sg, cg
        G[:, 2, 2], G[:, 2, 3], G[:, 3, 3] = 1.0, robot.b, 1.0
        T = G @ T
    return T


def _joint_motion(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    """Rotation about (Rodrigues) or translation along each general joint's axis: (N, n, 4, 4)."""
    assert robot.joints is not None
    u = robot.joints.axis
    K = np.zeros((robot.n, 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -u[:, 2], u[:, 1], -u[:, 0]
    K = K - np.swapaxes(K, 1, 2)
    angle = np.where(robot.prismatic, 0.0, q)[..., None, None]
    T = np.zeros((*q.shape, 4, 4))
    T[..., :3, :3] = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)
    T[..., :3, 3] = np.where(robot.prismatic, q, 0.0)[..., None] * u
    T[..., 3, 3] = 1.0
    return T


def joint_axes(robot: NumericRobot, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World direction and a point of every joint axis, (N, n, 3) each, from frames(): the z
    axis of frame i-1 (standard DH) or frame i (modified DH), or a URDF joint's own axis."""
    if robot.joints is not None:
        links = F[:, 1 : robot.n + 1]
        return np.einsum("nijk,ik->nij", links[:, :, :3, :3], robot.joints.axis), links[:, :, :3, 3]
    axis_frames = F[:, 1 : robot.n + 1] if robot.modified else F[:, : robot.n]
    return axis_frames[:, :, :3, 2], axis_frames[:, :, :3, 3]


def frames(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    """World frames base * T(0,1) * ... * T(i-1,i) for i = 0..n, and the tool on link n:
    (N, n+2, 4, 4). In a tree, frame i is its parent's frame times T(parent, i)."""
    A = dh_matrices(robot, q)
    N = A.shape[0]
    out = np.empty((N, robot.n + 2, 4, 4))
    out[:, 0] = robot.base
    for i, parent in enumerate(robot.parents):
        out[:, i + 1] = out[:, parent + 1] @ A[:, i]
    out[:, -1] = out[:, robot.n] @ robot.tool
    return out


def fk(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    return frames(robot, q)[:, -1]


def jacobian0(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    """Geometric Jacobian [v; w] of the tool origin in the world frame, (N, 6, n)."""
    F = frames(robot, q)
    p = F[:, -1, :3, 3]
    J = np.zeros((F.shape[0], 6, robot.n))
    axes, points = joint_axes(robot, F)
    for i in robot.ancestors(robot.n - 1):  # a tree's other branches do not move the tool
        z, o = axes[:, i], points[:, i]
        if robot.prismatic[i]:
            J[:, :3, i] = z
        else:
            J[:, :3, i] = cross(z, p - o)
            J[:, 3:, i] = z
    return J


def jacobianN(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    """Geometric Jacobian in the tool frame: blockdiag(R^T, R^T) J0."""
    R = fk(robot, q)[:, :3, :3]
    J = jacobian0(robot, q)
    Rt = np.swapaxes(R, 1, 2)
    return np.concatenate([Rt @ J[:, :3], Rt @ J[:, 3:]], axis=1)


def rpy(R: np.ndarray) -> np.ndarray:
    """(roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll); pitch in [-pi/2, pi/2]: yaw from
    the first column, then pitch and roll from Rz(yaw)^T R = Ry(pitch) Rx(roll)."""
    yaw = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    undone = np.einsum("...ji,...jk->...ik", _rz(yaw), R)  # Rz(yaw)^T R
    pitch = np.arctan2(-undone[..., 2, 0], undone[..., 0, 0])
    roll = np.arctan2(-undone[..., 1, 2], undone[..., 1, 1])
    return np.stack([roll, pitch, yaw], axis=-1)


def _rz(angle: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros((*np.shape(angle), 3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1], R[..., 2, 2] = c, -s, s, c, 1.0
    return R


def fk_pose(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    T = fk(robot, q)
    return np.concatenate([T[:, :3, 3], rpy(T[:, :3, :3])], axis=1)


def fk_pose_jacobian(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    """d(x, y, z, roll, pitch, yaw)/dq = blockdiag(I, E^-1) J0, where w = E d(rpy)/dt and
    E's columns are the world-frame axes of the roll, pitch and yaw rotations."""
    angles = fk_pose(robot, q)[:, 3:]
    _, pitch, yaw = angles.T
    E = np.zeros((len(angles), 3, 3))
    E[:, :, 0] = np.stack(
        [np.cos(yaw) * np.cos(pitch), np.sin(yaw) * np.cos(pitch), -np.sin(pitch)], 1
    )
    E[:, :, 1] = np.stack([-np.sin(yaw), np.cos(yaw), 0 * yaw], 1)
    E[:, 2, 2] = 1.0
    J = jacobian0(robot, q)
    return np.concatenate([J[:, :3], np.linalg.solve(E, J[:, 3:])], axis=1)


def cos_pitch_squared(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    R = fk(robot, q)[:, :3, :3]
    return R[:, 0, 0] ** 2 + R[:, 1, 0] ** 2
