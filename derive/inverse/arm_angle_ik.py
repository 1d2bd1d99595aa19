"""Closed-form inverse kinematics of a 7-joint arm with a spherical shoulder, a revolute
elbow and a spherical wrist (S-R-S, the KUKA iiwa's class) in the arm angle psi, the
elbow's rotation about the shoulder-wrist line: standard DH, seven revolute joints,
a1..a6 = 0, d2 = d4 = d6 = 0, alpha1..alpha6 = +-pi/2 with alpha2 = -alpha1 and
alpha6 = -alpha5 (any d1, d3, d5, d7, a7, alpha7, theta offsets). Derived from the
geometry (the structure of Shimizu et al., IEEE T-RO 24(5), 2008); the harness checks
FK(IK(T, psi)) = T on every branch and the meaning of psi with the reference kinematics.

With S = (0, 0, d1) the shoulder and W the wrist centre (frame 6's origin, d7 behind the
flange along z6):
  elbow:     |W - S|^2 = d3^2 + d5^2 - 2 d3 d5 s3 s4 cos th4 (s_i = sin alpha_i), two roots;
  reference: the arm with th3 = 0 is planar, S->W in frame 2 is v0 = (d5 s4 sin th4, 0,
             d3 - d5 s3 s4 cos th4), and R02 = Rz(th1) Ry(-s1 th2) turns it onto S->W:
             th1_0 = atan2(y, x), then th2_0 in the vertical plane;
  shoulder:  every R03 that keeps W is R03 = Ru(psi) R03_0 (u along S->W), and
             Ms = R03 Rx(alpha3)^T = Rz(th1) Ry(-s1 th2) Rz(th3), a ZYZ set, two roots;
  wrist:     Mw = R04^T R6 = Rz(th5) Ry(-s5 th6) Rz(th7) (R6: frame 7 without its constant
             Tx(a7) Rx(alpha7) tail), two roots.
psi = 0 is the elbow of the same arm with th3 = 0 (in the vertical plane through S and W);
positive psi turns the elbow about S->W by the right-hand rule. Every Ms and Mw entry is
A sin psi + B cos psi + C, so each joint reaches a limit where a sinusoid in psi vanishes:
the arm-angle range of a branch is the interval about psi up to the nearest such root.
Branch k = 4 s + 2 e + w (s shoulder, e elbow, w wrist; a 0 bit takes the + root).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import sympy as sp
from sympy import Matrix

from derive.inverse.selections import (
    LIMIT_TOL,
    REACH_TOL,
    WRIST_TOL,
    clamp_sqrt,
    positive,
    sinusoid_roots,
    zyz_angles,
)
from derive.kinematics import chain as kin
from derive.model.robot import Link, Robot
from derive.optimise.ir import Atan2, Select

Namer = Callable[[str, sp.Expr], sp.Expr]
# joint values, then 0/1 flags: within reach, at a shoulder or wrist singularity
Solution = tuple[list[sp.Expr], sp.Expr, sp.Expr]
HALF = sp.Rational(1, 2)
HALF_PI = sp.pi / 2
TWO_PI = 2 * sp.pi


def arm_angle_reason(robot: Robot) -> str | None:
    """Why the S-R-S closed form in the arm angle does not apply (robot in standard DH)."""
    links = robot.links
    if robot.n != 7 or any(link.joint != "revolute" for link in links):
        return "it has 7 revolute joints"
    if any(links[i].a != 0 for i in range(6)):
        return "a1..a6 = 0"
    if any(links[i].d != 0 for i in (1, 3, 5)):
        return "d2 = d4 = d6 = 0"
    if links[2].d == 0 or links[4].d == 0:
        return "d3 and d5 are not zero"
    if any(abs(links[i].alpha) != HALF_PI for i in range(6)):
        return "alpha1..alpha6 are +-pi/2"
    if links[1].alpha != -links[0].alpha or links[5].alpha != -links[4].alpha:
        return "alpha2 = -alpha1 and alpha6 = -alpha5"
    return None


@dataclass(frozen=True)
class _Elbow:
    """One elbow root: th4 and the shoulder's and wrist's matrices Ms, Mw as A sin psi +
    B cos psi + C, each a triple (A, B, C)."""

    theta4: sp.Expr
    elbow_arg: sp.Expr
    reference: Matrix  # R02 of the reference arm (th3 = 0)
    shoulder: tuple[Matrix, Matrix, Matrix]
    wrist: tuple[Matrix, Matrix, Matrix]


@dataclass(frozen=True)
class _Root:
    """A root psi_r of a limit equation: its offset from psi in (0, 2 pi], a 0/1 flag for
    being a limit crossing, and sin psi_r, cos psi_r."""

    delta: sp.Expr
    genuine: sp.Expr
    sin: sp.Expr
    cos: sp.Expr


class ArmAnglePose:
    """The closed form for one pose (R, p) of frame 7 in frame 0 (base and tool removed):
    its shoulder-wrist line and both elbow roots, shared by the branches, the arm-angle
    ranges and the reference arm angle of a q_ref."""

    def __init__(self, robot: Robot, R: Matrix, p: Matrix, name: Namer) -> None:
        self.robot = robot
        self._name = name
        self._named: dict[str, sp.Expr] = {}
        links = robot.links
        # frame 7 = frame 6' Tx(a7) Rx(alpha7); frame 6' follows Rz(th7) Tz(d7), z axis z6
        tail = [kin.ElementaryOp("rx", -links[6].alpha), kin.ElementaryOp("tx", -links[6].a)]
        Ri, pi = kin.product_of(tail)
        self.R6 = R * Ri
        O6 = R * pi + p
        x = [O6[i] - links[6].d * self.R6[i, 2] - (links[0].d if i == 2 else 0) for i in range(3)]
        self.x = [self.once(f"x{i}", x[i]) for i in range(3)]
        self.length2 = self.once("l2", sum((v**2 for v in self.x), sp.Integer(0)))
        inverse = self.once("il", 1 / sp.sqrt(Select(self.length2, self.length2, sp.Integer(1))))
        self.u = Matrix([self.once(f"u{i}", v * inverse) for i, v in enumerate(self.x)])
        self._elbows: dict[int, _Elbow] = {}

    def once(self, label: str, value: sp.Expr) -> sp.Expr:
        """A named intermediate result, made once per label."""
        if label not in self._named:
            self._named[label] = self._name(f"srs_{label}", value)
        return self._named[label]

    def elbow(self, e_sign: int) -> _Elbow:
        """Elbow root e_sign (+1, -1), made once."""
        if e_sign not in self._elbows:
            self._elbows[e_sign] = self._make_elbow(e_sign)
        return self._elbows[e_sign]

    def _make_elbow(self, e_sign: int) -> _Elbow:
        links = self.robot.links
        tag = "p" if e_sign > 0 else "m"
        d3, d5 = links[2].d, links[4].d
        s3, s4a = sp.sin(links[2].alpha), sp.sin(links[3].alpha)
        c4 = self.once(f"c4{tag}", (d3**2 + d5**2 - self.length2) / (2 * d3 * d5 * s3 * s4a))
        elbow_arg = 1 - c4**2
        s4 = self.once(f"s4{tag}", e_sign * clamp_sqrt(elbow_arg))
        reference = self.reference_rotation(c4, s4, tag)
        # Ru(psi) = u u^T + sin psi [u]x + cos psi (I - u u^T) (Rodrigues), Ms = Ru R02_ref
        u = self.u
        ux = Matrix([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
        C = u * u.T * reference
        parts = (ux * reference, reference - C, C)
        shoulder = tuple(self._matrix(f"{t}{tag}", M) for M, t in zip(parts, "ABC", strict=True))
        # Mw = R04^T R6 = R34^T Rx(alpha3)^T Ms^T R6, R34 = Rz(th4) Rx(alpha4): linear in Ms
        a3, a4 = links[2].alpha, links[3].alpha
        R34 = kin.rotation("rz", c4, s4) * kin.rotation("rx", sp.cos(a4), sp.sin(a4))
        left = R34.T * kin.rotation("rx", sp.cos(a3), -sp.sin(a3))
        wrist = tuple(left * M.T * self.R6 for M in shoulder)
        return _Elbow(Atan2(s4, c4), elbow_arg, reference, shoulder, wrist)

    def _matrix(self, label: str, M: Matrix) -> Matrix:
        return Matrix(
            3, 3, lambda i, j: M[i, j] if M[i, j] == 0 else self.once(f"{label}{i}{j}", M[i, j])
        )

    def reference_rotation(self, c4: sp.Expr, s4: sp.Expr, tag: str) -> Matrix:
        """R02 = Rz(th1_0) Ry(phi) of the reference arm (th3 = 0, elbow cos and sin c4, s4)
        that turns v0 (S->W in frame 2) onto S->W."""
        links = self.robot.links
        d3, d5 = links[2].d, links[4].d
        s3, s4a = sp.sin(links[2].alpha), sp.sin(links[3].alpha)
        vx, vz = d5 * s4a * s4, d3 - d5 * s3 * s4a * c4
        x, y, z = self.x
        rho2 = self.once("rho2", x**2 + y**2)
        rho = self.once("rho", sp.sqrt(rho2))
        # th1_0 = atan2(y, x) as cosine and sine (th1_0 = 0 with W on axis 1)
        inverse = self.once("irho", 1 / Select(rho2, rho, sp.Integer(1)))
        c1 = self.once("c1r", Select(rho2, x * inverse, sp.Integer(1)))
        s1 = self.once("s1r", y * inverse)
        # Ry(phi) (vx, vz) = (rho, z): a rotation by -phi in the (x, z) plane
        phi = self.once(f"phi{tag}", Atan2(rho * vz - z * vx, rho * vx + z * vz))
        return kin.rotation("rz", c1, s1) * kin.rotation("ry", sp.cos(phi), sp.sin(phi))

    def branches(
        self, psi: dict[int, sp.Expr], singular: tuple[sp.Expr, sp.Expr]
    ) -> list[Solution]:
        """The 8 (q, reach, singular) at arm angle psi[e] for elbow root e (+1, -1); at a
        shoulder (wrist) singularity q1 (q5) takes singular[0] (singular[1])."""
        return [self.branch(k, psi[_elbow_sign(k)], singular) for k in range(8)]

    def branch(self, k: int, psi: sp.Expr, singular: tuple[sp.Expr, sp.Expr]) -> Solution:
        """Branch k at arm angle psi: (q, reach, singular)."""
        links = self.robot.links
        s_sign, e_sign, w_sign = (1 - 2 * ((k >> b) & 1) for b in (2, 1, 0))
        elbow = self.elbow(e_sign)
        s, c = sp.sin(psi), sp.cos(psi)
        shoulder = zyz_angles(_at(elbow.shoulder, s, c), s_sign, links[0].theta + singular[0])
        wrist = zyz_angles(_at(elbow.wrist, s, c), w_sign, links[4].theta + singular[1])
        thetas = [
            shoulder.a,
            -sp.sign(links[0].alpha) * shoulder.b,
            shoulder.c,
            elbow.theta4,
            wrist.a,
            -sp.sign(links[4].alpha) * wrist.b,
            wrist.c,
        ]
        q = [t - link.theta for t, link in zip(thetas, links, strict=True)]
        reach = positive(elbow.elbow_arg + REACH_TOL)
        return q, reach, 1 - shoulder.regular * wrist.regular

    def rates(self, k: int, psi: sp.Expr) -> list[sp.Expr]:
        """d theta / d psi of branch k's joints (0 where a ZYZ set is singular): with M =
        A sin psi + B cos psi + C, a pivot atan2(N, D) has rate (N' D - N D') / (N^2 + D^2)
        and the hinge cos b = M22 has b' = -M22' / sin b."""
        links = self.robot.links
        s_sign, e_sign, w_sign = (1 - 2 * ((k >> b) & 1) for b in (2, 1, 0))
        elbow = self.elbow(e_sign)
        s, c = sp.sin(psi), sp.cos(psi)
        rates: list[sp.Expr] = []
        for parts, sign, first in ((elbow.shoulder, s_sign, 0), (elbow.wrist, w_sign, 4)):
            A, B, C = parts
            M, dM = A * s + B * c + C, A * c - B * s
            sb2 = M[0, 2] ** 2 + M[1, 2] ** 2
            safe = Select(sb2 - WRIST_TOL, sb2, sp.Integer(1))
            regular = positive(sb2 - WRIST_TOL)
            # a = atan2(M12, M02), c = atan2(M21, -M20), b' = -M22' / (sign sqrt(sb2))
            da = (dM[1, 2] * M[0, 2] - M[1, 2] * dM[0, 2]) / safe
            db = -dM[2, 2] / (sign * sp.sqrt(safe))
            dc = (M[2, 1] * dM[2, 0] - dM[2, 1] * M[2, 0]) / safe
            sigma = -sp.sign(links[first].alpha)
            rates += [regular * da, regular * sigma * db, regular * dc]
            if first == 0:
                rates.append(sp.Integer(0))  # th4 does not move with psi
        return rates

    def angle_of(self, q1: sp.Expr, q2: sp.Expr, e_sign: int) -> sp.Expr:
        """The arm angle, about this pose's S->W, of the elbow that joints 1 and 2 at
        (q1, q2) place, from the reference elbow of elbow root e_sign."""
        return angle_about(self.robot, self.u, self.elbow(e_sign).reference, q1, q2)

    def ranges(self, psi: sp.Expr) -> list[tuple[sp.Expr, sp.Expr]]:
        """Per branch, the interval [lo, hi] about psi over which the branch's joints stay
        within their limits: up to the nearest root of a limit equation on each side
        (psi -+ pi when there is none)."""
        links = self.robot.links
        sp_, cp = sp.sin(psi), sp.cos(psi)
        ranges = []
        for k in range(8):
            s_sign, e_sign, w_sign = (1 - 2 * ((k >> b) & 1) for b in (2, 1, 0))
            elbow = self.elbow(e_sign)
            roots: list[_Root] = []
            for parts, sign, first in ((elbow.shoulder, s_sign, 0), (elbow.wrist, w_sign, 4)):
                # th_first = atan2(w M12, w M02), th_first+1 = sigma b, th_first+2 =
                # atan2(w M21, -w M20) (zyz_angles)
                roots += _pivot_roots(parts, sign, ((1, 2), 1), ((0, 2), 1), links[first], sp_, cp)
                sigma = -sp.sign(links[first].alpha)
                roots += _hinge_roots(parts, sign, sigma, links[first + 1], sp_, cp)
                roots += _pivot_roots(
                    parts, sign, ((2, 1), 1), ((2, 0), -1), links[first + 2], sp_, cp
                )
            up: sp.Expr = TWO_PI
            down: sp.Expr = TWO_PI
            found: sp.Expr = sp.Integer(0)
            for i, root in enumerate(roots):
                delta = self.once(f"r{k}_{i}", root.delta)
                genuine = self.once(f"g{k}_{i}", root.genuine)
                back = TWO_PI - delta
                nearer = Select(up - delta, delta, up)
                up = self.once(f"up{k}_{i}", Select(genuine - HALF, nearer, up))
                down = self.once(
                    f"dn{k}_{i}", Select(genuine - HALF, Select(down - back, back, down), down)
                )
                found = found + genuine
            none = positive(HALF - found)
            lo = Select(none - HALF, psi - sp.pi, psi - down)
            ranges.append((lo, Select(none - HALF, psi + sp.pi, psi + up)))
        return ranges


def _elbow_sign(k: int) -> int:
    """The elbow root (+1, -1) of branch k = 4 s + 2 e + w."""
    return 1 - 2 * ((k >> 1) & 1)


def _at(parts: tuple[Matrix, Matrix, Matrix], s: sp.Expr, c: sp.Expr) -> Matrix:
    A, B, C = parts
    return A * s + B * c + C


def angle_about(robot: Robot, u: Matrix, reference: Matrix, q1: sp.Expr, q2: sp.Expr) -> sp.Expr:
    """psi with Ru(psi) e0 = e: e0, e the reference arm's and (q1, q2)'s upper-arm
    directions z2 with their components along u removed."""
    links = robot.links
    th1 = q1 + links[0].theta
    phi = -sp.sign(links[0].alpha) * (q2 + links[1].theta)
    z2 = kin.rotation("rz", sp.cos(th1), sp.sin(th1)) * Matrix([sp.sin(phi), 0, sp.cos(phi)])
    z2_ref = reference[:, 2]
    e0 = z2_ref - u * (u.T * z2_ref)[0]
    e = z2 - u * (u.T * z2)[0]
    return Atan2((u.T * kin.cross(e0, e))[0], (e0.T * e)[0])


def arm_angle_of(robot: Robot, q: Sequence[sp.Expr], name: Namer) -> sp.Expr:
    """The arm angle of configuration q: of its own elbow th4 about its own S->W."""
    ops = kin.link_ops(robot, q)
    R, p = kin.product_of([op for link in ops for op in link])
    pose = ArmAnglePose(robot, R, p, name)
    theta4 = q[3] + robot.links[3].theta
    reference = pose.reference_rotation(sp.cos(theta4), sp.sin(theta4), "q")
    return angle_about(robot, pose.u, reference, q[0], q[1])


def _sinusoid_roots(
    alpha: sp.Expr, beta: sp.Expr, gamma: sp.Expr, sp_: sp.Expr, cp: sp.Expr
) -> list[_Root]:
    """The roots psi_r of alpha sin psi_r + beta cos psi_r + gamma = 0: psi_r = phi0 -+ A,
    cos phi0 = beta / r, sin phi0 = alpha / r, cos A = -gamma / r (r^2 = alpha^2 + beta^2),
    with sin and cos written out (no trigonometric call) and the offset from psi."""
    solved = sinusoid_roots(alpha, beta, gamma)
    exists = positive(solved.r2 - REACH_TOL) * positive(solved.argument)
    roots = []
    for s_r, c_r in solved.roots:
        # offset psi_r - psi in (-pi, pi], then (0, 2 pi]
        offset = Atan2(s_r * cp - c_r * sp_, c_r * cp + s_r * sp_)
        roots.append(_Root(Select(offset, offset, offset + TWO_PI), exists, s_r, c_r))
    return roots


def _pivot_roots(
    parts: tuple[Matrix, Matrix, Matrix],
    sign: int,
    numerator: tuple[tuple[int, int], int],
    denominator: tuple[tuple[int, int], int],
    link: Link,
    sp_: sp.Expr,
    cp: sp.Expr,
) -> list[_Root]:
    """Limit roots of a pivot joint th = atan2(sign n M[i], sign d M[j]) + (n, d = +-1): th
    = L where N cos L - D sin L = 0 and N sin L + D cos L >= 0 (not L + pi)."""
    (ni, ns), (di, ds) = numerator, denominator
    roots = []
    for limit in (link.limits[0] + link.theta, link.limits[1] + link.theta):
        cl, sl = sp.cos(limit), sp.sin(limit)
        crossing, facing = [], []
        for M in parts:
            N, D = sign * ns * M[ni], sign * ds * M[di]
            crossing.append(N * cl - D * sl)
            facing.append(N * sl + D * cl)
        for root in _sinusoid_roots(crossing[0], crossing[1], crossing[2], sp_, cp):
            at_root = facing[0] * root.sin + facing[1] * root.cos + facing[2]
            genuine = root.genuine * positive(at_root + LIMIT_TOL)
            roots.append(_Root(root.delta, genuine, root.sin, root.cos))
    return roots


def _hinge_roots(
    parts: tuple[Matrix, Matrix, Matrix],
    sign: int,
    sigma: sp.Expr,
    link: Link,
    sp_: sp.Expr,
    cp: sp.Expr,
) -> list[_Root]:
    """Limit roots of a hinge joint th = sigma b, cos b = M[2, 2], b of the branch's sign:
    b reaches a limit value bL of that sign where M[2, 2] = cos bL."""
    A, B, C = parts
    roots = []
    for limit in (link.limits[0] + link.theta, link.limits[1] + link.theta):
        b_limit = sigma * limit
        if sp.sign(b_limit) == sign:
            roots += _sinusoid_roots(A[2, 2], B[2, 2], C[2, 2] - sp.cos(b_limit), sp_, cp)
    return roots
