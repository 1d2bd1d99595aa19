"""Differential inverse kinematics of a redundant arm (n > 6 joints), where the 6 x n Jacobian
has no inverse: the damped least-squares inverse J+ = J^T (J J^T + lambda^2 I)^-1 (Nakamura
and Hanafusa 1986, Wampler 1986) and the null-space projector N = I - J+ J, both from one
unrolled LDL^T factorisation of the 6 x 6 matrix J J^T + lambda^2 I with n right-hand sides
(the columns of J), so that J+ = Y^T with (J J^T + lambda^2 I) Y = J."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy import Matrix

from derive.dynamics.newton_euler import ldlt_solve_columns
from derive.inverse.spherical_wrist import NamedSteps


@dataclass(frozen=True)
class DampedInverse:
    """J+ (n x 6), N = I - J+ J (n x n, symmetric), the LDL^T pivots of J J^T + lambda^2 I
    (positive exactly when that matrix is positive definite) and the named steps."""

    pseudo_inverse: Matrix
    projector: Matrix
    pivots: tuple[sp.Symbol, ...]
    definitions: tuple[tuple[sp.Symbol, sp.Expr], ...]


def damped_inverse(J: Matrix, damping: sp.Expr) -> DampedInverse:
    """J+ and N of a 6 x n Jacobian for the damping factor lambda (same units as J's rows;
    lambda = 0 gives the Moore-Penrose pseudo-inverse of a full-rank J)."""
    n = J.cols
    named = NamedSteps([])
    Jn = named.matrix("J", J)
    gram = Jn * Jn.T + damping**2 * sp.eye(J.rows)
    steps, solutions, pivots = ldlt_solve_columns(gram, [list(Jn[:, k]) for k in range(n)], "_dls")
    pseudo = Matrix(n, J.rows, lambda k, i: solutions[k][i])
    # J+ J = J^T (J J^T + lambda^2 I)^-1 J is symmetric: build one triangle and mirror it
    product = {
        (i, j): sum((pseudo[i, r] * Jn[r, j] for r in range(J.rows)), sp.Integer(0))
        for i in range(n)
        for j in range(i, n)
    }
    projector = Matrix(n, n, lambda i, j: int(i == j) - product[min(i, j), max(i, j)])
    return DampedInverse(pseudo, projector, pivots, (*named.steps, *steps))
