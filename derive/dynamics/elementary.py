"""Recursions that move wrenches and bodies through a joint frame's elementary factors (one
axis rotation or translation at a time) rather than through its full (R, p): a rotation
about one axis touches two components, a translation along one axis two terms of the
moment, so a general twist costs a few ops where a dense 3x3 product costs dozens. With
on-the-fly substitution (newton_euler.Namer) the cost grows as the recursion's steps:
O(n^2) for the mass matrix by composite rigid bodies (Featherstone, Rigid Body Dynamics
Algorithms, 6.2; Khalil and Dombre 9.6, composite links)."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import sympy as sp
from sympy import Matrix

from derive.dynamics.newton_euler import (
    JointFrame,
    LinkMotion,
    LinkParameters,
    children,
    link_wrench,
    move_parameters,
    u_matrix,
)
from derive.kinematics.chain import ElementaryOp
from derive.optimise.substitution import Namer

_PLANE = {"rx": (1, 2, 0), "ry": (2, 0, 1), "rz": (0, 1, 2)}  # (a, b, axis): a' = c a - s b
_AXIS = {"tx": 0, "ty": 1, "tz": 2}

Vector = list[sp.Expr]


class _Trig:
    """cos, sin of each rotation's angle and the products the symmetric rotation uses
    (s^2, c s), each made once per angle."""

    def __init__(self, name: Callable[[sp.Expr], sp.Expr]) -> None:
        self.name = name
        self.cache: dict[sp.Expr, tuple[sp.Expr, ...]] = {}

    def __call__(self, angle: sp.Expr) -> tuple[sp.Expr, ...]:
        if angle not in self.cache:
            c, s = sp.cos(angle), sp.sin(angle)
            if angle.free_symbols:
                ss, cs = self.name(s * s), self.name(c * s)
            else:
                ss, cs = s * s, c * s
            self.cache[angle] = (c, s, ss, cs)
        return self.cache[angle]


def rotated(op: ElementaryOp, trig: _Trig, v: Vector, inverse: bool = False) -> Vector:
    """R v for the rotation `op` (the vector of the frame after it, in the frame before);
    R^T v with `inverse` (a vector of the frame before it, in the frame after)."""
    a, b, _ = _PLANE[op.kind]
    c, s = trig(op.value)[:2]
    if inverse:
        s = -s
    out = list(v)
    out[a] = c * v[a] - s * v[b]
    out[b] = s * v[a] + c * v[b]
    return out


def _axis_cross(k: int, t: sp.Expr, f: Vector) -> Vector:
    """(t e_k) x f."""
    out: Vector = [sp.Integer(0)] * 3
    i, j = (k + 1) % 3, (k + 2) % 3
    out[i] = -t * f[j]
    out[j] = t * f[i]
    return out


def wrench_before(
    ops: Sequence[ElementaryOp], trig: _Trig, f: Vector, m: Vector, name: Namer
) -> tuple[Vector, Vector]:
    """A wrench (force f, moment m about the origin) of the frame after `ops`, in the frame
    before them: through each factor from the last to the first, named after every rotation
    and every factor with a joint variable (unnamed, two constant rotations in a row, a
    prismatic joint's twist and theta, multiply out into a dense 3x3 product)."""
    for op in reversed(ops):
        if op.kind in _AXIS:
            m = [x + y for x, y in zip(m, _axis_cross(_AXIS[op.kind], op.value, f), strict=True)]
        else:
            f, m = rotated(op, trig, f), rotated(op, trig, m)
        if op.value.free_symbols or op.kind not in _AXIS:
            f, m = [name(x) for x in f], [name(x) for x in m]
    return [name(x) for x in f], [name(x) for x in m]


def _rotated_body(op: ElementaryOp, trig: _Trig, body: LinkParameters) -> LinkParameters:
    """R J R^T and R ms for a rotation about one axis: with D = J_aa - J_bb,
    J'_aa = J_aa - s^2 D - 2 c s J_ab, J'_bb = J_aa + J_bb - J'_aa,
    J'_ab = c s D + (1 - 2 s^2) J_ab, J'_ak = c J_ak - s J_bk, J'_bk = s J_ak + c J_bk."""
    a, b, k = _PLANE[op.kind]
    c, s, ss, cs = trig(op.value)
    J = body.J
    D = J[a, a] - J[b, b]
    out = Matrix(J)
    out[a, a] = J[a, a] - ss * D - 2 * cs * J[a, b]
    out[b, b] = J[a, a] + J[b, b] - out[a, a]
    out[a, b] = out[b, a] = cs * D + (1 - 2 * ss) * J[a, b]
    out[a, k] = out[k, a] = c * J[a, k] - s * J[b, k]
    out[b, k] = out[k, b] = s * J[a, k] + c * J[b, k]
    ms = Matrix(rotated(op, trig, list(body.ms)))
    return LinkParameters(out, ms, body.m, body.motor_inertia, body.viscous, body.coulomb)


def _named_body(body: LinkParameters, name: Namer) -> LinkParameters:
    return LinkParameters(
        name.vector(body.J),
        name.vector(body.ms),
        body.m,
        body.motor_inertia,
        body.viscous,
        body.coulomb,
    )


def body_before(
    ops: Sequence[ElementaryOp], trig: _Trig, body: LinkParameters, name: Namer
) -> LinkParameters:
    """A body's parameters given in the frame after `ops`, in the frame before them."""
    for op in reversed(ops):
        if op.kind in _AXIS:
            t = Matrix([0, 0, 0])
            t[_AXIS[op.kind]] = op.value
            body = move_parameters(body, sp.eye(3), t)
        else:
            body = _rotated_body(op, trig, body)
        if op.value.free_symbols or op.kind not in _AXIS:
            body = _named_body(body, name)
    return _named_body(body, name)


def _plus(a: LinkParameters, b: LinkParameters) -> LinkParameters:
    return LinkParameters(a.J + b.J, a.ms + b.ms, a.m + b.m, a.motor_inertia, a.viscous, a.coulomb)


def composite_mass_matrix(frames: Sequence[JointFrame], name: Namer) -> Matrix:
    """A(q) by composite rigid bodies: the composite of links j..n (in a tree, of link j and
    all that hangs from it) in joint frame j, the wrench of its unit acceleration about axis
    j, carried down the chain to the base: A_ij is its component about (revolute) or along
    (prismatic) axis i, plus Im_j on the diagonal."""
    n = len(frames)
    trig = _Trig(name)
    composite: list[LinkParameters] = [frame.body for frame in frames]
    below = children(frames)
    for i in reversed(range(n)):
        if not below[i]:
            continue
        body = frames[i].body
        for child in below[i]:  # a tree's branches all add to the link they hang from
            body = _plus(body, body_before(frames[child].ops, trig, composite[child], name))
        composite[i] = _named_body(body, name)
    A = sp.zeros(n, n)
    zero = sp.Integer(0)
    for j in range(n):
        c = composite[j]
        if frames[j].revolute:  # unit angular acceleration about z: F = z x ms, N = J z
            f: Vector = [-c.ms[1], c.ms[0], zero]
            m: Vector = list(c.J[:, 2])
        else:  # unit linear acceleration along z: F = m z, N = ms x z
            f, m = [zero, zero, c.m], [c.ms[1], -c.ms[0], zero]
        A[j, j] = (m[2] if frames[j].revolute else f[2]) + frames[j].body.motor_inertia
        # down the links joint j hangs from (the others' entries are zero in a tree)
        k, i = j, frames[j].parent
        while i >= 0:
            f, m = wrench_before(frames[k].ops, trig, f, m, name)
            A[i, j] = A[j, i] = m[2] if frames[i].revolute else f[2]
            k, i = i, frames[i].parent
    return A


def _translated_acceleration(k: int, t: sp.Expr, w: Vector, wd: Vector, vd: Vector) -> Vector:
    """The acceleration of the point t e_k of a body with angular velocity w and acceleration
    wd whose origin accelerates at vd: vd + wd x t e_k + w x (w x t e_k)
    = vd + t (wd x e_k + w w_k - e_k |w|^2)."""
    i, j = (k + 1) % 3, (k + 2) % 3
    out = list(vd)
    out[k] = vd[k] - t * (w[i] * w[i] + w[j] * w[j])
    out[i] = vd[i] + t * (w[k] * w[i] + wd[j])
    out[j] = vd[j] + t * (w[k] * w[j] - wd[i])
    return out


def _moved_point(U: Matrix, k: int, t: sp.Expr, vd: Vector) -> Vector:
    """vd + U t e_k: the acceleration of the point t e_k of a body whose U = skew(wd) +
    skew(w)^2 is already named (the same as _translated_acceleration, on U's entries)."""
    return [vd[j] + t * U[j, k] for j in range(3)]


def _translations_first(ops: Sequence[ElementaryOp]) -> tuple[list[ElementaryOp], int]:
    """`ops` with each translation that follows rotations about its own axis only (and
    translations) moved ahead of them, as they commute (Rx(alpha) Tx(a) = Tx(a) Rx(alpha):
    modified DH), and how many translations now lead (0 when none moved: those are taken on
    the parent's U, whose products they need); the others stay in place."""
    out: list[ElementaryOp] = []
    moved = False
    for op in ops:
        axis = "r" + op.kind[1]
        if op.kind in _AXIS and all(o.kind in (axis, *_AXIS) for o in out):
            k = sum(o.kind in _AXIS for o in out)
            moved |= k < len(out)
            out.insert(k, op)
        else:
            out.append(op)
    leading = 0
    while leading < len(out) and out[leading].kind in _AXIS:
        leading += 1
    return out, leading if moved else 0


def _joint_rotation(revolute: bool, ops: Sequence[ElementaryOp]) -> int | None:
    """The position in `ops` of a revolute joint's rotation, when only translations along
    its axis follow it; None otherwise (a prismatic joint, or other factors after it)."""
    if not revolute:
        return None
    for k, op in enumerate(ops):
        if (
            op.kind == "rz"
            and op.joint is not None
            and all(later.kind == "tz" for later in ops[k + 1 :])
        ):
            return k
    return None


def _turned(w: Vector, wd: Vector, qd: sp.Expr, qdd: sp.Expr, name: Namer) -> tuple[Vector, Vector]:
    """w + qd z and wd + w x qd z + qdd z: a revolute joint's rate added."""
    wd = [name(wd[0] + w[1] * qd), name(wd[1] - w[0] * qd), name(wd[2] + qdd)]
    return [w[0], w[1], name(w[2] + qd)], wd


def newton_euler_elementary(
    frames: Sequence[JointFrame],
    qd: Sequence[sp.Expr],
    qdd: Sequence[sp.Expr],
    gravity: Matrix | None,
    name: Namer,
) -> list[sp.Expr]:
    """Joint torques of the rigid bodies by Newton-Euler with every motion and wrench moved
    through the joint frames' elementary factors one at a time (the translations along one
    axis each, where newton_euler uses the full offset p), substituted on the fly."""
    trig = _Trig(name)
    zero = sp.Integer(0)
    base: tuple[Vector, Vector, Vector] = (
        [zero] * 3,
        [zero] * 3,
        [-g for g in gravity] if gravity is not None else [zero] * 3,
    )
    states: list[tuple[Vector, Vector, Vector]] = []
    motions: list[LinkMotion] = []
    for i, frame in enumerate(frames):
        w, wd, vd = base if frame.parent < 0 else states[frame.parent]
        # the translations before any rotation move a point of the parent, whose U has the
        # products they need; a revolute joint's own rate enters right after its rotation:
        # the translations along its axis after it move a point of the axis, fixed on both
        # links, so they may use link i's w and wd, whose products the link's U shares
        ops, leading = _translations_first(frame.ops)
        U_parent = None if frame.parent < 0 else motions[frame.parent].U
        turn = _joint_rotation(frame.revolute, ops)
        for k, op in enumerate(ops):
            if k < leading and U_parent is not None:
                vd = _moved_point(U_parent, _AXIS[op.kind], op.value, vd)
            elif op.kind in _AXIS:
                vd = _translated_acceleration(_AXIS[op.kind], op.value, w, wd, vd)
            else:
                w, wd, vd = (rotated(op, trig, v, inverse=True) for v in (w, wd, vd))
            w, wd, vd = ([name(x) for x in v] for v in (w, wd, vd))
            if k == turn:
                w, wd = _turned(w, wd, qd[i], qdd[i], name)
        if frame.revolute and turn is None:
            w, wd = _turned(w, wd, qd[i], qdd[i], name)
        elif not frame.revolute:
            vd = [
                name(vd[0] + 2 * w[1] * qd[i]),
                name(vd[1] - 2 * w[0] * qd[i]),
                name(vd[2] + qdd[i]),
            ]
        states.append((w, wd, vd))
        W, Wd = Matrix(w), Matrix(wd)
        motions.append(LinkMotion(W, W, Wd, Matrix(vd), name.vector(u_matrix(W, W, Wd))))
    wrenches = [link_wrench(f.body, m, products=True) for f, m in zip(frames, motions, strict=True)]
    named = [(name.vector(F), name.vector(N)) for F, N in wrenches]
    return _backward_elementary(frames, named, trig, name)


def _backward_elementary(
    frames: Sequence[JointFrame],
    wrenches: Sequence[tuple[Matrix, Matrix]],
    trig: _Trig,
    name: Namer,
) -> list[sp.Expr]:
    """The backward recursion of newton_euler, each wrench moved through the factors."""
    n = len(frames)
    tau: list[sp.Expr] = [sp.Integer(0)] * n
    # the wrenches passed down by the links hanging from each link, in its frame
    passed: list[list[tuple[Vector, Vector]]] = [[] for _ in frames]
    for i in reversed(range(n)):
        F, N = wrenches[i]
        f, m = list(F), list(N)
        for g, h in passed[i]:
            f = [name(x + y) for x, y in zip(g, f, strict=True)]
            m = [name(x + y) for x, y in zip(h, m, strict=True)]
        tau[i] = m[2] if frames[i].revolute else f[2]
        if frames[i].parent >= 0:
            passed[frames[i].parent].append(wrench_before(frames[i].ops, trig, f, m, name))
    return tau
