"""Closed-form inverse kinematics of a 7-joint arm with joint 7 as a given free parameter
(the Franka Panda's class, as IKFast treats redundant arms): standard DH, seven revolute
joints, a spherical shoulder (a1 = a2 = d2 = 0, alpha1 = +-pi/2, alpha2 = -alpha1) and
axes 5 and 6 meeting (a5 = 0, alpha5 = +-pi/2); any offsets of the elbow (d3, a3, d4, a4,
alpha3, alpha4), any d5, d6, a6, alpha6, link 7 and theta offsets. Derived from the geometry
(the idea of He and Liu's Panda solution, 2021: q7 given, the rest follows); the harness
checks FK(IK(T, q7)) = T on every branch and searches numerically for solutions it misses.

With q7 given, frame 6 is known, and with it O5 (on axis 6, a6 and d6 behind O6) and the
axis z5 of joint 6. From the shoulder S = (0, 0, d1):
  elbow:    S->O5 in frame 3 is v(th4) (links 4 and 5), so |O5 - S|^2 = K0 + K1 cos th4 +
            K2 sin th4: two roots;
  shoulder: every R03 taking v(th4) onto O5 - S is Ru(phi) R0 (u along S->O5, R0 one
            of them), and z4 = R03 z4(th4) must make the twist alpha5 with z5:
            z4 . z5 = cos alpha5, a sinusoid in phi: two roots; then
            Ms = R03 Rx(alpha3)^T = Rz(th1) Ry(-s1 th2) Rz(th3), a ZYZ set, two roots;
  wrist:    R46 Rx(alpha6)^T = Rz(th5) Rx(alpha5) Rz(th6) gives th5 from its third column
            and th6 from its third row.
Branch k = 4 s + 2 e + f (s shoulder, e elbow, f the phi root; a 0 bit takes the first).
"""

from __future__ import annotations

from collections.abc import Callable

import sympy as sp
from sympy import Matrix

from derive.inverse.selections import REACH_TOL, positive, sinusoid_roots, zyz_angles
from derive.kinematics import chain as kin
from derive.model.robot import Robot
from derive.optimise.ir import Atan2, Select

Namer = Callable[[str, sp.Expr], sp.Expr]
# joint values, then 0/1 flags: within reach, at the shoulder singularity
Solution = tuple[list[sp.Expr], sp.Expr, sp.Expr]
HALF_PI = sp.pi / 2
FREE = 6  # the given joint: q7


def free_joint_reason(robot: Robot) -> str | None:
    """Why the closed form with q7 given does not apply (robot in standard DH), or None."""
    links = robot.links
    if robot.n != 7 or any(link.joint != "revolute" for link in links):
        return "it has 7 revolute joints"
    if links[0].a != 0 or links[1].a != 0 or links[1].d != 0:
        return "a1 = a2 = d2 = 0 (a spherical shoulder)"
    if abs(links[0].alpha) != HALF_PI or links[1].alpha != -links[0].alpha:
        return "alpha1 = +-pi/2 and alpha2 = -alpha1"
    if links[4].a != 0 or abs(links[4].alpha) != HALF_PI:
        return "a5 = 0 and alpha5 = +-pi/2 (axes 5 and 6 meet at right angles)"
    return None


def _unit(v: Matrix) -> Matrix:
    n2 = (v.T * v)[0]
    return v / sp.sqrt(Select(n2, n2, sp.Integer(1)))


def free_joint_solutions(
    robot: Robot,
    R: Matrix,
    p: Matrix,
    q7: sp.Expr,
    q1_singular: sp.Expr,
    name: Namer,
) -> list[Solution]:
    """The 8 branches for the pose (R, p) of frame 7 in frame 0 with joint 7 at q7; at the
    shoulder singularity (q2 = 0) q1 takes q1_singular."""
    links = robot.links
    named: dict[str, sp.Expr] = {}

    def once(label: str, value: sp.Expr) -> sp.Expr:
        if label not in named:
            named[label] = name(f"fj_{label}", value)
        return named[label]

    def vector(label: str, v: Matrix) -> Matrix:
        return Matrix([once(f"{label}{i}", v[i]) for i in range(3)])

    def matrix(label: str, M: Matrix) -> Matrix:
        return Matrix([[once(f"{label}{i}{j}", M[i, j]) for j in range(3)] for i in range(3)])

    theta7 = q7 + links[6].theta
    # frame 6 = frame 7 T67(th7)^-1
    inverse7 = [
        kin.ElementaryOp(op.kind, -op.value) for op in reversed(_link_ops(robot, 6, theta7))
    ]
    Ri, pi = kin.product_of(inverse7)
    R6 = matrix("r6", R * Ri)
    O6 = vector("o6", R * pi + p)
    # frame 6 = frame 5 Rz(th6) Tz(d6) Tx(a6) Rx(alpha6): x6 is frame 5 Rz(th6)'s x axis
    a6, d6, alpha6 = links[5].a, links[5].d, links[5].alpha
    z5 = R6 * kin.rotation("rx", sp.cos(alpha6), -sp.sin(alpha6))[:, 2]
    w = vector("w", O6 - a6 * R6[:, 0] - d6 * z5 - Matrix([0, 0, links[0].d]))
    w2 = once("wsq", (w.T * w)[0])
    u = vector("u", w / sp.sqrt(Select(w2, w2, sp.Integer(1))))
    z5 = vector("z5", z5)
    # S -> O5 in frame 3 as a function of th4: K0 + K1 cos th4 + K2 sin th4 = |v|^2
    th4 = sp.Symbol("_th4", real=True)
    v3, z4_3 = _forearm_in_frame3(robot, th4)
    norm2 = sp.expand((v3.T * v3)[0])
    at = {x: sp.nsimplify(norm2.subs(th4, x)) for x in (0, sp.pi / 2, sp.pi)}
    K0 = sp.simplify((at[0] + at[sp.pi]) / 2)
    K1 = sp.simplify((at[0] - at[sp.pi]) / 2)
    K2 = sp.simplify(at[sp.pi / 2] - K0)
    elbow = sinusoid_roots(K2, K1, K0 - w2)
    elbow_arg = once("e_arg", elbow.argument)
    solutions = []
    for k in range(8):
        s_sign, e_bit, f_bit = 1 - 2 * ((k >> 2) & 1), (k >> 1) & 1, k & 1
        e_tag, f_tag = f"{e_bit}", f"{e_bit}{f_bit}"
        s4, c4 = (
            once(f"s4{e_tag}", elbow.roots[e_bit][0]),
            once(f"c4{e_tag}", elbow.roots[e_bit][1]),
        )
        v = vector(f"v{e_tag}", v3.subs({sp.cos(th4): c4, sp.sin(th4): s4}))
        g3 = z4_3.subs({sp.cos(th4): c4, sp.sin(th4): s4})
        # R0: the rotation taking frame (v, z4-part) to (u, z5-part)
        a1 = _unit(v)
        a2 = _unit(g3 - a1 * (a1.T * g3)[0])
        b2 = _unit(z5 - u * (u.T * z5)[0])
        A = Matrix.hstack(a1, a2, kin.cross(a1, a2))
        B = Matrix.hstack(u, b2, kin.cross(u, b2))
        R0 = matrix(f"rz{e_tag}", B * A.T)
        g = vector(f"g{e_tag}", R0 * g3)  # z4 at phi = 0
        # z4(phi) . z5 = (u.g)(u.z5) + cos phi (g.z5 - (u.g)(u.z5)) + sin phi (u x g).z5
        ug, uz = (u.T * g)[0], (u.T * z5)[0]
        twist = sinusoid_roots(
            (kin.cross(u, g).T * z5)[0],
            (g.T * z5)[0] - ug * uz,
            ug * uz - sp.cos(links[4].alpha),
        )
        sphi = once(f"sphi{f_tag}", twist.roots[f_bit][0])
        cphi = once(f"cphi{f_tag}", twist.roots[f_bit][1])
        twist_arg = once(f"t_arg{e_tag}", twist.argument)
        Ru = _rodrigues(u, sphi, cphi)
        R03 = matrix(f"r03{f_tag}", Ru * R0)  # frame-3 coordinates to the world's
        alpha3 = links[2].alpha
        Ms = R03 * kin.rotation("rx", sp.cos(alpha3), -sp.sin(alpha3))
        shoulder = zyz_angles(Ms, s_sign, links[0].theta + q1_singular)
        alpha4 = links[3].alpha
        R34 = kin.rotation("rz", c4, s4) * kin.rotation("rx", sp.cos(alpha4), sp.sin(alpha4))
        N = (R03 * R34).T * R6 * kin.rotation("rx", sp.cos(alpha6), -sp.sin(alpha6))
        s5a = sp.sin(links[4].alpha)
        th5 = Atan2(s5a * N[0, 2], -s5a * N[1, 2])
        th6 = Atan2(s5a * N[2, 0], s5a * N[2, 1])
        thetas = [
            shoulder.a,
            -sp.sign(links[0].alpha) * shoulder.b,
            shoulder.c,
            Atan2(s4, c4),
            th5,
            th6,
            theta7,
        ]
        q = [t - link.theta for t, link in zip(thetas, links, strict=True)]
        reach = positive(elbow_arg + REACH_TOL) * positive(twist_arg + REACH_TOL)
        reach = reach * positive(twist.r2 - REACH_TOL)
        solutions.append((q, reach, 1 - shoulder.regular))
    return solutions


def _link_ops(robot: Robot, i: int, theta: sp.Expr) -> list[kin.ElementaryOp]:
    """The factors of standard link i with its joint angle theta (offset included)."""
    link = robot.links[i]
    return [
        kin.ElementaryOp("rz", theta),
        kin.ElementaryOp("tz", link.d),
        kin.ElementaryOp("tx", link.a),
        kin.ElementaryOp("rx", link.alpha),
    ]


def _forearm_in_frame3(robot: Robot, th4: sp.Symbol) -> tuple[Matrix, Matrix]:
    """S->O5 and the axis z4 of joint 5 in frame 3 coordinates, as functions of th4."""
    links = robot.links
    # S in frame 3: frame 3 = frame 2 Rz(th3) Tz(d3) Tx(a3) Rx(alpha3), S = O2
    R23_rest, p23_rest = kin.product_of(
        [
            kin.ElementaryOp("tz", links[2].d),
            kin.ElementaryOp("tx", links[2].a),
            kin.ElementaryOp("rx", links[2].alpha),
        ]
    )
    S3 = -(R23_rest.T * p23_rest)
    R34, p34 = kin.product_of(_link_ops(robot, 3, th4))
    O5 = p34 + R34 * Matrix([0, 0, links[4].d])
    return O5 - S3, R34[:, 2]


def _rodrigues(u: Matrix, s: sp.Expr, c: sp.Expr) -> Matrix:
    """Ru(phi) = cos phi I + sin phi [u]x + (1 - cos phi) u u^T."""
    ux = Matrix([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    return c * sp.eye(3) + s * ux + (1 - c) * u * u.T
