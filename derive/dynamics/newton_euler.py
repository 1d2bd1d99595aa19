"""Symbolic rigid-body dynamics of a serial chain by the recursive Newton-Euler algorithm in
joint frames (Luh-Walker-Paul; Khalil-Kleinfinger's form with first moments and inertias
about the frame origins), evaluated on sympy trees so that CSE keeps the recursion's sharing.

Every DH convention is first rewritten as a chain of joint frames: joint frame i is where
joint i acts about (revolute) or along (prismatic) its own z axis; the fixed factors between
two joints, and the offset from a joint frame to the DH link frame that carries the body,
are exact constant transforms. The model:
    tau = A(q) qdd + h(q, qd) + G(q) + Im qdd + Fv qd + Fc sign(qd)
with h(q, qd) = C(q, qd) qd quadratic in qd, so the Armstrong-form B and C matrices and the
Christoffel matrix all follow from derivatives of h with respect to qd alone (no d/dq).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp
from sympy import Matrix

from derive.kinematics import chain as kin
from derive.model.robot import Robot
from derive.optimise.dag import Derivative, Substitution
from derive.optimise.substitution import Namer

Z = Matrix([0, 0, 1])
PARAMETERS_PER_LINK = 13
PARAMETER_NAMES = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M", "Im", "Fv", "Fc")


@dataclass(frozen=True)
class LinkParameters:
    """Standard inertial parameters of one link in its DH link frame: inertia J about the
    frame origin (not the COM, so that the model is linear in them), first moment ms = m*c,
    mass, and the joint's motor inertia and friction coefficients."""

    J: Matrix
    ms: Matrix
    m: sp.Expr
    motor_inertia: sp.Expr
    viscous: sp.Expr
    coulomb: sp.Expr

    def as_vector(self) -> list[sp.Expr]:
        """(XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M, Im, Fv, Fc): PARAMETER_NAMES order."""
        J = self.J
        return [
            J[0, 0],
            J[0, 1],
            J[0, 2],
            J[1, 1],
            J[1, 2],
            J[2, 2],
            *self.ms,
            self.m,
            self.motor_inertia,
            self.viscous,
            self.coulomb,
        ]

    @staticmethod
    def from_vector(values: Sequence[sp.Expr]) -> LinkParameters:
        xx, xy, xz, yy, yz, zz, mx, my, mz, m, im, fv, fc = values
        J = Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        return LinkParameters(J, Matrix([mx, my, mz]), m, im, fv, fc)


def nominal_parameters(robot: Robot) -> list[LinkParameters]:
    """The robot file's data as standard parameters: J_o = I_c + m (|c|^2 1 - c c^T)."""
    result = []
    for link in robot.links:
        xx, yy, zz, xy, xz, yz = link.inertia
        Ic = Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        c = Matrix(link.com)
        J = Ic + link.mass * ((c.T * c)[0, 0] * sp.eye(3) - c * c.T)
        result.append(
            LinkParameters(
                J, link.mass * c, link.mass, link.motor_inertia, link.viscous, link.coulomb
            )
        )
    return result


def symbolic_parameters(n: int) -> tuple[tuple[sp.Symbol, ...], list[LinkParameters]]:
    """Symbols p_0 .. p_{13n-1} for the parametric model, PARAMETER_NAMES order per link."""
    symbols = tuple(sp.Symbol(f"p_{k}", real=True) for k in range(PARAMETERS_PER_LINK * n))
    links = [
        LinkParameters.from_vector(symbols[PARAMETERS_PER_LINK * i : PARAMETERS_PER_LINK * (i + 1)])
        for i in range(n)
    ]
    return symbols, links


@dataclass(frozen=True)
class JointFrame:
    """Joint frame i relative to joint frame i-1 (R, p), and link i's parameters in it."""

    R: Matrix
    p: Matrix
    revolute: bool
    body: LinkParameters
    offset: tuple[Matrix, Matrix]  # joint frame -> DH link frame (R, p), where the file's data live
    # the elementary factors whose product is (R, p), in order: the recursions of
    # derive/dynamics/elementary.py move vectors and bodies through them one at a time
    ops: tuple[kin.ElementaryOp, ...] = ()
    # the frame (R, p) is relative to: the joint frame of link `parent`, -1 the base (a
    # chain's link i - 1; a tree's, Khalil-Kleinfinger's a(i))
    parent: int = -1


def children(frames: Sequence[JointFrame]) -> list[list[int]]:
    """The frames that hang from each frame, in order (one each but the last in a chain)."""
    out: list[list[int]] = [[] for _ in frames]
    for i, frame in enumerate(frames):
        if frame.parent >= 0:
            out[frame.parent].append(i)
    return out


def joint_frames(
    robot: Robot, q: Sequence[sp.Symbol], params: Sequence[LinkParameters]
) -> list[JointFrame]:
    """Rewrite the DH chain (either convention, base included) as joint frames, and move each
    link's parameters from its DH frame into its joint frame."""
    base: list[kin.ElementaryOp] = kin.placement_ops(robot.base)
    fixed = base
    frames = []
    rows = kin.link_ops(robot, q)
    tree = robot.is_tree
    for ops, body, parent in zip(rows, params, robot.parents, strict=True):
        if tree:  # modified DH: nothing is carried over, the roots start at the base
            fixed = base if parent < 0 else []
        motion = [
            i
            for i, op in enumerate(ops)
            if op.kind in ("rz", "tz") and i in _motion_slots(robot, len(ops))
        ]
        before, joint, after = (
            ops[: motion[0]],
            ops[motion[0] : motion[-1] + 1],
            ops[motion[-1] + 1 :],
        )
        R, p = kin.product_of([*fixed, *before, *joint])
        R_offset, p_offset = kin.product_of(after)
        revolute = any(op.joint is not None and op.kind == "rz" for op in joint)
        offset = (R_offset, p_offset)
        frames.append(
            JointFrame(
                R,
                p,
                revolute,
                move_parameters(body, *offset),
                offset,
                (*fixed, *before, *joint),
                parent,
            )
        )
        fixed = list(after)
    return frames


def _motion_slots(robot: Robot, count: int) -> tuple[int, int]:
    """Positions of Rz(theta) Tz(d) among a link's `count` factors (kinematics.link_ops
    order: first in standard DH, last in modified DH, after a tree's Rz(gamma) Tz(b))."""
    return (0, 1) if robot.convention == "standard" else (count - 2, count - 1)


def move_parameters(body: LinkParameters, R: Matrix, p: Matrix) -> LinkParameters:
    """Parameters of a body given in frame b, expressed in frame a where a_T_b = (R, p):
    ms_a = m p + R ms_b; J_a = R J_b R^T + m (|p|^2 1 - p p^T) + 2 (p.R ms_b) 1 - p (R ms_b)^T
    - (R ms_b) p^T (parallel-axis theorem about a moved origin; linear in the parameters)."""
    if sp.eye(3) == R and p == sp.zeros(3, 1):
        return body
    mul = kin.matmul
    ms = mul(R, body.ms)
    pp = mul(p.T, p)[0, 0]
    pms = mul(p.T, ms)[0, 0]
    J = (
        mul(mul(R, body.J), R.T)
        + kin.scaled(body.m, pp * sp.eye(3) - mul(p, p.T))
        + 2 * pms * sp.eye(3)
        - mul(p, ms.T)
        - mul(ms, p.T)
    )
    return LinkParameters(
        J, kin.scaled(body.m, p) + ms, body.m, body.motor_inertia, body.viscous, body.coulomb
    )


def grouped_frames(
    frames: Sequence[JointFrame], zero_angles: Sequence[sp.Expr]
) -> list[JointFrame]:
    """The same joint torques from fewer nonzero parameters (grouping into base parameters,
    Khalil and Kleinfinger 1986, done on numbers): for a revolute joint j, the part of link
    j's parameters that its own rotation cannot move, mass M, first moment MZ along the axis
    and an inertia diag(YY, YY, 0) about it, leaves the same wrenches on links 1..j-1 and no
    torque about axis j (its angular momentum and moment of gravity about z_j are zero), so
    it is moved onto link j-1 (at q_j = zero_angles[j]; dropped at the fixed base for j = 1).
    Link j keeps XX - YY, XY, XZ, YZ, ZZ, MX, MY. For a prismatic joint j, link j turns with
    link j-1, so its whole inertia J is a pure couple J wd + w x (J w) of link j-1's motion
    (no force, the same about every point): it moves onto link j-1 by the constant rotation
    alone (Khalil and Dombre 12.5.2, grouping for a prismatic joint; dropped at the fixed
    base), and link j keeps MX, MY, MZ, M. A last link left with ZZ alone is then taken at
    q_n = 0 (_last_link_unturned). In a tree, "link j-1" is the link j hangs from (Khalil and
    Kleinfinger's a(j)), and the last link, a leaf, is still the one no frame follows.
    Energies are not invariant (U shifts by a constant): only joint-space torques may use the
    grouped frames."""
    frames = _last_frame_turned(frames)
    bodies = [frame.body for frame in frames]
    for j in reversed(range(len(frames))):
        if not frames[j].revolute:
            _group_prismatic(frames, bodies, j)
            continue
        b = bodies[j]
        yy = b.J[1, 1]
        axis_part = LinkParameters(
            sp.diag(yy, yy, 0),
            Matrix([0, 0, b.ms[2]]),
            b.m,
            sp.Integer(0),
            sp.Integer(0),
            sp.Integer(0),
        )
        bodies[j] = LinkParameters(
            b.J - axis_part.J,
            b.ms - axis_part.ms,
            sp.Integer(0),
            b.motor_inertia,
            b.viscous,
            b.coulomb,
        )
        parent = frames[j].parent
        if parent < 0:
            continue
        at_zero = {symbol: zero_angles[j] for symbol in frames[j].R.free_symbols}
        R0, p0 = frames[j].R.xreplace(at_zero), frames[j].p.xreplace(at_zero)
        moved = move_parameters(axis_part, R0, p0)
        prev = bodies[parent]
        bodies[parent] = LinkParameters(
            prev.J + moved.J,
            prev.ms + moved.ms,
            prev.m + moved.m,
            prev.motor_inertia,
            prev.viscous,
            prev.coulomb,
        )
    grouped = [
        dataclasses.replace(frame, body=body) for frame, body in zip(frames, bodies, strict=True)
    ]
    return _last_link_unturned(grouped, zero_angles)


def _last_frame_turned(frames: Sequence[JointFrame]) -> list[JointFrame]:
    """The last joint frame turned about its own axis by the constant angle b that zeroes one
    of the last link's parameters, MY (turning (MX, MY) onto x) or, without them, YZ (turning
    (XZ, YZ) onto x), then moved along its axis by t to zero one more (_last_frame_moved):
    no frame follows it, so b costs nothing but its joint angle's offset (q_n + b in one
    rotation), and the torque, the z component of the wrench, and the wrench it passes down
    the chain do not change. The new frame is the old one times Rz(b); the link's
    parameters in it are Rz(b)^T J Rz(b) and Rz(b)^T ms."""
    last = frames[-1]
    b = last.body
    by_ms = b.ms[0] != 0 or b.ms[1] != 0
    x, y = (b.ms[0], b.ms[1]) if by_ms else (b.J[0, 2], b.J[1, 2])
    turn = max(
        (k for k, op in enumerate(last.ops) if op.kind == "rz"),
        default=None,
    )
    if (
        y == 0
        or turn is None
        or any(op.kind != "tz" for op in last.ops[turn + 1 :])
        or (last.revolute and last.ops[turn].joint is None)
    ):
        return _last_frame_moved(list(frames))
    r = sp.sqrt(x * x + y * y)
    Rt = kin.rotation("rz", x / r, -y / r)  # Rz(b)^T
    op = last.ops[turn]
    ops = (
        *last.ops[:turn],
        dataclasses.replace(op, value=op.value + sp.atan2(y, x)),
        *last.ops[turn + 1 :],
    )
    R, p = kin.product_of(ops)
    body = move_parameters(b, Rt, sp.zeros(3, 1))
    # the component turned away is zero exactly (rounding of floats in the data aside)
    if by_ms:
        body = dataclasses.replace(body, ms=Matrix([r, 0, body.ms[2]]))
    else:
        J = Matrix(body.J)
        J[0, 2] = J[2, 0] = r
        J[1, 2] = J[2, 1] = 0
        body = dataclasses.replace(body, J=J)
    R_offset, p_offset = last.offset
    offset = (kin.matmul(Rt, R_offset), kin.matmul(Rt, p_offset))
    turned = dataclasses.replace(last, R=R, p=p, body=body, offset=offset, ops=ops)
    return _last_frame_moved([*frames[:-1], turned])


def _last_frame_moved(frames: list[JointFrame]) -> list[JointFrame]:
    """The last joint frame's origin moved along its axis by t (its last factor Tz(d) becomes
    Tz(d + t)): for a prismatic joint to zero MZ (t = MZ / M), for a revolute one whose d is
    not zero already to zero XZ (t = -XZ / MX: about the new origin XZ' = XZ + t MX, by
    move_parameters). The torque about or along the axis and the wrench passed down do not
    change; the parameters M, MZ and the inertia this moves are grouped as before."""
    last = frames[-1]
    b = last.body
    if not last.ops or last.ops[-1].kind != "tz":
        return frames
    if not last.revolute and b.m != 0 and b.ms[2] != 0:
        t = b.ms[2] / b.m
    elif last.revolute and last.ops[-1].value != 0 and b.ms[0] != 0 and b.J[0, 2] != 0:
        t = -b.J[0, 2] / b.ms[0]
    else:
        return frames
    body = move_parameters(b, sp.eye(3), Matrix([0, 0, -t]))
    if last.revolute:
        J = Matrix(body.J)
        J[0, 2] = J[2, 0] = 0
        body = dataclasses.replace(body, J=J)
    else:
        body = dataclasses.replace(body, ms=Matrix([body.ms[0], body.ms[1], 0]))
    op = last.ops[-1]
    ops = (*last.ops[:-1], dataclasses.replace(op, value=op.value + t))
    R, p = kin.product_of(ops)
    R_offset, p_offset = last.offset
    offset = (R_offset, p_offset - Matrix([0, 0, t]))
    moved = dataclasses.replace(last, R=R, p=p, body=body, offset=offset, ops=ops)
    return [*frames[:-1], moved]


def _group_prismatic(frames: Sequence[JointFrame], bodies: list[LinkParameters], j: int) -> None:
    """Move the inertia of prismatic link j onto the link it hangs from (grouped_frames), in
    place."""
    b = bodies[j]
    bodies[j] = LinkParameters(sp.zeros(3, 3), b.ms, b.m, b.motor_inertia, b.viscous, b.coulomb)
    parent = frames[j].parent
    if parent < 0 or not any(b.J):
        return
    R = frames[j].R
    if R.free_symbols:  # a prismatic frame's rotation is constant
        raise ValueError("a prismatic joint frame turns with a joint variable")
    couple = kin.matmul(kin.matmul(R, b.J), R.T)
    prev = bodies[parent]
    bodies[parent] = LinkParameters(
        prev.J + couple, prev.ms, prev.m, prev.motor_inertia, prev.viscous, prev.coulomb
    )


def _last_link_unturned(
    frames: list[JointFrame], zero_angles: Sequence[sp.Expr]
) -> list[JointFrame]:
    """The last link's frame at q_n = zero_angles[n] when, grouped, it keeps only its axial
    inertia ZZ (and motor and friction terms): a body symmetric about its own axis z_n
    presents the same wrench, in the frame before it, at every q_n, and its torque is the z
    component, so the torques do not change and sin, cos of q_n drop out (the PUMA's link 6)."""
    last = frames[-1]
    b = last.body
    off_axis = [b.J[0, 0], b.J[0, 1], b.J[0, 2], b.J[1, 1], b.J[1, 2], *b.ms, b.m]
    if not last.revolute or any(v != 0 for v in off_axis):
        return frames
    at_zero = {symbol: zero_angles[-1] for symbol in last.R.free_symbols}
    ops = tuple(dataclasses.replace(op, value=op.value.xreplace(at_zero)) for op in last.ops)
    return [*frames[:-1], dataclasses.replace(last, R=last.R.xreplace(at_zero), ops=ops)]


@dataclass(frozen=True)
class LinkMotion:
    """Velocities and accelerations of a joint frame, in that frame: w from qd, u from the
    second velocity vector (u = w for the ordinary model), wd and vd of the frame origin."""

    w: Matrix
    u: Matrix
    wd: Matrix
    vd: Matrix
    U: Matrix  # u_matrix(w, u, wd), shared by the next link's vd and this link's force


def motion_pass(
    frames: Sequence[JointFrame],
    qd: Sequence[sp.Expr],
    qdd: Sequence[sp.Expr],
    gravity: Matrix | None,
    qd_second: Sequence[sp.Expr] | None = None,
    name: Namer | None = None,
) -> list[LinkMotion]:
    """Forward recursion of Newton-Euler (Khalil 9.4): gravity enters as the base
    acceleration -g. With `qd_second` every product of two velocities takes its first factor
    from qd and its second from qd_second: the bilinear form H(u, v) with h(qd) = H(qd, qd)."""
    second = qd if qd_second is None else qd_second
    keep = name.vector if name is not None else _unchanged
    zero = sp.zeros(3, 1)
    base = LinkMotion(zero, zero, zero, -gravity if gravity is not None else zero, sp.zeros(3, 3))
    motions: list[LinkMotion] = []
    for i, frame in enumerate(frames):
        before = base if frame.parent < 0 else motions[frame.parent]
        w, u, wd, vd, U = before.w, before.u, before.wd, before.vd, before.U
        Rt = frame.R.T
        w_prev = keep(kin.matmul(Rt, w))
        u_prev = w_prev if qd_second is None else keep(kin.matmul(Rt, u))
        vd = kin.matmul(Rt, vd + kin.matmul(U, frame.p))
        wd = kin.matmul(Rt, wd)
        if frame.revolute:
            w = w_prev + qd[i] * Z
            u = w if qd_second is None else u_prev + second[i] * Z
            wd = wd + qdd[i] * Z + kin.cross(w_prev, second[i] * Z)
        else:
            w, u = w_prev, u_prev
            vd = vd + qdd[i] * Z + 2 * kin.cross(w_prev, second[i] * Z)
        w, wd, vd = keep(w), keep(wd), keep(vd)
        u = w if qd_second is None else keep(u)
        motions.append(LinkMotion(w, u, wd, vd, keep(u_matrix(w, u, wd))))
    return motions


def u_matrix(w: Matrix, u: Matrix, wd: Matrix) -> Matrix:
    """Khalil's U = skew(wd) + skew(w) skew(u): U x = wd x x + w x (u x x), its entries
    (products w_i u_j) shared by the velocity propagation and the link force."""
    return Matrix(
        [
            [-(w[1] * u[1] + w[2] * u[2]), w[1] * u[0] - wd[2], w[2] * u[0] + wd[1]],
            [w[0] * u[1] + wd[2], -(w[0] * u[0] + w[2] * u[2]), w[2] * u[1] - wd[0]],
            [w[0] * u[2] - wd[1], w[1] * u[2] + wd[0], -(w[0] * u[0] + w[1] * u[1])],
        ]
    )


def link_wrench(
    body: LinkParameters, motion: LinkMotion, products: bool = False
) -> tuple[Matrix, Matrix]:
    """Force and moment about the frame origin that accelerate one body:
    F = m vd + wd x ms + w x (u x ms), N = J wd + w x (J u) + ms x vd; with `products` (and
    u = w) w x (J w) on the products w_i w_j (gyroscopic)."""
    mul = kin.matmul
    F = kin.scaled(body.m, motion.vd) + mul(motion.U, body.ms)
    if products and motion.u is motion.w:
        spin = gyroscopic(body.J, motion.w)
    else:
        spin = kin.cross(motion.w, mul(body.J, motion.u))
    N = mul(body.J, motion.wd) + spin + kin.cross(body.ms, motion.vd)
    return F, N


def gyroscopic(J: Matrix, w: Matrix) -> Matrix:
    """w x (J w) as a quadratic form in the products w_i w_j, which U = skew(wd) + skew(w)^2
    already holds: for (a, b, c) cyclic and J symmetric,
        (w x J w)_a = (J_cc - J_bb) w_b w_c + J_bc (w_b^2 - w_c^2) + J_ac w_a w_b - J_ab w_a w_c,
    whose coefficients become single numbers once bound. Fewer ops than J w and a cross
    product for the torques of every robot of robots/ (the PUMA's inverse dynamics 377 ->
    358); mixed for the velocity matrices and the regressor, derived by differentiation or
    with unit parameters, which keep the cross product."""
    rows = []
    for a in range(3):
        b, c = (a + 1) % 3, (a + 2) % 3
        terms = [
            (J[c, c] - J[b, b], w[b], w[c]),
            (J[a, c], w[a], w[b]),
            (-J[a, b], w[a], w[c]),
        ]
        row = [k * x * y for k, x, y in terms if k != 0 and x != 0 and y != 0]
        if J[b, c] != 0 and (w[b] != 0 or w[c] != 0):
            row.append(J[b, c] * (w[b] ** 2 - w[c] ** 2))
        rows.append(sp.Add(*row))
    return Matrix(rows)


def backward_pass(
    frames: Sequence[JointFrame],
    wrenches: Sequence[tuple[Matrix, Matrix] | None],
    name: Namer | None = None,
) -> list[sp.Expr]:
    """Backward recursion: f_i = F_i + R_i+1 f_i+1, n_i = N_i + R_i+1 n_i+1 + p_i+1 x
    (R_i+1 f_i+1); the joint torque is the z component of n_i (revolute) or f_i (prismatic).
    A missing wrench (None) is zero, so one link's wrench alone costs only its own path."""
    keep = name.vector if name is not None else _unchanged
    n = len(frames)
    tau: list[sp.Expr] = [sp.Integer(0)] * n
    # the wrenches the links hanging from each link pass to it, in its frame (a tree's
    # branches add up at the link they hang from)
    passed: list[list[tuple[Matrix, Matrix]]] = [[] for _ in frames]
    for i in reversed(range(n)):
        own = wrenches[i]
        parts = passed[i] + ([own] if own is not None else [])
        if not parts:
            continue
        f, m = parts[0]
        for F, N in parts[1:]:
            f, m = f + F, m + N
        f, m = keep(f), keep(m)
        tau[i] = m[2] if frames[i].revolute else f[2]
        frame = frames[i]
        if frame.parent >= 0:
            Rf = kin.matmul(frame.R, f)
            passed[frame.parent].append((Rf, kin.matmul(frame.R, m) + kin.cross(frame.p, Rf)))
    return tau


def newton_euler(
    frames: Sequence[JointFrame],
    qd: Sequence[sp.Expr],
    qdd: Sequence[sp.Expr],
    gravity: Matrix | None,
    qd_second: Sequence[sp.Expr] | None = None,
    name: Namer | None = None,
    products: bool = False,
) -> list[sp.Expr]:
    """Joint torques of the rigid bodies (no motor inertia, no friction) by recursive
    Newton-Euler in joint frames; `qd_second` as in motion_pass. With `name`, every
    intermediate vector is substituted on the fly (Namer); `products` as in link_wrench."""
    motions = motion_pass(frames, qd, qdd, gravity, qd_second, name)
    wrenches = [link_wrench(f.body, m, products) for f, m in zip(frames, motions, strict=True)]
    if name is not None:
        wrenches = [(name.vector(F), name.vector(N)) for F, N in wrenches]
    return backward_pass(frames, wrenches, name)


def _unchanged(v: Matrix) -> Matrix:
    return v


def regressor(
    frames: Sequence[JointFrame],
    qd: Sequence[sp.Expr],
    qdd: Sequence[sp.Expr],
    gravity: Matrix,
    name: Namer | None = None,
) -> Matrix:
    """Y(q, qd, qdd) with tau = Y params (PARAMETER_NAMES order per link, in the DH link
    frames): column (i, k) is the torque of link i's wrench with parameter k set to 1 and
    the others to 0 (moved into the joint frame like the real parameters), plus the
    motor and friction columns on joint i alone. Exact, since tau is linear in params.
    With `name`, substituted on the fly (Namer)."""
    n = len(frames)
    keep = name.vector if name is not None else _unchanged
    motions = motion_pass(frames, qd, qdd, gravity, name=name)
    Y = sp.zeros(n, PARAMETERS_PER_LINK * n)
    for i in range(n):
        for k in range(10):
            unit = [sp.Integer(1 if j == k else 0) for j in range(PARAMETERS_PER_LINK)]
            body = move_parameters(LinkParameters.from_vector(unit), *frames[i].offset)
            F, N = link_wrench(body, motions[i])
            wrench = (keep(F), keep(N))
            column = backward_pass(
                frames, [wrench if j == i else None for j in range(n)], name=name
            )
            for j in range(n):
                Y[j, PARAMETERS_PER_LINK * i + k] = column[j]
        Y[i, PARAMETERS_PER_LINK * i + 10] = qdd[i]
        Y[i, PARAMETERS_PER_LINK * i + 11] = qd[i]
        Y[i, PARAMETERS_PER_LINK * i + 12] = sp.sign(qd[i])
    return Y


def joint_terms(
    frames: Sequence[JointFrame], qd: Sequence[sp.Expr], qdd: Sequence[sp.Expr]
) -> list[sp.Expr]:
    """Motor inertia and friction torques: Im qdd + Fv qd + Fc sign(qd), sign(0) = 0."""
    return [
        f.body.motor_inertia * a + f.body.viscous * v + f.body.coulomb * sp.sign(v)
        for f, v, a in zip(frames, qd, qdd, strict=True)
    ]


def mass_matrix(frames: Sequence[JointFrame]) -> Matrix:
    """A(q) column by column: Newton-Euler with qd = 0, qdd = e_j, no gravity, plus Im."""
    n = len(frames)
    zero = [sp.Integer(0)] * n
    A = sp.zeros(n, n)
    for j in range(n):
        unit = [sp.Integer(1 if k == j else 0) for k in range(n)]
        column = newton_euler(frames, zero, unit, None)
        for i in range(j, n):
            A[i, j] = A[j, i] = column[i]
        A[j, j] += frames[j].body.motor_inertia
    return A


def velocity_terms(frames: Sequence[JointFrame], qd: Sequence[sp.Symbol]) -> list[sp.Expr]:
    """h(q, qd) = C(q, qd) qd: Newton-Euler with qdd = 0 and no gravity."""
    return newton_euler(frames, qd, [sp.Integer(0)] * len(frames), None)


def _unit(n: int, *ones: int) -> list[sp.Expr]:
    return [sp.Integer(1 if k in ones else 0) for k in range(n)]


def armstrong_c(frames: Sequence[JointFrame], name: Namer | None = None) -> Matrix:
    """C (n x n) of the Armstrong form h = B [qd_j qd_k] + C [qd_j^2] (thesis eq. 4.6,
    c_ij = Gamma_i,jj): h is quadratic in qd, so column j is h(qd = e_j), Newton-Euler with a
    unit velocity (numeric, so zeros fold); substituted on the fly with `name`."""
    n = len(frames)
    zero = [sp.Integer(0)] * n
    C = sp.zeros(n, n)
    for j in range(n):
        column = newton_euler(frames, _unit(n, j), zero, None, name=name)
        for i in range(n):
            C[i, j] = column[i]
    return C


def armstrong_b_substituted(frames: Sequence[JointFrame], name: Namer) -> Matrix:
    """B of armstrong_b from unit velocities, substituted on the fly: h quadratic gives
    b_i,jk = 2 Gamma_i,jk = h_i(e_j + e_k) - h_i(e_j) - h_i(e_k). In a tree, a column of
    joints on two branches is zero: no body moves with both, so no term of h has both rates
    (and the difference, of named steps, would not cancel symbolically)."""
    n = len(frames)
    zero = [sp.Integer(0)] * n
    single = [newton_euler(frames, _unit(n, j), zero, None, name=name) for j in range(n)]
    pairs = [(j, k) for j in range(n) for k in range(j + 1, n)]
    B = sp.zeros(n, len(pairs))
    for col, (j, k) in enumerate(pairs):
        if not _ancestor(frames, j, k):
            continue
        both = newton_euler(frames, _unit(n, j, k), zero, None, name=name)
        for i in range(n):
            B[i, col] = both[i] - single[j][i] - single[k][i]
    return B


def _ancestor(frames: Sequence[JointFrame], j: int, k: int) -> bool:
    """Whether frame j is on the path from the base to frame k (every frame of a chain is
    on the path to those after it)."""
    parent = frames[k].parent
    while parent >= 0:
        if parent == j:
            return True
        parent = frames[parent].parent
    return False


def christoffel_matrix_substituted(
    frames: Sequence[JointFrame], qd: Sequence[sp.Symbol], name: Namer
) -> Matrix:
    """christoffel_matrix by the bilinear Newton-Euler form H (h(qd) = H(qd, qd)),
    substituted on the fly: column j of C = 1/2 dh/dqd is (H(e_j, qd) + H(qd, e_j)) / 2."""
    n = len(frames)
    zero = [sp.Integer(0)] * n
    C = sp.zeros(n, n)
    for j in range(n):
        left = newton_euler(frames, _unit(n, j), zero, None, qd_second=qd, name=name)
        right = newton_euler(frames, qd, zero, None, qd_second=_unit(n, j), name=name)
        for k in range(n):
            C[k, j] = (left[k] + right[k]) / 2
    return C


def armstrong_b(frames: Sequence[JointFrame], qd: Sequence[sp.Symbol]) -> Matrix:
    """B (n x n(n-1)/2, pairs j<k lexicographic) of the Armstrong form (b_i,jk =
    2 Gamma_i,jk = d2h_i/dqd_j dqd_k): (dh_i/dqd_j)(qd = e_k), the derivative being linear
    in qd. (The bilinear Newton-Euler form gives the same numbers with twice the ops.)"""
    n = len(frames)
    h = velocity_terms(frames, qd)
    pairs = [(j, k) for j in range(n) for k in range(j + 1, n)]
    B = sp.zeros(n, len(pairs))
    derivatives = [Derivative(v) for v in qd]
    units = [
        Substitution({v: sp.Integer(1 if m == k else 0) for m, v in enumerate(qd)})
        for k in range(n)
    ]
    for i in range(n):
        for col, (j, k) in enumerate(pairs):
            B[i, col] = units[k](derivatives[j](h[i]))
    return B


def christoffel_matrix(frames: Sequence[JointFrame], qd: Sequence[sp.Symbol]) -> Matrix:
    """C(q, qd) with C qd = h and Adot - 2C skew-symmetric: C_kj = sum_i c_ijk qd_i with the
    Christoffel symbols c_ijk = 1/2 d2h_k/dqd_i dqd_j, i.e. C = 1/2 dh/dqd (h quadratic)."""
    h = velocity_terms(frames, qd)
    n = len(qd)
    derivatives = [Derivative(v) for v in qd]
    return Matrix(n, n, lambda k, j: derivatives[j](h[k]) / 2)


def kinetic_energy(frames: Sequence[JointFrame], qd: Sequence[sp.Symbol]) -> sp.Expr:
    """Sum of 1/2 m v_o^2 + v_o . (w x ms) + 1/2 w^T J w over links (v_o the joint-frame
    origin's velocity), plus 1/2 Im qd^2 for the rotors."""
    zero = sp.zeros(3, 1)
    velocities: list[tuple[Matrix, Matrix]] = []
    energy = sp.Integer(0)
    for i, frame in enumerate(frames):
        w, v = (zero, zero) if frame.parent < 0 else velocities[frame.parent]
        Rt = frame.R.T
        v = kin.matmul(Rt, v + kin.cross(w, frame.p))
        w = kin.matmul(Rt, w)
        if frame.revolute:
            w = w + qd[i] * Z
        else:
            v = v + qd[i] * Z
        velocities.append((w, v))
        b = frame.body
        energy += (
            b.m * (v.T * v)[0, 0] / 2
            + (v.T * kin.cross(w, b.ms))[0, 0]
            + (w.T * b.J * w)[0, 0] / 2
            + b.motor_inertia * qd[i] ** 2 / 2
        )
    return energy


def potential_energy(frames: Sequence[JointFrame], gravity: Matrix) -> sp.Expr:
    """U = -g^T sum (m p_o + R ms) over links, positions and rotations in the world frame."""
    poses: list[tuple[Matrix, Matrix]] = []
    energy = sp.Integer(0)
    for frame in frames:
        R, p = (sp.eye(3), sp.zeros(3, 1)) if frame.parent < 0 else poses[frame.parent]
        p = p + kin.matmul(R, frame.p)
        R = kin.matmul(R, frame.R)
        poses.append((R, p))
        energy -= kin.matmul(gravity.T, kin.scaled(frame.body.m, p) + kin.matmul(R, frame.body.ms))[
            0, 0
        ]
    return energy


@dataclass(frozen=True)
class Solve:
    """x = A^-1 b as named steps: `definitions` in order, the solution symbols and the
    pivots (all positive exactly when A is positive definite)."""

    definitions: tuple[tuple[sp.Symbol, sp.Expr], ...]
    x: tuple[sp.Expr, ...]
    pivots: tuple[sp.Symbol, ...]


def ldlt_solve(A: Matrix, b: Sequence[sp.Expr], prefix: str = "_ldl") -> Solve:
    """An unrolled LDL^T factorisation and solve (no square roots), every intermediate named:
    D_j = A_jj - sum_k L_jk^2 D_k, L_ij = (A_ij - sum_k L_ik L_jk D_k) / D_j, then
    L y = b, x = L^-T (y / D). Named steps keep the expressions linear in size."""
    definitions, (x,), pivots = ldlt_solve_columns(A, [b], prefix)
    return Solve(definitions, x, pivots)


def ldlt_solve_columns(
    A: Matrix, columns: Sequence[Sequence[sp.Expr]], prefix: str
) -> tuple[
    tuple[tuple[sp.Symbol, sp.Expr], ...], tuple[tuple[sp.Symbol, ...], ...], tuple[sp.Symbol, ...]
]:
    """As ldlt_solve, for several right-hand sides sharing one factorisation: the named
    steps, one solution per column, and the pivots D_j. Only A's lower triangle is read."""
    n = A.rows
    steps: list[tuple[sp.Symbol, sp.Expr]] = []

    def name(label: str, value: sp.Expr) -> sp.Symbol:
        symbol = sp.Symbol(f"{prefix}_{label}")
        steps.append((symbol, value))
        return symbol

    a = [[name(f"A{i}_{j}", A[i, j]) if j <= i else None for j in range(n)] for i in range(n)]
    tags = [""] if len(columns) == 1 else [f"c{c}" for c in range(len(columns))]
    rhs = [
        [name(f"b{i}{tag}", b[i]) for i in range(n)] for b, tag in zip(columns, tags, strict=True)
    ]
    L: dict[tuple[int, int], sp.Symbol] = {}
    D: list[sp.Symbol] = []
    inverse: list[sp.Symbol] = []
    for j in range(n):
        D.append(
            name(f"D{j}", a[j][j] - sum((L[j, k] ** 2 * D[k] for k in range(j)), sp.Integer(0)))
        )
        inverse.append(name(f"invD{j}", 1 / D[j]))
        for i in range(j + 1, n):
            dot = sum((L[i, k] * L[j, k] * D[k] for k in range(j)), sp.Integer(0))
            L[i, j] = name(f"L{i}_{j}", (a[i][j] - dot) * inverse[j])
    solutions = []
    for b, tag in zip(rhs, tags, strict=True):
        y: list[sp.Symbol] = []
        for i in range(n):
            below = sum((L[i, k] * y[k] for k in range(i)), sp.Integer(0))
            y.append(name(f"y{i}{tag}", b[i] - below))
        x: list[sp.Symbol] = [sp.Symbol("unset")] * n
        for i in reversed(range(n)):
            rest = sum((L[k, i] * x[k] for k in range(i + 1, n)), sp.Integer(0))
            x[i] = name(f"x{i}{tag}", y[i] * inverse[i] - rest)
        solutions.append(tuple(x))
    return tuple(steps), tuple(solutions), tuple(D)


def ldlt_inverse(A: Matrix, prefix: str = "_inv") -> Solve:
    """A^-1 of a symmetric A by an unrolled LDL^T (no square roots), every step named: the
    unit lower triangular X = L^-1 (X_ij = -sum_{k=j}^{i-1} L_ik X_kj), then
    (A^-1)_ij = sum_{k >= max(i, j)} X_ki X_kj / D_k. `x` holds the inverse row-major; only
    A's lower triangle is read, and the pivots D_j are positive exactly when A is definite."""
    n = A.rows
    steps, _, pivots = ldlt_solve_columns(A, [], prefix)
    L = {(i, j): sp.Symbol(f"{prefix}_L{i}_{j}") for i in range(n) for j in range(i)}
    inverse_pivot = [sp.Symbol(f"{prefix}_invD{j}") for j in range(n)]
    named = list(steps)

    def name(label: str, value: sp.Expr) -> sp.Expr:
        if value.is_Atom:
            return value
        symbol = sp.Symbol(f"{prefix}_{label}")
        named.append((symbol, value))
        return symbol

    one = sp.Integer(1)
    X: dict[tuple[int, int], sp.Expr] = {}
    for j in range(n):
        X[j, j] = one
        for i in range(j + 1, n):
            X[i, j] = name(
                f"X{i}_{j}", -sum((L[i, k] * X[k, j] for k in range(j, i)), sp.Integer(0))
            )
    inverse = [[sp.Integer(0)] * n for _ in range(n)]
    for i in range(n):
        for j in range(i, n):
            entry = sum((X[k, i] * X[k, j] * inverse_pivot[k] for k in range(j, n)), sp.Integer(0))
            inverse[i][j] = inverse[j][i] = name(f"M{i}_{j}", entry)
    return Solve(tuple(named), tuple(e for row in inverse for e in row), pivots)
