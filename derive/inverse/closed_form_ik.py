"""Closed-form inverse geometric model of a spherical-wrist arm (thesis 2.6: Paul's method
with kinematic decoupling): every solution branch as expressions with selections (no control
flow), so that C, CasADi and numpy share it. Two arm solvers (ik_reason): the PUMA 560's
class in standard DH (RRR, axes 2 and 3 parallel) by its textbook formulas, and a geometric
one for any arm whose joints 2-3 move the wrist centre in a plane turned by joint 1 (a
revolute joint 3 parallel to axis 2, or a prismatic one across it, as in the Stanford arm),
in either DH convention.

Branch k = 4 s + 2 e + w (bits: s shoulder, e elbow, w wrist; bit 0 takes the + square root):
  shoulder: q1 from the wrist centre's constant offset D from the arm plane, root +-sqrt(r^2-D^2);
  elbow:    anthropomorphic: cos(q3 + beta) = K of the planar two-link arm, sin = +-sqrt(1-K^2);
            geometric: q3 from the distance rho of the wrist centre to axis 2 (prismatic:
            q3 = -e +- sqrt(rho^2 - h^2));
  wrist:    M = Rz(q4) Ry(-sigma q5) Rz(q6) (ZYZ), sin of the middle angle +-.
Square-root arguments are clamped at zero within a tolerance (reach tolerance) and declared
unreachable beyond it; at the wrist singularity q4 is set to a given value (0 in ik, the
reference's q4 in ik_nearest) and q6 takes the rest.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import sympy as sp
from sympy import Matrix

from derive.inverse.arm_angle_ik import arm_angle_reason
from derive.inverse.free_joint_ik import free_joint_reason
from derive.inverse.parallel_axes_ik import ur_reason, ur_solutions
from derive.inverse.scara_ik import scara_reason, scara_solutions
from derive.inverse.selections import LIMIT_TOL, REACH_TOL, clamp_sqrt, positive, zyz_angles
from derive.inverse.spherical_wrist import NamedSteps, decoupled_reason
from derive.kinematics import chain as kin
from derive.kinematics.trig_zero import identically_zero
from derive.model.robot import Link, Robot
from derive.optimise.ir import Atan2, Finite, Select
from derive.spec import Arg, FunctionSpec, Output
from derive.status import STATUS_CODES

BRANCHES = 8
STATUS_VALID = STATUS_CODES["OK"][0]
STATUS_WRIST_SINGULAR = STATUS_CODES["IK_WRIST_SINGULAR"][0]
STATUS_UNREACHABLE = STATUS_CODES["E_UNREACHABLE"][0]
STATUS_LIMITS = STATUS_CODES["E_JOINT_LIMIT"][0]
HALF = sp.Rational(1, 2)

# an arm solver: (shoulder sign, elbow sign) -> (q1, q2, q3) and a 0/1 reachability flag
ArmSolver = Callable[[int, int], tuple[list[sp.Expr], sp.Expr]]
# names an intermediate result (FunctionSpec.definitions), so that the branches' expression
# trees stay small for CSE: (label, expression) -> a symbol standing for it, or the expression
Namer = Callable[[str, sp.Expr], sp.Expr]


def unnamed(label: str, value: sp.Expr) -> sp.Expr:
    """The Namer that names nothing."""
    return value


@dataclass(frozen=True)
class Branch:
    """One IK solution: joint values, and its status (0 valid, 1 valid at the wrist
    singularity, -3 unreachable with q = 0, -4 outside the joint limits with q returned)."""

    q: tuple[sp.Expr, ...]
    status: sp.Expr


def _inverse_placement(ops: Sequence[kin.ElementaryOp]) -> tuple[Matrix, Matrix]:
    return kin.product_of([kin.ElementaryOp(op.kind, -op.value) for op in reversed(ops)])


def _dummy_q() -> list[sp.Symbol]:
    return [sp.Symbol(f"_q{i}", real=True) for i in range(6)]


def _axis(robot: Robot, q: Sequence[sp.Expr], joint: int) -> tuple[Matrix, Matrix]:
    """Direction and a point of a joint's axis in frame 0 (the DH base frame)."""
    ops = kin.link_ops(robot, q)
    prefix = [op for link in ops[:joint] for op in link]
    for op in ops[joint]:
        if op.joint == joint:
            break
        prefix.append(op)
    R, p = kin.product_of(prefix)
    return R[:, 2], p


def _wrist_centre_at(robot: Robot, q: Sequence[sp.Expr]) -> Matrix:
    """Origin of frame 5 in frame 0: the wrist centre when axes 4, 5, 6 meet there."""
    ops = kin.link_ops(robot, q)
    return kin.product_of([op for link in ops[:5] for op in link])[1].applyfunc(sp.trigsimp)


def _wrist_reason(robot: Robot) -> str | None:
    """Why the last three axes are not a spherical wrist that the ZYZ extraction handles."""
    links = robot.links
    q = _dummy_q()
    W = _wrist_centre_at(robot, q)
    if W.free_symbols & {q[3], q[4]}:
        return "axes 4 and 5 meet at the origin of frame 5"
    z6, o6 = _axis(robot, q, 5)
    if not all(identically_zero(c) for c in kin.cross(z6, o6 - W)):
        return "axis 6 passes through the wrist centre"
    first, second = (links[3], links[4]) if robot.convention == "standard" else (links[4], links[5])
    if abs(first.alpha) != sp.pi / 2 or second.alpha != -first.alpha:
        return "the wrist twists are +-pi/2 and opposite"
    if any(link.joint != "revolute" for link in links[3:]):
        return "joints 4, 5, 6 are revolute"
    return None


@functools.lru_cache(maxsize=64)  # pure in the robot, and slow (trigsimp)
def planar_reason(robot: Robot) -> str | None:
    """Why the geometric solver does not apply, or None: joints R R (R or P), axis 1 the z
    axis of frame 0, axis 2 perpendicular to it, joint 3 moving the wrist centre in the plane
    across axis 2 (a revolute axis 3 parallel to axis 2, or a prismatic one across it), the
    wrist centre's offset from that plane constant, and a spherical wrist."""
    kinds = tuple(link.joint for link in robot.links[:3])
    if robot.n != 6 or kinds[:2] != ("revolute", "revolute"):
        return "it has 6 joints, the first two revolute"
    geometry = _planar_geometry(robot)
    return geometry if isinstance(geometry, str) else _wrist_reason(robot)


@dataclass(frozen=True)
class _Planar:
    """The arm at theta1 = 0: the wrist centre's offset D along y, and in the x-z plane
    P(q2, q3) - o2 = Ry(sign2 q2) v(q3), with v(q3) = a + Ry(sign3 q3) b (revolute joint 3,
    a from axis 2 to axis 3, b from axis 3 to the wrist centre) or v(q3) = a + q3 b (prismatic,
    b the unit direction of axis 3). Vectors are (x, z) pairs."""

    o2: tuple[sp.Expr, sp.Expr]
    sign2: int
    D: sp.Expr
    prismatic: bool
    sign3: int
    a: tuple[sp.Expr, sp.Expr]
    b: tuple[sp.Expr, sp.Expr]

    def v(self, q3: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
        (ax, az), (bx, bz) = self.a, self.b
        if self.prismatic:
            return ax + q3 * bx, az + q3 * bz
        c, s = sp.cos(self.sign3 * q3), sp.sin(self.sign3 * q3)
        return ax + bx * c + bz * s, az - bx * s + bz * c


def _xz(v: Matrix) -> tuple[sp.Expr, sp.Expr]:
    return sp.simplify(v[0]), sp.simplify(v[2])


def _unit_y(z: Matrix) -> int:
    """+1 or -1 if z = +-e_y, else 0."""
    z = z.applyfunc(sp.simplify)
    return int(z[1]) if z[0] == 0 and z[2] == 0 and abs(z[1]) == 1 else 0


@functools.lru_cache(maxsize=64)  # pure in the robot, and slow (trigsimp)
def _planar_geometry(robot: Robot) -> _Planar | str:
    q = _dummy_q()
    at_zero = [-robot.links[0].theta, *q[1:]]  # theta1 = 0
    z1, o1 = _axis(robot, q, 0)
    if list(z1) != [0, 0, 1] or o1[0] != 0 or o1[1] != 0:
        return "axis 1 is the z axis of frame 0"
    z2, o2 = _axis(robot, at_zero, 1)
    sign2 = _unit_y(z2)
    if sign2 == 0:
        return "axis 2 is perpendicular to axis 1 and to frame 0's x axis at q1 = 0"
    P = _wrist_centre_at(robot, at_zero)
    D = sp.simplify(P[1])
    if D.free_symbols:
        return "the wrist centre's offset from the arm plane is constant"
    prismatic = robot.links[2].joint == "prismatic"
    start = [at_zero[0], sp.Integer(0), *q[2:]]  # q2 = 0
    z3, o3 = _axis(robot, start, 2)
    base = P.subs(q[1], 0)
    if prismatic:
        sign3 = 1
        a, b = _xz(base.subs(q[2], 0) - o2), _xz(base.diff(q[2]))
        if sp.simplify(b[0] ** 2 + b[1] ** 2) != 1 or sp.simplify(z3[1]) != 0:
            return "the prismatic axis 3 lies in the arm plane"
    else:
        sign3 = _unit_y(z3)
        if sign3 == 0:
            return "axis 3 is parallel to axis 2"
        a, b = _xz(o3 - o2), _xz(base.subs(q[2], 0) - o3)
    if any(c.free_symbols for c in (*a, *b)):
        return "joint 3 moves the wrist centre in the arm plane"
    geometry = _Planar(_xz(o2), sign2, D, prismatic, sign3, a, b)
    vx, vz = geometry.v(q[2])
    turned = kin.rotation("ry", sp.cos(sign2 * q[1]), sp.sin(sign2 * q[1])) * Matrix([vx, 0, vz])
    if any(sp.simplify(P[i] - geometry.o2[j] - turned[i]) != 0 for i, j in ((0, 0), (2, 1))):
        return "joint 2 turns the rest of the arm about axis 2"
    return geometry


@functools.lru_cache(maxsize=64)  # pure in the robot, and slow (trigsimp)
def ik_reason(robot: Robot) -> str | None:
    """Why no closed-form IK is generated for this robot, or None."""
    if robot.n == 7:
        srs = arm_angle_reason(as_standard(robot))
        free = free_joint_reason(as_standard(robot))
        if srs is None or free is None:
            return None
        return (
            f"an S-R-S 7-joint arm (in the arm angle) where {srs}, or a 7-joint arm with q7 "
            f"given where {free}"
        )
    anthropomorphic = decoupled_reason(robot)
    if anthropomorphic is None:
        return None
    planar = planar_reason(robot)
    if planar is None:
        return None
    ur = ur_reason(as_standard(robot))
    if ur is None:
        return None
    scara = scara_reason(as_standard(robot))
    if scara is None:
        return None
    return (
        f"{anthropomorphic}, or an arm where {planar}, or a UR-class arm where {ur}, or a "
        f"SCARA where {scara}"
    )


def as_standard(robot: Robot) -> Robot:
    """The same chain in standard DH, for the closed forms written in it: a modified-DH link
    Rx(alpha'_i) Tx(a'_i) Rz(theta_i) Tz(d_i) regroups exactly as standard links
    Rz(theta_i) Tz(d_i) Tx(a'_i+1) Rx(alpha'_i+1) (Tx and Rx commute), the first
    Tx(a'_1) Rx(alpha'_1) joining the base (undone in ik_branches) and a_n = alpha_n = 0."""
    if robot.convention == "standard":
        return robot
    links = robot.links
    zero = sp.Integer(0)
    shifted = tuple(
        dataclasses.replace(
            link,
            a=links[i + 1].a if i + 1 < len(links) else zero,
            alpha=links[i + 1].alpha if i + 1 < len(links) else zero,
        )
        for i, link in enumerate(links)
    )
    return dataclasses.replace(robot, convention="standard", links=shifted)


@functools.lru_cache(maxsize=64)  # pure in the robot, and slow (trigsimp)
def _solver(robot: Robot) -> str:
    """Which closed form: "spherical" (decoupled wrist), "ur", "scara", "arm_angle" or
    "free_joint" (7 joints, q7 given)."""
    if robot.n == 7:
        return "arm_angle" if arm_angle_reason(as_standard(robot)) is None else "free_joint"
    if decoupled_reason(robot) is None or planar_reason(robot) is None:
        return "spherical"
    return "ur" if ur_reason(as_standard(robot)) is None else "scara"


def free_joint(robot: Robot) -> int | None:
    """The joint whose value is given at the wrist singularity: q6 for the UR class (axes
    2-4 and 6 parallel there), q4 for a spherical wrist (axes 4 and 6 aligned), q5 for an
    S-R-S 7-joint arm (axes 5 and 7 aligned), none for a SCARA (it has no such
    singularity)."""
    return {"spherical": 3, "ur": 5, "scara": None, "arm_angle": 4, "free_joint": None}[
        _solver(robot)
    ]


def target_pose(robot: Robot, T: Sequence[sp.Symbol]) -> tuple[Matrix, Matrix, sp.Expr]:
    """R and p of the last DH frame in frame 0 for the world tool pose T (4x4 row-major
    symbols): T06 = base^-1 T tool^-1, in the frame of as_standard's chain for the solvers
    written in standard DH; and a 0/1 flag for T being finite."""
    Tw = Matrix(4, 4, list(T))
    Rb, pb = _inverse_placement(kin.placement_ops(robot.base))
    Rt, pt = _inverse_placement(kin.placement_ops(robot.tool))
    R = Rb * Tw[:3, :3] * Rt
    p = Rb * (Tw[:3, :3] * pt + Tw[:3, 3]) + pb
    finite = Finite(sp.Add(*T))  # NaN or inf anywhere makes this 0
    if _solver(robot) != "spherical" and robot.convention == "modified":
        # as_standard's base: undo the first link's Tx(a'_1) Rx(alpha'_1)
        first = robot.links[0]
        Rx = kin.rotation("rx", sp.cos(first.alpha), -sp.sin(first.alpha))
        R, p = Rx * R, Rx * (p - Matrix([first.a, 0, 0]))
    return R, p, finite


def ik_branches(
    robot: Robot,
    T: Sequence[sp.Symbol],
    q_singular: sp.Expr = sp.S.Zero,
    name: Namer = unnamed,
) -> list[Branch]:
    """Every branch (8; a SCARA's 2) for the world tool pose T (4x4 row-major symbols); at
    the wrist singularity the free joint (free_joint: q4, or q6 for the UR class) takes the
    value q_singular (ik: 0; ik_nearest: the reference's)."""
    R, p, finite = target_pose(robot, T)
    solver = _solver(robot)
    standard = as_standard(robot)
    if solver == "ur":
        solutions = ur_solutions(standard, R, p, q_singular, name)
    elif solver == "scara":
        solutions = scara_solutions(standard, R, p)
    else:
        solutions = _decoupled_solutions(robot, R, p, q_singular, name)
    return [branch(robot, q, finite * reach, singular) for q, reach, singular in solutions]


def _decoupled_solutions(
    robot: Robot, R: Matrix, p: Matrix, q4_singular: sp.Expr, name: Namer
) -> list[tuple[list[sp.Expr], sp.Expr, sp.Expr]]:
    """The 8 (q, reach, singular) of a spherical-wrist arm: the arm solver places the wrist
    centre, the ZYZ wrist extraction orients the tool."""
    R56, p56 = kin.product_of(kin.link_ops(robot, _dummy_q())[5])
    centre = (-(R56.T * p56)).applyfunc(sp.trigsimp)  # wrist centre in frame 6
    assert not centre.free_symbols, "the wrist centre must be fixed in frame 6"
    W = p + R * centre  # wrist centre in frame 0
    arm = (
        _anthropomorphic_arm(robot, W)
        if decoupled_reason(robot) is None
        else _planar_arm(robot, W, name)
    )
    solutions = []
    for k in range(BRANCHES):
        s_sign, e_sign, w_sign = (1 - 2 * ((k >> b) & 1) for b in (2, 1, 0))
        q123, reach = arm(s_sign, e_sign)
        wrist, singular = _wrist(robot, q123, R, w_sign, q4_singular)
        solutions.append(([*q123, *wrist], reach, singular))
    return solutions


def branch(robot: Robot, q: Sequence[sp.Expr], reach: sp.Expr, singular: sp.Expr) -> Branch:
    """One branch: q brought into the limits (zero when out of reach) and its status."""
    wrapped = [_into_limits(value, link) for value, link in zip(q, robot.links, strict=True)]
    values = [Select(reach - HALF, v, sp.Integer(0)) for v, _ in wrapped]
    inside = sp.Mul(*[flag for _, flag in wrapped])
    status = Select(
        reach - HALF,
        Select(
            inside - HALF,
            Select(singular - HALF, STATUS_WRIST_SINGULAR, STATUS_VALID),
            STATUS_LIMITS,
        ),
        STATUS_UNREACHABLE,
    )
    return Branch(tuple(values), sp.sympify(status))


def _anthropomorphic_arm(robot: Robot, W: Matrix) -> ArmSolver:
    """q1..q3 of the PUMA's class (standard DH): the shoulder from the constant offset D of
    the wrist centre from the arm plane, then the planar two-link arm a2, (a3, d4)."""
    links = robot.links
    x, y, z = W[0], W[1], W[2] - links[0].d
    s_alpha1 = sp.sin(links[0].alpha)
    ops = kin.link_ops(robot, _dummy_q())
    _, W1 = kin.product_of([*ops[1], *ops[2], *ops[3]])
    D = s_alpha1 * W1[2]  # out-of-plane offset of the wrist centre (d2 + d3 for the PUMA)
    assert not D.free_symbols, "the wrist centre's offset from the arm plane must be constant"
    a2, a3, d4 = links[1].a, links[2].a, links[3].d
    s_alpha3 = sp.sin(links[2].alpha)
    L3 = sp.sqrt(a3**2 + d4**2)
    beta = sp.atan2(-s_alpha3 * d4, a3)
    shoulder_arg = x**2 + y**2 - D**2

    def solve(s_sign: int, e_sign: int) -> tuple[list[sp.Expr], sp.Expr]:
        theta1 = Atan2(y, x) + Atan2(D, s_sign * clamp_sqrt(shoulder_arg))
        c1, s1 = sp.cos(theta1), sp.sin(theta1)
        u = c1 * x + s1 * y - links[0].a
        v = s_alpha1 * z
        K = (u**2 + v**2 - a2**2 - L3**2) / (2 * a2 * L3)
        elbow_arg = 1 - K**2
        S = e_sign * clamp_sqrt(elbow_arg)
        theta3 = Atan2(S, K) - beta
        theta2 = Atan2(v, u) - Atan2(L3 * S, a2 + L3 * K)
        q123 = [theta1 - links[0].theta, theta2 - links[1].theta, theta3 - links[2].theta]
        return q123, positive(shoulder_arg + REACH_TOL) * positive(elbow_arg + REACH_TOL)

    return solve


def _planar_arm(robot: Robot, W: Matrix, name: Namer) -> ArmSolver:
    """q1..q3 from the geometry of _planar_geometry: theta1 from -s1 x + c1 y = D (the
    constant offset of the wrist centre from the arm plane); in that plane rel = P - o2, then
    q3 from |v(q3)| = |rel| (prismatic: (q3 + e)^2 + h2 = |rel|^2; revolute: K cos(phi) +
    L sin(phi) = M), and q2 as the angle that turns v(q3) onto rel."""
    g = _planar_geometry(robot)
    assert not isinstance(g, str), g
    named: dict[str, sp.Expr] = {}

    def once(label: str, value: sp.Expr) -> sp.Expr:
        """Each arm result is shared by the branches that differ only in later bits."""
        if label not in named:
            named[label] = name(label, value)
        return named[label]

    x, y, z = W[0], W[1], W[2]
    shoulder_arg = x**2 + y**2 - g.D**2
    (ax, az), (bx, bz) = g.a, g.b

    def solve(s_sign: int, e_sign: int) -> tuple[list[sp.Expr], sp.Expr]:
        tag = f"{'p' if s_sign > 0 else 'm'}{'p' if e_sign > 0 else 'm'}"
        theta1 = once(f"th1{tag[0]}", Atan2(y, x) - Atan2(g.D, s_sign * clamp_sqrt(shoulder_arg)))
        c1, s1 = sp.cos(theta1), sp.sin(theta1)
        rel_x = once(f"relx{tag[0]}", c1 * x + s1 * y - g.o2[0])
        rel_z = z - g.o2[1]
        rho2 = rel_x**2 + rel_z**2
        if g.prismatic:
            e = ax * bx + az * bz
            elbow_arg = rho2 - (ax**2 + az**2 - e**2)
            q3 = -e + e_sign * clamp_sqrt(elbow_arg)
        else:
            # |a + Ry(phi) b|^2 = |a|^2 + |b|^2 + 2 (K cos(phi) + L sin(phi))
            K, L = ax * bx + az * bz, ax * bz - az * bx
            M = (rho2 - ax**2 - az**2 - bx**2 - bz**2) / 2
            elbow_arg = K**2 + L**2 - M**2
            q3 = g.sign3 * (Atan2(L, K) + Atan2(e_sign * clamp_sqrt(elbow_arg), M))
        q3 = once(f"q3{tag}", q3)
        vx, vz = g.v(q3)
        # Ry(phi) (vx, vz) = (rel_x, rel_z): a rotation by -phi in the (x, z) plane
        phi = once(f"phi{tag}", Atan2(vz * rel_x - vx * rel_z, vx * rel_x + vz * rel_z))
        q123 = [theta1 - robot.links[0].theta, g.sign2 * phi, q3]
        return q123, positive(shoulder_arg + REACH_TOL) * positive(elbow_arg + REACH_TOL)

    return solve


def _wrist(
    robot: Robot, q123: Sequence[sp.Expr], R06: Matrix, w_sign: int, q4_singular: sp.Expr
) -> tuple[list[sp.Expr], sp.Expr]:
    """q4, q5, q6 from M = Rz(th4) Ry(-sigma th5) Rz(th6), and a 0/1 flag for the wrist
    singularity (sin of the middle angle ~ 0). Standard DH: M = R03^T R06 Rx(alpha6)^T and
    sigma = sign(alpha4); modified: M = Rx(alpha4)^T R03^T R06, sigma = sign(alpha5); in both,
    Rx(a) Rz(th5) Rx(-a) = Ry(-sign(a) th5) for a = +-pi/2."""
    links = robot.links
    ops = kin.link_ops(robot, [*q123, sp.Integer(0), sp.Integer(0), sp.Integer(0)])
    R03, _ = kin.product_of([*ops[0], *ops[1], *ops[2]])
    if robot.convention == "standard":
        M = R03.T * R06 * kin.rotation("rx", sp.cos(links[5].alpha), -sp.sin(links[5].alpha))
        sigma = sp.sign(links[3].alpha)
    else:
        M = kin.rotation("rx", sp.cos(links[3].alpha), -sp.sin(links[3].alpha)) * R03.T * R06
        sigma = sp.sign(links[4].alpha)
    angles = zyz_angles(M, w_sign, links[3].theta + q4_singular)
    theta4, theta5, theta6 = angles.a, -sigma * angles.b, angles.c
    q = [theta4 - links[3].theta, theta5 - links[4].theta, theta6 - links[5].theta]
    return q, 1 - angles.regular


def _into_limits(value: sp.Expr, link: Link) -> tuple[sp.Expr, sp.Expr]:
    """For a revolute joint, the representative of value (mod 2 pi) inside the limits if one
    of value, value +- 2 pi is, else value; for a prismatic one, value. And a 0/1 flag for
    being inside."""
    lo, hi = link.limits[0] - LIMIT_TOL, link.limits[1] + LIMIT_TOL
    if link.joint != "revolute":
        return value, positive((value - lo) * (hi - value))
    candidates = [value, value + 2 * sp.pi, value - 2 * sp.pi]
    flags = [positive((c - lo) * (hi - c)) for c in candidates]
    chosen = Select(
        flags[0] - HALF,
        candidates[0],
        Select(
            flags[1] - HALF,
            candidates[1],
            Select(flags[2] - HALF, candidates[2], candidates[0]),
        ),
    )
    inside = positive(flags[0] + flags[1] + flags[2] - HALF)
    return chosen, inside


def nearest_turn(value: sp.Expr, reference: sp.Expr, limits: tuple[sp.Expr, sp.Expr]) -> sp.Expr:
    """Of value and value +- 2 pi, the one inside the limits closest to reference (value
    itself when neither alternative is inside)."""
    lo, hi = limits[0] - LIMIT_TOL, limits[1] + LIMIT_TOL
    best = value
    best_distance = (value - reference) ** 2
    for turn in (2 * sp.pi, -2 * sp.pi):
        candidate = value + turn
        inside = positive((candidate - lo) * (hi - candidate))
        distance = (candidate - reference) ** 2
        closer = inside * positive(best_distance - distance)
        best = Select(closer - sp.Rational(1, 2), candidate, best)
        best_distance = Select(closer - sp.Rational(1, 2), distance, best_distance)
    return best


def nearest_branch(
    robot: Robot, branches: Sequence[Branch], q_ref: Sequence[sp.Symbol], steps: NamedSteps
) -> tuple[list[sp.Expr], sp.Expr]:
    """The valid branch closest to q_ref (sum of squared joint differences, each joint on
    its turn closest to q_ref), and a 0/1 flag for one being valid."""
    valid = [positive(b.status + sp.Rational(1, 2)) for b in branches]
    big = sp.Integer(10) ** 30
    best_q: list[sp.Expr] = [sp.Integer(0)] * robot.n
    best_d: sp.Expr = big
    for k, (b, ok) in enumerate(zip(branches, valid, strict=True)):
        q_k = [steps.scalar(f"s{k}_{j}", v) for j, v in enumerate(b.q)]
        ok = steps.scalar(f"ok{k}", ok)
        # only a joint whose range exceeds 2 pi can have a second turn inside its limits
        q_near = [
            steps.scalar(f"n{k}_{j}", nearest_turn(v, r, link.limits))
            if link.joint == "revolute" and link.limits[1] - link.limits[0] > 2 * sp.pi
            else v
            for j, (v, r, link) in enumerate(zip(q_k, q_ref, robot.links, strict=True))
        ]
        distance = sp.Add(*[(v - r) ** 2 for v, r in zip(q_near, q_ref, strict=True)])
        d = steps.scalar(f"d{k}", Select(ok - sp.Rational(1, 2), distance, big))
        better = steps.scalar(f"better{k}", best_d - d)
        best_q = [
            steps.scalar(f"q{k}_{j}", Select(better, v, old))
            for j, (v, old) in enumerate(zip(q_near, best_q, strict=True))
        ]
        best_d = steps.scalar(f"best{k}", Select(better, d, best_d))
    return best_q, positive(big / 2 - best_d)


def nearest_spec(
    summary: str,
    details: tuple[str, ...],
    inputs: tuple[Arg, Arg],
    best_q: Sequence[sp.Expr],
    found: sp.Expr,
    steps: NamedSteps,
    record: tuple[tuple[str, Any], ...],
) -> FunctionSpec:
    """The ik_nearest spec of every closed form: q (zero when none is found) and the status
    OK or E_NO_SOLUTION, from nearest_branch's result."""
    n = len(best_q)
    return FunctionSpec(
        "ik_nearest",
        summary,
        details,
        inputs,
        (Output("q", (n,), tuple(found * v for v in best_q), "the nearest solution"),),
        returns=Output(
            "status",
            (1,),
            (Select(found - sp.Rational(1, 2), 0, STATUS_CODES["E_NO_SOLUTION"][0]),),
            "OK or E_NO_SOLUTION",
        ),
        codes=("E_NO_SOLUTION",),
        definitions=tuple(steps.steps),
        record=record,
    )
