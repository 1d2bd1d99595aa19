"""Independent numeric rigid-body dynamics, written from the textbook algorithms and batched
over N samples: recursive Newton-Euler (inverse dynamics), the composite-rigid-body algorithm
(mass matrix) and the energies. Everything is computed in the world frame from the geometric
joint axes of verify.reference, so it shares nothing with a link-frame symbolic derivation.

The model (the one the generated code must implement):

- link i's body (mass[i], com[i], inertia[i] about the COM in link-frame axes) is rigidly
  attached to DH frame i, i.e. ``reference.frames(robot, q)[:, i + 1]``; the tool transform
  carries no mass;
- joint i rotates about / translates along the z axis of frame i-1 (standard DH) or frame i
  (modified DH), exactly as ``reference.jacobian0``; q[i] is the joint variable;
- world frame = the frame of ``reference.fk`` (base transform included); ``robot.gravity`` is
  the gravitational acceleration in that frame;
- tau_i = (rigid-body torque) + motor_inertia[i] * qdd_i (reflected rotor inertia, no
  gyroscopic coupling) + [friction] viscous[i] * qd_i + coulomb[i] * sign(qd_i), sign(0) = 0.

Shapes: q, qd, qdd, tau are (N, n) (a single (n,) sample is promoted to (1, n)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from verify import reference as ref
from verify.robot_data import NumericRobot


@dataclass(frozen=True)
class _Geometry:
    """World-frame geometry of every link at q (all arrays batched over N)."""

    origin: np.ndarray  # (N, n+1, 3): origin of frame k (k = 0 the base frame, k = i+1 link i)
    axis: np.ndarray  # (N, n, 3): unit axis z of joint i
    axis_point: np.ndarray  # (N, n, 3): a point on joint i's axis (its axis frame's origin)
    com: np.ndarray  # (N, n, 3): centre of mass of link i
    inertia: np.ndarray  # (N, n, 3, 3): inertia of link i about its COM, world axes


def _geometry(robot: NumericRobot, q: np.ndarray) -> _Geometry:
    F = ref.frames(robot, q)
    links = F[:, 1 : robot.n + 1]
    R = links[:, :, :3, :3]
    axis, axis_point = ref.joint_axes(robot, F)
    return _Geometry(
        origin=F[:, : robot.n + 1, :3, 3],
        axis=axis,
        axis_point=axis_point,
        com=links[:, :, :3, 3] + np.einsum("nijk,ik->nij", R, robot.com),
        inertia=np.einsum("nijk,ikl,niml->nijm", R, robot.inertia, R),
    )


def _as_batch(robot: NumericRobot, *arrays: np.ndarray) -> list[np.ndarray]:
    out = [np.atleast_2d(np.asarray(x, dtype=float)) for x in arrays]
    for x in out:
        if x.shape[1:] != (robot.n,):
            raise ValueError(f"expected shape (N, {robot.n}), got {x.shape}")
    return out


@dataclass(frozen=True)
class _Motion:
    """Forward recursion: link i's angular velocity/acceleration, and the linear velocity and
    acceleration of its COM, in the world frame."""

    w: np.ndarray  # (N, n, 3)
    wd: np.ndarray  # (N, n, 3)
    v_com: np.ndarray  # (N, n, 3)
    a_com: np.ndarray  # (N, n, 3)


def _forward(
    robot: NumericRobot,
    geo: _Geometry,
    qd: np.ndarray,
    qdd: np.ndarray,
    base_acceleration: np.ndarray,
) -> _Motion:
    """Velocity and acceleration propagation from the base outwards.

    The kinematic state of link i is (w_i, wd_i, v_i, a_i) with v_i, a_i those of the origin
    p_i of frame i. Joint i's motion relative to link i-1 is a rotation about (or translation
    along) an axis z fixed in link i-1 through a point o fixed in link i-1, so for the point
    p_i (r = p_i - p_{i-1}), with the relative velocity u and acceleration u' seen from link
    i-1 (revolute: u = qd z x (p_i - o), u' = qdd z x (p_i - o) + qd z x u;
    prismatic: u = qd z, u' = qdd z), the theorem of relative motion gives
        v_i = v_{i-1} + w_{i-1} x r + u
        a_i = a_{i-1} + wd_{i-1} x r + w_{i-1} x (w_{i-1} x r) + 2 w_{i-1} x u + u'
    and w_i = w_{i-1} + qd z, wd_i = wd_{i-1} + qdd z + w_{i-1} x (qd z) (revolute), or
    w_i = w_{i-1}, wd_i = wd_{i-1} (prismatic). The base is fixed (w = wd = v = 0) with linear
    acceleration `base_acceleration` (-g for gravity, Luh-Walker-Paul's trick).
    """
    N, n = qd.shape
    w = np.zeros((N, n, 3))
    wd = np.zeros((N, n, 3))
    v_com = np.zeros((N, n, 3))
    a_com = np.zeros((N, n, 3))
    v = np.zeros((N, n, 3))  # of the frame origins
    a = np.zeros((N, n, 3))
    still = np.zeros((N, 3))
    base = (still, still, still, np.broadcast_to(base_acceleration, (N, 3)).astype(float))
    for i, parent in enumerate(robot.parents):
        # in a tree, link i moves relative to the link it hangs from (link i-1 in a chain)
        if parent < 0:
            w_prev, wd_prev, v_prev, a_prev = base
        else:
            w_prev, wd_prev = w[:, parent], wd[:, parent]
            v_prev, a_prev = v[:, parent], a[:, parent]
        z = geo.axis[:, i]
        r = geo.origin[:, i + 1] - geo.origin[:, parent + 1]
        qdi, qddi = qd[:, i, None], qdd[:, i, None]
        if robot.prismatic[i]:
            u = qdi * z
            u_dot = qddi * z
            w_i, wd_i = w_prev, wd_prev
        else:
            lever = geo.origin[:, i + 1] - geo.axis_point[:, i]
            u = qdi * ref.cross(z, lever)
            u_dot = qddi * ref.cross(z, lever) + qdi * ref.cross(z, u)
            w_i = w_prev + qdi * z
            wd_i = wd_prev + qddi * z + qdi * ref.cross(w_prev, z)
        v_i = v_prev + ref.cross(w_prev, r) + u
        a_i = (
            a_prev
            + ref.cross(wd_prev, r)
            + ref.cross(w_prev, ref.cross(w_prev, r))
            + 2 * ref.cross(w_prev, u)
            + u_dot
        )
        c = geo.com[:, i] - geo.origin[:, i + 1]
        w[:, i], wd[:, i], v[:, i], a[:, i] = w_i, wd_i, v_i, a_i
        v_com[:, i] = v_i + ref.cross(w_i, c)
        a_com[:, i] = a_i + ref.cross(wd_i, c) + ref.cross(w_i, ref.cross(w_i, c))
    return _Motion(w=w, wd=wd, v_com=v_com, a_com=a_com)


def _friction(robot: NumericRobot, qd: np.ndarray) -> np.ndarray:
    return robot.viscous * qd + robot.coulomb * np.sign(qd)


def rnea(
    robot: NumericRobot,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    gravity: bool = True,
    friction: bool = True,
) -> np.ndarray:
    """Joint torques/forces (N, n) by the recursive Newton-Euler algorithm.

    Luh, Walker and Paul, "On-line computational scheme for mechanical manipulators",
    ASME J. Dyn. Sys. Meas. Control 102 (1980); written in the world frame as in Siciliano,
    Sciavicco, Villani and Oriolo, "Robotics: Modelling, Planning and Control", Sec. 7.5.
    Forward pass: see `_forward` (gravity enters as a base acceleration -g). Backward pass,
    for i = n-1 .. 0, with f_i, n_i the force and the moment about p_i exerted on link i by
    link i-1 (f_n = n_n = 0):
        f_i = f_{i+1} + m_i a_ci
        n_i = n_{i+1} + (p_{i+1} - p_i) x f_{i+1} + (c_i - p_i) x m_i a_ci
              + I_i wd_i + w_i x (I_i w_i)                       (I_i in world axes)
        tau_i = z_i . (n_i + (p_i - o_i) x f_i)  (revolute: moment about the axis point o_i)
        tau_i = z_i . f_i                         (prismatic)
    plus motor_inertia * qdd and, with `friction`, viscous * qd + coulomb * sign(qd). In a
    tree, link i+1 is each link hanging from link i, summed (Featherstone, "Rigid Body
    Dynamics Algorithms", 5.3: the RNEA over a kinematic tree).
    """
    q, qd, qdd = _as_batch(robot, q, qd, qdd)
    geo = _geometry(robot, q)
    g = robot.gravity if gravity else np.zeros(3)
    motion = _forward(robot, geo, qd, qdd, -g)
    N, n = q.shape
    tau = np.zeros((N, n))
    parents = robot.parents
    # the force and the moment about each link's origin that its children exert on it
    f_children, n_children = np.zeros((N, n, 3)), np.zeros((N, n, 3))
    for i in reversed(range(n)):
        p_i = geo.origin[:, i + 1]
        inertial_force = robot.mass[i] * motion.a_com[:, i]
        w_i, I_i = motion.w[:, i], geo.inertia[:, i]
        euler = np.einsum("nkl,nl->nk", I_i, motion.wd[:, i])
        euler += ref.cross(w_i, np.einsum("nkl,nl->nk", I_i, w_i))
        f_i = f_children[:, i] + inertial_force
        n_i = n_children[:, i] + ref.cross(geo.com[:, i] - p_i, inertial_force) + euler
        parent = parents[i]
        if parent >= 0:  # passed on to the link it hangs from, about that link's origin
            f_children[:, parent] += f_i
            n_children[:, parent] += n_i + ref.cross(p_i - geo.origin[:, parent + 1], f_i)
        z = geo.axis[:, i]
        if robot.prismatic[i]:
            tau[:, i] = np.einsum("nk,nk->n", z, f_i)
        else:
            moment = n_i + ref.cross(p_i - geo.axis_point[:, i], f_i)
            tau[:, i] = np.einsum("nk,nk->n", z, moment)
    tau += robot.motor_inertia * qdd
    if friction:
        tau += _friction(robot, qd)
    return tau


def _skew(x: np.ndarray) -> np.ndarray:
    """(..., 3) -> (..., 3, 3) with skew(x) @ y = x x y."""
    S = np.zeros((*x.shape, 3))
    S[..., 0, 1], S[..., 0, 2] = -x[..., 2], x[..., 1]
    S[..., 1, 0], S[..., 1, 2] = x[..., 2], -x[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -x[..., 1], x[..., 0]
    return S


def mass_matrix(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    """Joint-space inertia matrix A(q) (N, n, n) by the composite-rigid-body algorithm.

    Walker and Orin, "Efficient dynamic computer simulation of robotic mechanisms",
    J. Dyn. Sys. Meas. Control 104 (1982), method 3; in Featherstone's spatial-vector form
    ("Rigid Body Dynamics Algorithms", 2008, Sec. 6.2, Table 6.2) with every spatial quantity
    in world coordinates at the world origin, [angular; linear] ordering:
      - spatial inertia of link i: I_i = [[Ic + m S(c) S(c)^T, m S(c)], [m S(c)^T, m 1]]
        (c the world COM, Ic the world-axes inertia about it, S(c) the cross-product matrix);
      - composite inertia of links i..n-1: Ic_i = I_i + Ic_{i+1} (in a tree, I_i plus the
        composites of the links hanging from link i);
      - joint i's motion subspace s_i = [z; o x z] (revolute, axis z through o), [0; z]
        (prismatic);
      - A[i, j] = A[j, i] = s_i^T Ic_j s_j for i <= j (in world coordinates no transform
        between the joints is needed; in a tree for the i that link j hangs from, directly or
        not, and 0 otherwise);
    then motor_inertia added on the diagonal.
    """
    (q,) = _as_batch(robot, q)
    geo = _geometry(robot, q)
    N, n = q.shape
    Sc = _skew(geo.com)  # (N, n, 3, 3)
    m = robot.mass[None, :, None, None]
    spatial = np.zeros((N, n, 6, 6))
    spatial[..., :3, :3] = geo.inertia + m * Sc @ np.swapaxes(Sc, -1, -2)
    spatial[..., :3, 3:] = m * Sc
    spatial[..., 3:, :3] = m * np.swapaxes(Sc, -1, -2)
    spatial[..., 3:, 3:] = m * np.eye(3)
    # composite[:, i]: link i and every link that hangs from it (links i..n-1 in a chain)
    composite = spatial.copy()
    for i in reversed(range(n)):
        if robot.parents[i] >= 0:
            composite[:, robot.parents[i]] += composite[:, i]
    s = np.zeros((N, n, 6))
    for i in range(n):
        z = geo.axis[:, i]
        if robot.prismatic[i]:
            s[:, i, 3:] = z
        else:
            s[:, i, :3] = z
            s[:, i, 3:] = ref.cross(geo.axis_point[:, i], z)
    A = np.zeros((N, n, n))
    for j in range(n):
        force = composite[:, j] @ s[:, j, :, None]  # (N, 6, 1): Ic_j s_j
        for i in robot.ancestors(j):  # zero for the joints of other branches of a tree
            A[:, i, j] = A[:, j, i] = (s[:, i, None, :] @ force)[:, 0, 0]
    A[:, np.arange(n), np.arange(n)] += robot.motor_inertia
    return A


def gravity_torque(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    """G(q) (N, n) = rnea(q, 0, 0) with gravity, without friction."""
    (q,) = _as_batch(robot, q)
    zero = np.zeros_like(q)
    return rnea(robot, q, zero, zero, gravity=True, friction=False)


def bias(robot: NumericRobot, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """Coriolis and centrifugal torques (N, n) = rnea(q, qd, 0) without gravity or friction."""
    q, qd = _as_batch(robot, q, qd)
    return rnea(robot, q, qd, np.zeros_like(q), gravity=False, friction=False)


def kinetic_energy(robot: NumericRobot, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """T (N,) = sum_i 1/2 m_i |v_ci|^2 + 1/2 w_i^T I_i w_i + sum_i 1/2 motor_inertia_i qd_i^2,
    with the link velocities from the forward velocity propagation (not from A)."""
    q, qd = _as_batch(robot, q, qd)
    geo = _geometry(robot, q)
    motion = _forward(robot, geo, qd, np.zeros_like(qd), np.zeros(3))
    translational = 0.5 * np.einsum("i,nik,nik->n", robot.mass, motion.v_com, motion.v_com)
    rotational = 0.5 * np.einsum("nik,nikl,nil->n", motion.w, geo.inertia, motion.w)
    rotor = 0.5 * np.einsum("i,ni,ni->n", robot.motor_inertia, qd, qd)
    return translational + rotational + rotor


def potential_energy(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    """U (N,) = -sum_i m_i g^T c_i (world frame), so that dU/dq = gravity_torque."""
    (q,) = _as_batch(robot, q)
    geo = _geometry(robot, q)
    return -np.einsum("i,k,nik->n", robot.mass, robot.gravity, geo.com)
