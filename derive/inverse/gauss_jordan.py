"""Fixed-size Gauss-Jordan elimination with partial pivoting, unrolled into named steps with
selections instead of control flow, so that C, CasADi and numpy run the same program: the
inverse of a Jacobian without the block structure of spherical_wrist.py (no symbolic inverse,
whose size would explode). Row exchanges are a tournament of conditional swaps: after it,
row k holds the entry of largest magnitude in column k among rows k..n-1 (Golub and Van
Loan, Matrix Computations, alg. 3.4.1, with the pivot search unrolled)."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy import Matrix

from derive.inverse.spherical_wrist import NamedSteps
from derive.optimise.ir import Select, Tolerance

SINGULAR_TOL = Tolerance("SINGULAR_TOL")  # a pivot p with p^2 below this counts as zero


@dataclass(frozen=True)
class Elimination:
    """The pivots (in elimination order), whether all are regular (1 or 0, NaN-safe), and
    the inverse when it was asked for (zero-filled where singular is up to the caller)."""

    pivots: tuple[sp.Expr, ...]
    regular: sp.Expr
    inverse: Matrix | None


def eliminate(M: Matrix, named: NamedSteps, label: str, invert: bool) -> Elimination:
    """Reduce [M | I] to [I | M^-1] (or M to upper triangular when not inverting).

    A pivot with p^2 < SINGULAR_TOL is replaced by 1 so that nothing divides by ~0; the
    `regular` flag then reports the failure and the caller discards the result."""
    n = M.rows
    width = 2 * n if invert else n
    rows: list[list[sp.Expr]] = [
        [M[i, j] for j in range(n)]
        + ([sp.Integer(int(i == j)) for j in range(n)] if invert else [])
        for i in range(n)
    ]
    pivots: list[sp.Expr] = []
    flags: list[sp.Expr] = []
    for k in range(n):
        for i in range(k + 1, n):
            if rows[i][k] == 0:
                continue
            swap = named.scalar(f"{label}sw{k}_{i}", sp.Abs(rows[i][k]) - sp.Abs(rows[k][k]))
            for j in range(k, width):
                top, low = rows[k][j], rows[i][j]
                if top == low:
                    continue
                rows[k][j] = named.scalar(f"{label}t{k}_{i}_{j}", Select(swap, low, top))
                rows[i][j] = named.scalar(f"{label}l{k}_{i}_{j}", Select(swap, top, low))
        pivot = rows[k][k]
        pivots.append(pivot)
        ok = named.scalar(f"{label}ok{k}", Select(pivot**2 - SINGULAR_TOL, 1, 0))
        flags.append(ok)
        first = k + 1
        inv_pivot = named.scalar(f"{label}ip{k}", 1 / Select(ok - sp.Rational(1, 2), pivot, 1))
        if invert:
            for j in range(first, width):
                if rows[k][j] != 0:
                    rows[k][j] = named.scalar(f"{label}r{k}_{j}", rows[k][j] * inv_pivot)
            rows[k][k] = sp.Integer(1)
            others = [i for i in range(n) if i != k]
            for i in others:
                factor = rows[i][k]
                if factor == 0:
                    continue
                for j in range(first, width):
                    if rows[k][j] != 0:
                        rows[i][j] = named.scalar(
                            f"{label}e{k}_{i}_{j}", rows[i][j] - factor * rows[k][j]
                        )
                rows[i][k] = sp.Integer(0)
        else:
            for i in range(k + 1, n):
                factor = rows[i][k]
                if factor == 0:
                    continue
                f = named.scalar(f"{label}f{k}_{i}", factor * inv_pivot)
                for j in range(first, width):
                    if rows[k][j] != 0:
                        rows[i][j] = named.scalar(
                            f"{label}e{k}_{i}_{j}", rows[i][j] - f * rows[k][j]
                        )
                rows[i][k] = sp.Integer(0)
    regular = named.scalar(f"{label}regular", sp.Mul(*flags))
    inverse = Matrix(n, n, lambda i, j: rows[i][n + j]) if invert else None
    return Elimination(tuple(pivots), regular, inverse)
