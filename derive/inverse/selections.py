"""The pieces every closed-form IK branch is built from, shared by the solvers of
closed_form_ik, parallel_axes_ik and scara_ik: 0/1 flags and clamped square roots as
selections (no control flow, so that C, CasADi and numpy run the same program) and the
precision-dependent tolerances they compare with (derive.status.TOLERANCES)."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy import Matrix

from derive.optimise.ir import Atan2, Select, Tolerance

REACH_TOL = Tolerance("IK_REACH_TOL")  # clamp sqrt arguments above -tol (m^2, and unitless)
WRIST_TOL = Tolerance("IK_WRIST_TOL")  # sin^2 of the middle wrist angle below this: singular
LIMIT_TOL = Tolerance("IK_LIMIT_TOL")  # rad (m) of slack at the joint limits


def positive(x: sp.Expr) -> sp.Expr:
    """1 where x > 0, else 0 (also for NaN)."""
    return Select(x, sp.Integer(1), sp.Integer(0))


def clamp_sqrt(x: sp.Expr) -> sp.Expr:
    """sqrt(max(x, 0)): the caller has checked x > -REACH_TOL."""
    return sp.sqrt(Select(x, x, sp.Integer(0)))


@dataclass(frozen=True)
class ZyzAngles:
    """M = Rz(a) Ry(b) Rz(c), and a 0/1 flag for sin b away from 0 (regular)."""

    a: sp.Expr
    b: sp.Expr
    c: sp.Expr
    regular: sp.Expr


def zyz_angles(M: Matrix, sign: int, a_singular: sp.Expr) -> ZyzAngles:
    """The ZYZ angles of M with sin b of the given sign. At the singularity (sin^2 b below
    WRIST_TOL) a is given and c takes the rest, in (-pi, pi]: M = Rz(a + c) if cos b > 0,
    Rz(a - c) Ry(pi) if < 0."""
    sb2 = M[0, 2] ** 2 + M[1, 2] ** 2
    regular = positive(sb2 - WRIST_TOL)
    b = Atan2(sign * sp.sqrt(sb2), M[2, 2])
    a_regular = Atan2(sign * M[1, 2], sign * M[0, 2])
    c_regular = Atan2(sign * M[2, 1], -sign * M[2, 0])
    # c = atan2(M10, M00) - a (cos b > 0) or a - atan2(-M10, -M00) (cos b < 0), each as one
    # atan2 of the turned components so that c stays in (-pi, pi] whatever a is
    ca, sa = sp.cos(a_singular), sp.sin(a_singular)
    across = M[1, 0] * ca - M[0, 0] * sa
    along = M[0, 0] * ca + M[1, 0] * sa
    c_singular = Select(M[2, 2], Atan2(across, along), Atan2(across, -along))
    a = Select(regular - sp.Rational(1, 2), a_regular, a_singular)
    c = Select(regular - sp.Rational(1, 2), c_regular, c_singular)
    return ZyzAngles(a, b, c, regular)


@dataclass(frozen=True)
class SinusoidRoots:
    """The roots x of alpha sin x + beta cos x + gamma = 0 as (sin x, cos x) pairs, with the
    square-root argument 1 - K^2 (K = -gamma / r; below 0: no real root) and r^2 = alpha^2 +
    beta^2 (0: the equation does not depend on x)."""

    roots: tuple[tuple[sp.Expr, sp.Expr], tuple[sp.Expr, sp.Expr]]
    argument: sp.Expr
    r2: sp.Expr


def sinusoid_roots(alpha: sp.Expr, beta: sp.Expr, gamma: sp.Expr) -> SinusoidRoots:
    """x = phi0 -+ A with cos phi0 = beta / r, sin phi0 = alpha / r and cos A = K, written
    out as sines and cosines (no trigonometric call; the root is clamped at K = +-1)."""
    r2 = alpha**2 + beta**2
    inverse = 1 / sp.sqrt(Select(r2, r2, sp.Integer(1)))
    K = -gamma * inverse
    argument = 1 - K**2
    sa = clamp_sqrt(argument)
    s0, c0 = alpha * inverse, beta * inverse
    first = (s0 * K - c0 * sa, c0 * K + s0 * sa)
    second = (s0 * K + c0 * sa, c0 * K - s0 * sa)
    return SinusoidRoots((first, second), argument, r2)
