"""Base inertial parameters: the identifiable combinations of the standard parameters, by a
numerical rank method (Gautier 1991) made exact. The regressor Y is evaluated at random states
(50 digits); a column is a base column when it is independent of the base columns before it
(Gram-Schmidt in column order, in double: dependent columns leave residuals ~1e-14 of their
norm, independent ones ~1e-3 or more); each other column is a combination Y_d = Y_B k_d, so
tau = Y_B beta with beta = params_B + K params_D.

K is solved at 50 digits from a square, well-conditioned choice of rows. Its entries are
polynomials in the DH lengths, rationals here: each is taken as the rational of denominator at
most 1e12 within 1e-30 of its value (else its 30-digit decimal: an irrational twist), and
Y_D = Y_B K is then checked on every sampled row to 1e-30.

The double-precision screen only proposes; the 50-digit check decides. A column that is
independent by less than the screen can see (a twist written as 1.57079632679, 5e-12 from
pi/2, makes columns that are dependent to 1e-12 but not to 1e-30) fails the check and becomes
a base column, and the columns after it are chosen again.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import mpmath
import numpy as np
import sympy as sp
from sympy import Matrix
from sympy.simplify.cse_main import tree_cse

from derive.optimise.node_count import memoised_node_count

DIGITS = 50
EXTRA_SAMPLES = 4  # states beyond the minimum that gives as many rows as columns
INDEPENDENT = 1e-9  # double: relative Gram-Schmidt residual above this is a base column
NEGLIGIBLE = 1e-30  # relative to the largest column: a column this small is a zero one
SNAP = mpmath.mpf("1e-30")  # relative: a coefficient this close to a small rational is it
MAX_DENOMINATOR = 10**12


@dataclass(frozen=True)
class BaseParameters:
    """The base columns of Y (in order) and beta_k = sum_j coefficients[k][j] params_j."""

    columns: tuple[int, ...]
    coefficients: tuple[dict[int, sp.Expr], ...]

    def beta(self, params: Sequence[sp.Expr]) -> list[sp.Expr]:
        return [
            sum((c * params[j] for j, c in row.items()), sp.Integer(0)) for row in self.coefficients
        ]


Definitions = Sequence[tuple[sp.Symbol, sp.Expr]]


def base_parameters(
    Y: Matrix,
    inputs: Sequence[sp.Symbol],
    constants: Sequence[tuple[sp.Symbol, sp.Expr]],
    definitions: Definitions = (),
) -> BaseParameters:
    """The base parameters of the regressor Y over `inputs` (the q, qd, qdd symbols); the
    placeholder `constants` take their exact values; Y may use the named `definitions`."""
    with mpmath.workdps(DIGITS):
        W = _sampled(Y, inputs, constants, definitions)
        W64 = np.array(W, dtype=float)
        # the dependent columns that are not zero (a parameter that never acts has none)
        acting = _acting(W64)
        forced: set[int] = set()  # base columns that only the 50-digit check could tell
        while True:
            columns, basis = _independent(W64, forced)
            dependent = [j for j in range(Y.cols) if j not in columns and acting[j]]
            exact = _combinations(W, W64, columns, basis, dependent)
            failing = _failing(W, columns, dependent, exact)
            if failing is None:
                break
            if failing in forced:  # cannot happen: a forced column is a base column
                raise ArithmeticError(f"base parameters: column {failing} stays dependent")
            forced.add(failing)
        coefficients: list[dict[int, sp.Expr]] = [{j: sp.Integer(1)} for j in columns]
        for b, row in enumerate(exact):
            for d, value in enumerate(row):
                if value != 0:
                    coefficients[b][dependent[d]] = value
    return BaseParameters(tuple(columns), tuple(coefficients))


def _combinations(
    W: list[list[mpmath.mpf]],
    W64: np.ndarray,
    columns: list[int],
    basis: list[np.ndarray],
    dependent: list[int],
) -> list[list[sp.Expr]]:
    """K[b][d], exact: dependent column d as a combination of the base columns, solved at 50
    digits on a square choice of rows (independent rows of the base columns, or of their
    orthonormal basis when those are too close to dependent for double to choose)."""
    if not dependent:
        return [[] for _ in columns]
    rows = _independent(W64[:, columns].T)[0]
    if len(rows) < len(columns):
        rows = _independent(np.array(basis).T)[0]
    system = [[W[i][j] for j in columns] + [W[i][d] for d in dependent] for i in rows]
    K = _solved(system, len(columns))
    return [[_exact(K[b][d]) for d in range(len(dependent))] for b in range(len(columns))]


def _solved(system: list[list[mpmath.mpf]], size: int) -> list[list[mpmath.mpf]]:
    """X with A X = B, for the augmented rows [A | B] of a square, regular A of `size`
    columns: Gaussian elimination with partial pivoting on lists of mpf at the working
    precision, every right-hand side at once (mpmath's matrices index through a dict, which
    cost ten times the arithmetic here)."""
    rows = [list(row) for row in system]
    for k in range(size):
        pivot = max(range(k, size), key=lambda i: abs(rows[i][k]))
        rows[k], rows[pivot] = rows[pivot], rows[k]
        head = rows[k]
        inverse = 1 / head[k]
        for row in rows[k + 1 :]:
            factor = row[k] * inverse
            if factor:
                for j in range(k + 1, len(row)):
                    row[j] -= factor * head[j]
    solution = [[mpmath.mpf(0)] * (len(rows[0]) - size) for _ in range(size)]
    for k in reversed(range(size)):
        row = rows[k]
        for r in range(len(row) - size):
            value = row[size + r]
            for j in range(k + 1, size):
                value -= row[j] * solution[j][r]
            solution[k][r] = value / row[k]
    return solution


def _sampled(
    Y: Matrix,
    inputs: Sequence[sp.Symbol],
    constants: Sequence[tuple[sp.Symbol, sp.Expr]],
    definitions: Definitions = (),
) -> list[list[mpmath.mpf]]:
    """Y stacked at random states (fixed seed), to 50 digits: a list of rows."""
    names = [symbol for symbol, _ in constants]

    def shared(wrapped: tuple[Matrix]) -> tuple[list[tuple[sp.Symbol, sp.Expr]], tuple[Matrix]]:
        replacements, reduced = _shared_subtrees(wrapped)
        return [*definitions, *replacements], reduced

    with memoised_node_count():
        # use_imps=False: no implemented functions to look for; Y inside a tuple: lambdify
        # would otherwise collect Y.atoms(Symbol), a walk of every tree path (all are arguments)
        function = sp.lambdify(
            [*inputs, *names], (Y,), modules="mpmath", cse=shared, use_imps=False
        )
    values = [mpmath.mpf(sp.N(value, DIGITS + 5)) for _, value in constants]
    rng = np.random.default_rng(20260101)
    samples = -(-Y.cols // Y.rows) + EXTRA_SAMPLES
    rows = []
    for _ in range(samples):
        state = [mpmath.mpf(float(x)) for x in rng.uniform(-2.0, 2.0, len(inputs))]
        (block,) = function(*state, *values)
        rows += [[mpmath.mp.convert(block[i, j]) for j in range(Y.cols)] for i in range(Y.rows)]
    return rows


def _shared_subtrees(
    wrapped: tuple[Matrix],
) -> tuple[list[tuple[sp.Symbol, sp.Expr]], tuple[Matrix]]:
    """Y's repeated subtrees named (sympy's tree_cse without its search for common sums and
    products): enough for a fast numeric evaluation, in half the time of a full cse."""
    (Y,) = wrapped
    replacements, reduced = tree_cse(list(Y), sp.numbered_symbols("_y"), {}, "none", ())
    return replacements, (Matrix(Y.rows, Y.cols, reduced),)


def _acting(W: np.ndarray) -> np.ndarray:
    """Whether each column of W is more than rounding: a column whose entries are zero
    written as a tree that does not cancel symbolically evaluates to ~1e-50 at 50 digits."""
    norms = np.linalg.norm(W, axis=0)
    return np.asarray(norms > NEGLIGIBLE * max(float(norms.max(initial=0.0)), 1.0))


def _independent(
    W: np.ndarray, forced: set[int] | frozenset[int] = frozenset()
) -> tuple[list[int], list[np.ndarray]]:
    """Columns of W independent of the earlier ones (modified Gram-Schmidt, twice), the
    `forced` ones whatever their residual, and the orthonormal basis they span."""
    columns: list[int] = []
    basis: list[np.ndarray] = []
    acting = _acting(W)
    for j in range(W.shape[1]):
        v = W[:, j].copy()
        size = float(np.linalg.norm(v))
        if not acting[j]:
            continue
        for _ in range(2):
            for u in basis:
                v -= u * (u @ v)
        residual = float(np.linalg.norm(v))
        if residual > INDEPENDENT * size or (j in forced and residual > 0):
            columns.append(j)
            basis.append(v / residual)
    return columns, basis


def _exact(value: mpmath.mpf) -> sp.Expr:
    """The rational a coefficient is (see the module docstring), or its 30-digit decimal."""
    if abs(value) < SNAP:
        return sp.Integer(0)
    text = mpmath.nstr(value, 45, min_fixed=-60, max_fixed=60)
    fraction = Fraction(text).limit_denominator(MAX_DENOMINATOR)
    close = mpmath.mpf(fraction.numerator) / fraction.denominator - value
    if abs(close) < SNAP * max(1, abs(value)):
        return sp.Rational(fraction.numerator, fraction.denominator)
    return sp.Rational(mpmath.nstr(value, 30, min_fixed=-60, max_fixed=60))


def _failing(
    W: list[list[mpmath.mpf]], columns: list[int], dependent: list[int], K: list[list[sp.Expr]]
) -> int | None:
    """The first dependent column for which Y_D = Y_B K fails on a sampled row (to 1e-25 of
    the row's size), or None when every one holds."""
    Kf = [[mpmath.mpf(sp.N(k, DIGITS)) for k in row] for row in K]
    scales = [max(1, max(abs(value) for value in row)) for row in W]
    for d, j in enumerate(dependent):
        # K is sparse: a dependent column combines a few base columns
        used = [(c, Kf[b][d]) for b, c in enumerate(columns) if Kf[b][d] != 0]
        weights = [k for _, k in used]
        for row, scale in zip(W, scales, strict=True):
            combined = mpmath.fdot([row[c] for c, _ in used], weights)
            if abs(row[j] - combined) > SNAP * scale * 1e5:
                return j
    return None
