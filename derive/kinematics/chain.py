"""Symbolic kinematics of a serial DH chain: elementary transforms, link frames, fk,
geometric Jacobians in the world and tool frames, roll-pitch-yaw pose and its Jacobian.

Every quantity is a sympy expression in the joint symbols, built as an un-expanded tree so
that CSE recovers the nested chain structure; DH constants are exact (cos(pi/2) is 0).
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import sympy as sp
from sympy import Matrix

from derive.model.robot import Placement, Robot
from derive.optimise.ir import Atan2


@dataclass(frozen=True)
class ElementaryOp:
    """One factor of a DH transform: rotation ('rz', 'rx') or translation ('tz', 'tx').

    `joint` is the joint index when this factor carries the joint variable.
    """

    kind: str
    value: sp.Expr
    joint: int | None = None


@dataclass(frozen=True)
class Axis:
    """A joint axis in the world frame: unit direction z, a point o on it, the joint type."""

    z: Matrix
    o: Matrix
    revolute: bool


@dataclass(frozen=True)
class Chain:
    """Result of walking the chain: world frames of each link and of the tool, joint axes, and
    the links from the base to the tool's (all of them in a serial chain; one branch in a
    tree, whose other joints do not move the tool)."""

    frames: tuple[tuple[Matrix, Matrix], ...]
    tool: tuple[Matrix, Matrix]
    axes: tuple[Axis, ...]
    path: tuple[int, ...]


def link_ops(robot: Robot, q: Sequence[sp.Symbol]) -> list[list[ElementaryOp]]:
    """The elementary factors of each T(parent, i), in order (standard or modified DH; a
    tree's modified rows begin with Rz(gamma) Tz(b) when those are not zero)."""
    result = []
    for i, link in enumerate(robot.links):
        revolute = link.joint == "revolute"
        theta = ElementaryOp(
            "rz", q[i] + link.theta if revolute else link.theta, i if revolute else None
        )
        d = ElementaryOp("tz", link.d if revolute else q[i] + link.d, None if revolute else i)
        a = ElementaryOp("tx", link.a)
        alpha = ElementaryOp("rx", link.alpha)
        if robot.convention == "standard":
            result.append([theta, d, a, alpha])
            continue
        # a tree's turn and shift about the parent's z (Khalil-Kleinfinger), when it has them
        tree = [ElementaryOp("rz", link.gamma), ElementaryOp("tz", link.b)]
        result.append([op for op in tree if op.value != 0] + [alpha, a, theta, d])
    return result


def placement_ops(placement: Placement) -> list[ElementaryOp]:
    """A base or tool placement as factors: translation xyz, then Rz(yaw) Ry(pitch) Rx(roll)."""
    x, y, z = placement.xyz
    roll, pitch, yaw = placement.rpy
    ops = [ElementaryOp("tx", x), ElementaryOp("ty", y), ElementaryOp("tz", z)]
    ops += [ElementaryOp("rz", yaw), ElementaryOp("ry", pitch), ElementaryOp("rx", roll)]
    return [op for op in ops if op.value != 0]


def rotation(kind: str, c: sp.Expr, s: sp.Expr) -> Matrix:
    """Elementary rotation matrix about x, y or z with cosine c and sine s."""
    if kind == "rx":
        return Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])
    if kind == "ry":
        return Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


_UNIT = {"tx": 0, "ty": 1, "tz": 2}


def _cos_sin_of_sum(angles: Sequence[sp.Expr], direct: bool) -> tuple[sp.Expr, sp.Expr]:
    """cos and sin of a sum of angles: by the addition formulas, sharing each angle's trig,
    or `direct`ly of the summed angle (cheaper where the single angles' trig is not needed
    elsewhere: 1 add instead of 4 mul and 2 add, with as many trig calls)."""
    if direct:
        total = sp.Add(*angles)
        return sp.cos(total), sp.sin(total)
    c, s = sp.cos(angles[0]), sp.sin(angles[0])
    for angle in angles[1:]:
        ca, sa = sp.cos(angle), sp.sin(angle)
        c, s = c * ca - s * sa, s * ca + c * sa
    return c, s


class _ForwardWalker:
    """Walks elementary factors left to right, keeping R and p of the current frame.

    With `merge_parallel`, successive z rotations separated only by translations are
    combined into one rotation of the summed angle (parallel axes, thesis 2.5.3), so e.g.
    R03 = R01 Rz(q2+q3) with cos/sin(q2+q3) computed once from those of q2 and q3.
    """

    def __init__(
        self,
        merge_parallel: bool,
        direct_sums: bool = False,
        name: Callable[[sp.Expr], sp.Expr] | None = None,
    ) -> None:
        self.merge = merge_parallel
        self.direct = direct_sums
        self.name = name
        self.anchor: Matrix = sp.eye(3)
        self.pending: list[sp.Expr] = []
        self.p: Matrix = sp.zeros(3, 1)
        self._cache: Matrix | None = None

    def copy(self) -> _ForwardWalker:
        """A walker in the same state that walks on independently (a tree's branch)."""
        twin = copy.copy(self)
        twin.pending = list(self.pending)
        return twin

    @property
    def R(self) -> Matrix:
        if not self.pending:
            return self.anchor
        if self._cache is None:
            c, s = _cos_sin_of_sum(self.pending, self.direct)
            self._cache = self.anchor * rotation("rz", c, s)
        return self._cache

    def apply(self, op: ElementaryOp) -> None:
        if op.kind in _UNIT:
            if op.value != 0:
                column = self.anchor[:, 2] if op.kind == "tz" else self.R[:, _UNIT[op.kind]]
                self.p = self.p + column * op.value
                if self.name is not None:
                    self.p = self.p.applyfunc(self.name)
        elif op.kind == "rz" and self.merge:
            if op.value != 0:
                self.pending.append(op.value)
                self._cache = None
        elif op.value != 0:
            current = self.R
            self.anchor = current * rotation(op.kind, sp.cos(op.value), sp.sin(op.value))
            if self.name is not None:
                self.anchor = self.anchor.applyfunc(self.name)
            self.pending = []
            self._cache = None


def walk_chain(
    robot: Robot,
    q: Sequence[sp.Symbol],
    merge_parallel: bool = True,
    direct_sums: bool = False,
    name: Callable[[sp.Expr], sp.Expr] | None = None,
) -> Chain:
    """World frames of every link and of the tool, and every joint axis, for joint symbols q;
    with `direct_sums`, merged rotations take cos and sin of the summed angle itself; with
    `name` (without merging), every entry of R and p named after each factor (on-the-fly
    substitution: sizes grow as the chain, not exponentially on general twists)."""
    root = _ForwardWalker(merge_parallel, direct_sums, name)
    for op in placement_ops(robot.base):
        root.apply(op)
    walkers: list[_ForwardWalker] = []
    axes: list[Axis | None] = [None] * robot.n
    for ops, parent in zip(link_ops(robot, q), robot.parents, strict=True):
        # a tree's link starts from its parent's frame (a chain's from the link before)
        walker = (root if parent < 0 else walkers[parent]).copy()
        for op in ops:
            if op.joint is not None:
                # The joint's axis is the current z axis; rotations and translations along z
                # keep both the axis and the line it lies on.
                axes[op.joint] = Axis(walker.anchor[:, 2], walker.p, op.kind == "rz")
            walker.apply(op)
        walkers.append(walker)
    tool = walkers[-1].copy()
    for op in placement_ops(robot.tool):
        tool.apply(op)
    assert all(axis is not None for axis in axes)
    return Chain(
        tuple((w.R, w.p) for w in walkers),
        (tool.R, tool.p),
        tuple(a for a in axes if a is not None),
        robot.path(robot.n - 1),
    )


def homogeneous(R: Matrix, p: Matrix) -> Matrix:
    """4x4 homogeneous transform from rotation R and translation p."""
    return Matrix.vstack(Matrix.hstack(R, p), Matrix([[0, 0, 0, 1]]))


def link_transform(robot: Robot, q: Sequence[sp.Symbol], i: int) -> tuple[Matrix, Matrix]:
    """R and p of the elementary transform T(i-1,i)."""
    return product_of(link_ops(robot, q)[i])


def link_transform_inverse(robot: Robot, q: Sequence[sp.Symbol], i: int) -> tuple[Matrix, Matrix]:
    """R and p of T(i-1,i)^-1 as the product of the inverted factors in reverse order, so
    no cos^2 + sin^2 appears (R^T p would leave it unsimplified)."""
    ops = link_ops(robot, q)[i]
    return product_of([ElementaryOp(op.kind, -op.value, op.joint) for op in reversed(ops)])


def product_of(ops: Sequence[ElementaryOp]) -> tuple[Matrix, Matrix]:
    """R and p of a product of elementary factors (no merging of rotations)."""
    walker = _ForwardWalker(merge_parallel=False)
    for op in ops:
        walker.apply(op)
    return walker.R, walker.p


def cross(a: Matrix, b: Matrix) -> Matrix:
    """Cross product of two 3-vectors, written out so exact zeros drop out."""
    return Matrix(
        [
            _times(a[1], b[2]) - _times(a[2], b[1]),
            _times(a[2], b[0]) - _times(a[0], b[2]),
            _times(a[0], b[1]) - _times(a[1], b[0]),
        ]
    )


def matmul(A: Matrix, B: Matrix) -> Matrix:
    """A B with the products of exact zeros skipped. The same expressions as sympy's A * B,
    which multiplies zeros out, and 0 * expr asks whether expr is finite, a walk of the
    whole of a large expression (a third of the dynamics' generation time)."""
    return Matrix(
        A.rows,
        B.cols,
        lambda i, j: sp.Add(
            *[A[i, k] * B[k, j] for k in range(A.cols) if A[i, k] != 0 and B[k, j] != 0]
        ),
    )


def scaled(c: sp.Expr, A: Matrix) -> Matrix:
    """c A, exact zero for c = 0 (see matmul)."""
    return sp.zeros(A.rows, A.cols) if c == 0 else A.applyfunc(lambda x: _times(c, x))


def _times(x: sp.Expr, y: sp.Expr) -> sp.Expr:
    return sp.Integer(0) if x == 0 or y == 0 else x * y


def jacobian_world(chain: Chain) -> Matrix:
    """Geometric Jacobian [v; w] of the tool point in the world frame (thesis eq. 3.1):
    revolute column [z x (p - o); z], prismatic column [z; 0]."""
    p = chain.tool[1]
    columns = []
    moving = set(chain.path)
    for j, axis in enumerate(chain.axes):
        if j not in moving:  # a joint on another branch of a tree
            columns.append(sp.zeros(6, 1))
        elif axis.revolute:
            columns.append(Matrix.vstack(cross(axis.z, p - axis.o), axis.z))
        else:
            columns.append(Matrix.vstack(axis.z, sp.zeros(3, 1)))
    return Matrix.hstack(*columns)


def jacobian_tool_rotated(chain: Chain) -> Matrix:
    """Geometric Jacobian in the tool frame as blockdiag(R^T, R^T) times the world one."""
    Rt = chain.tool[0].T
    J = jacobian_world(chain)
    return Matrix.vstack(Rt * J[:3, :], Rt * J[3:, :])


def jacobian_tool_backward(robot: Robot, q: Sequence[sp.Symbol]) -> Matrix:
    """Geometric Jacobian in the tool frame by a backward pass over the links from the tool
    to the base: for each joint, the tool pose U in the frame where the joint acts gives
    w = U_R^T e_z and v = U_R^T (e_z x U_p)."""
    R: Matrix = sp.eye(3)
    p: Matrix = sp.zeros(3, 1)
    for op in reversed(placement_ops(robot.tool)):
        R, p = _premultiply(op, R, p)
    columns: list[Matrix | None] = [sp.zeros(6, 1)] * robot.n  # a tree's other branches: 0
    ops_of = link_ops(robot, q)
    for ops in (ops_of[j] for j in reversed(robot.path(robot.n - 1))):
        for op in reversed(ops):
            R, p = _premultiply(op, R, p)
            if op.joint is not None:
                w = R[2, :].T
                if op.kind == "rz":
                    v = R.T * Matrix([-p[1], p[0], 0])
                    columns[op.joint] = Matrix.vstack(v, w)
                else:
                    columns[op.joint] = Matrix.vstack(w, sp.zeros(3, 1))
    return Matrix.hstack(*[c for c in columns if c is not None])


def _premultiply(op: ElementaryOp, R: Matrix, p: Matrix) -> tuple[Matrix, Matrix]:
    if op.kind in _UNIT:
        offset = sp.zeros(3, 1)
        offset[_UNIT[op.kind]] = op.value
        return R, p + offset
    rot = rotation(op.kind, sp.cos(op.value), sp.sin(op.value))
    return rot * R, rot * p


def rpy_angles(R: Matrix) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """Roll, pitch, yaw with R = Rz(yaw) Ry(pitch) Rx(roll); pitch in [-pi/2, pi/2].

    yaw = atan2(R10, R00); pitch and roll are then read from Rz(yaw)^T R = Ry(pitch) Rx(roll)
    (first column (cp, 0, -sp); second and third give cr and sr), so the three angles always
    describe R exactly, also at pitch = +-pi/2 where yaw alone is arbitrary (0 when R00 = R10
    = 0 exactly) and roll takes the rest.
    """
    yaw = Atan2(R[1, 0], R[0, 0])
    cy, sy = sp.cos(yaw), sp.sin(yaw)
    pitch = Atan2(-R[2, 0], cy * R[0, 0] + sy * R[1, 0])
    roll = Atan2(sy * R[0, 2] - cy * R[1, 2], cy * R[1, 1] - sy * R[0, 1])
    return roll, pitch, yaw


def rpy_cos_pitch_squared(R: Matrix) -> sp.Expr:
    """cos(pitch)^2 = R00^2 + R10^2: zero at the roll-pitch-yaw singularity."""
    return R[0, 0] ** 2 + R[1, 0] ** 2


def analytic_jacobian(R: Matrix, J: Matrix) -> Matrix:
    """Derivatives of (x, y, z, roll, pitch, yaw) w.r.t. q (thesis eq. 3.4) from the
    geometric Jacobian J: w = E(rpy) d(rpy)/dt with E = [ez, Rz(yaw) ey, Rz(yaw)Ry(pitch) ex]
    ordered (roll, pitch, yaw); E^-1 written with cos(pitch) = sqrt(R00^2 + R10^2),
    cos(yaw) = R00/cos(pitch), sin(yaw) = R10/cos(pitch), sin(pitch) = -R20."""
    n2 = rpy_cos_pitch_squared(R)
    cp = sp.sqrt(n2)
    roll_rate, pitch_rate, yaw_rate = [], [], []
    for j in range(J.shape[1]):
        wx, wy, wz = J[3, j], J[4, j], J[5, j]
        u = R[0, 0] * wx + R[1, 0] * wy
        roll_rate.append(u / n2)
        pitch_rate.append((R[0, 0] * wy - R[1, 0] * wx) / cp)
        yaw_rate.append(wz - R[2, 0] * u / n2)
    rows = [
        J[0, :],
        J[1, :],
        J[2, :],
        Matrix([roll_rate]),
        Matrix([pitch_rate]),
        Matrix([yaw_rate]),
    ]
    return Matrix.vstack(*rows)
