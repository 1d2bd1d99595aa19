"""Inverse differential kinematics of 6-joint arms with a spherical wrist (Pieper's
condition; thesis 3.2): the geometric Jacobian taken at the wrist centre W is block
triangular, J_W = [A 0; B C], so J^-1 follows in closed form from two 3x3 inverses, and
det J = det A det C factors into the shoulder, elbow and wrist singularities.

The class handled (standard DH, every joint revolute): alpha1 = +-pi/2, alpha2 = 0 (axes 2
and 3 parallel), alpha3 = +-pi/2, and axes 4, 5, 6 meeting at W (a4 = a5 = d5 = 0, alpha4 =
+-pi/2, alpha5 = -alpha4, a6 = 0): the PUMA 560 and most anthropomorphic arms.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp
from sympy import Matrix

from derive.kinematics import chain as kin
from derive.model.robot import Robot


@dataclass(frozen=True)
class DecoupledJacobian:
    """Blocks of J_W = [A 0; B C] (world frame), the lever r = p_tool - W, and the factors
    with det A = -sin(alpha1) a2 shoulder elbow, det C = wrist."""

    A: Matrix
    B: Matrix
    C: Matrix
    r: Matrix
    shoulder: sp.Expr
    elbow: sp.Expr
    wrist: sp.Expr
    det_A: sp.Expr


def decoupled_reason(robot: Robot) -> str | None:
    """Why the closed form does not apply to this robot, or None when it does."""
    links = robot.links
    pi2 = sp.pi / 2
    checks = [
        (robot.n == 6, "it has 6 joints"),
        (robot.convention == "standard", "it is in standard DH"),
        (all(link.joint == "revolute" for link in links), "every joint is revolute"),
    ]
    if robot.n == 6:
        checks += [
            (abs(links[0].alpha) == pi2, "alpha1 = +-pi/2"),
            (links[1].alpha == 0, "axes 2 and 3 are parallel (alpha2 = 0)"),
            (abs(links[2].alpha) == pi2, "alpha3 = +-pi/2"),
            (
                links[3].a == 0 and links[4].a == 0 and links[4].d == 0 and links[5].a == 0,
                "axes 4, 5, 6 meet in one point (a4 = a5 = d5 = a6 = 0)",
            ),
            (
                abs(links[3].alpha) == pi2 and links[4].alpha == -links[3].alpha,
                "alpha4 = +-pi/2 and alpha5 = -alpha4",
            ),
            (links[1].a != 0, "a2 is not zero"),
        ]
    for ok, condition in checks:
        if not ok:
            return f"an anthropomorphic arm with a spherical wrist where {condition}"
    return None


def decoupled_jacobian(robot: Robot, q: Sequence[sp.Symbol]) -> DecoupledJacobian:
    """The blocks and singularity factors; the robot must pass decoupled_reason."""
    chain = kin.walk_chain(robot, q, merge_parallel=True)
    W = chain.frames[3][1]  # origin of frame 4 = the wrist centre
    axes = chain.axes
    A = Matrix.hstack(*[kin.cross(axes[i].z, W - axes[i].o) for i in range(3)])
    B = Matrix.hstack(*[axes[i].z for i in range(3)])
    C = Matrix.hstack(*[axes[i].z for i in range(3, 6)])
    ops = kin.link_ops(robot, q)
    # W in frame 1 is (u, v, const): the arm plane of joints 2 and 3 (thesis 2.5.3)
    _, W1 = kin.product_of([*ops[1], *ops[2], *ops[3]])
    theta2 = q[1] + robot.links[1].theta
    shoulder = W1[0] + robot.links[0].a
    elbow = W1[1] * sp.cos(theta2) - W1[0] * sp.sin(theta2)
    # det C = z3 . (z4 x z5), in frame 3 where z3 = e_z
    R34, _ = kin.product_of(ops[3])
    R35, _ = kin.product_of([*ops[3], *ops[4]])
    z4, z5 = R34[:, 2], R35[:, 2]
    wrist = sp.trigsimp(Matrix([0, 0, 1]).dot(kin.cross(z4, z5)))
    det_A = -sp.sin(robot.links[0].alpha) * robot.links[1].a * shoulder * elbow
    return DecoupledJacobian(A, B, C, chain.tool[1] - W, shoulder, elbow, wrist, det_A)


def adjugate(M: Matrix) -> Matrix:
    """Adjugate of a 3x3 matrix (transpose of the cofactors): M adj(M) = det(M) I."""
    return Matrix(
        3,
        3,
        lambda i, j: (
            M[(j + 1) % 3, (i + 1) % 3] * M[(j + 2) % 3, (i + 2) % 3]
            - M[(j + 1) % 3, (i + 2) % 3] * M[(j + 2) % 3, (i + 1) % 3]
        ),
    )


def skew(r: Matrix) -> Matrix:
    """[r]x with [r]x a = r x a."""
    return Matrix([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


@dataclass(frozen=True)
class NamedSteps:
    """Named intermediate matrices (FunctionSpec.definitions) built up step by step."""

    steps: list[tuple[sp.Symbol, sp.Expr]]

    def matrix(self, label: str, M: Matrix) -> Matrix:
        """A matrix of fresh symbols standing for M's entries (zeros stay zeros)."""

        def entry(i: int, j: int) -> sp.Expr:
            if M[i, j] == 0:
                return sp.Integer(0)
            symbol = sp.Symbol(f"_{label}{i}_{j}")
            self.steps.append((symbol, M[i, j]))
            return symbol

        return Matrix(M.rows, M.cols, entry)

    def scalar(self, label: str, value: sp.Expr) -> sp.Symbol:
        symbol = sp.Symbol(f"_{label}")
        self.steps.append((symbol, value))
        return symbol


def jacobian_inverse(d: DecoupledJacobian) -> tuple[Matrix, tuple[tuple[sp.Symbol, sp.Expr], ...]]:
    """J0^-1 of the tool point: with J = S J_W, S = [I -[r]x; 0 I],
    J^-1 = J_W^-1 S^-1 = [A^-1, A^-1 [r]x; -C^-1 B A^-1, C^-1 - C^-1 B A^-1 [r]x],
    A^-1 = adj(A) / det A, C^-1 = adj(C) / det C. Returns the matrix and its named steps."""
    named = NamedSteps([])
    A, B, C = named.matrix("A", d.A), named.matrix("B", d.B), named.matrix("C", d.C)
    r = named.matrix("r", d.r)
    inv_det_A = named.scalar("invdetA", 1 / d.det_A)
    inv_det_C = named.scalar("invdetC", 1 / d.wrist)
    Ai = named.matrix("Ai", adjugate(A) * inv_det_A)
    Ci = named.matrix("Ci", adjugate(C) * inv_det_C)
    CBA = named.matrix("CBA", -(Ci * B * Ai))
    R = skew(r)
    top = Matrix.hstack(Ai, Ai * R)
    bottom = Matrix.hstack(CBA, Ci + CBA * R)
    return Matrix.vstack(top, bottom), tuple(named.steps)
