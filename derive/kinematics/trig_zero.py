"""Exact test that a trigonometric polynomial vanishes identically, without sympy.simplify
(which spends seconds proving a 200-op cross product zero).

A polynomial in sin(a) and cos(a) of angles a (joint variables, or constants such as a
twist) is written over generators S_a, C_a and reduced by S_a^2 = 1 - C_a^2. The reduced
form, of degree at most 1 in every S_a, is unique for functions of independent angles, so
it is zero exactly when the expression is. Angles are first split into sums of symbols and
constants (sin(q + c) = sin q cos c + cos q sin c); two constant angles that are rationally
related (0.3 and 0.6) are not recognised as such, so a non-zero reduced form is confirmed by
sympy.simplify before "not zero" is answered, unless a random point already shows a non-zero
value: the answer is exact either way."""

from __future__ import annotations

import random

import sympy as sp

POINTS = 3  # random points tried before the exact reduction
NUMERIC_ZERO = 1e-20  # |value| at 30 digits below which a point does not decide
DIGITS = 30


def identically_zero(expr: sp.Expr) -> bool:
    """Whether `expr`, a polynomial in sines, cosines and symbols, is zero for all values."""
    expr = sp.sympify(expr)
    if expr == 0:
        return True
    try:
        if _reduced(expr) == 0:
            return True
    except sp.PolynomialError:  # not a polynomial in the sines and cosines (1/cos q, say)
        pass
    if _nonzero_somewhere(expr):
        return False
    return bool(sp.simplify(expr) == 0)


def _nonzero_somewhere(expr: sp.Expr) -> bool:
    """True when a random point gives a clearly non-zero value (evaluated at 30 digits)."""
    symbols = sorted(expr.free_symbols, key=sp.default_sort_key)
    rng = random.Random(12345)  # fixed: the generator's output must not vary between runs
    for _ in range(POINTS):
        point = {s: sp.Float(rng.uniform(-2.0, 2.0), DIGITS) for s in symbols}
        value = expr.xreplace(point).evalf(DIGITS)
        if not value.is_number:
            return False
        if abs(complex(value)) > NUMERIC_ZERO:
            return True
    return False


def _reduced(expr: sp.Expr) -> sp.Expr:
    """`expr` over the S_a, C_a generators, expanded and reduced by S_a^2 = 1 - C_a^2."""
    expr = sp.expand(expr, trig=True)  # sin(q + c) = sin q cos c + cos q sin c, recursively
    pairs: dict[sp.Expr, tuple[sp.Symbol, sp.Symbol]] = {}
    names: dict[sp.Expr, sp.Symbol] = {}
    for atom in sorted(expr.atoms(sp.sin, sp.cos), key=sp.default_sort_key):
        angle = atom.args[0]
        if angle not in pairs:
            index = len(pairs)
            pairs[angle] = (sp.Symbol(f"_S{index}"), sp.Symbol(f"_C{index}"))
        s, c = pairs[angle]
        names[atom] = s if atom.func == sp.sin else c
    polynomial = sp.expand(expr.xreplace(names))
    for s, c in pairs.values():
        polynomial = _reduce_sine_squares(polynomial, s, c)
    return sp.expand(polynomial)


def _reduce_sine_squares(polynomial: sp.Expr, s: sp.Symbol, c: sp.Symbol) -> sp.Expr:
    """Every s^k in an expanded polynomial as s^(k mod 2) (1 - c^2)^(k // 2)."""
    terms = sp.Add.make_args(polynomial)
    result = []
    for term in terms:
        power = sp.degree(term, s) if term.has(s) else 0
        if power < 2:
            result.append(term)
            continue
        rest = term / s**power
        result.append(sp.expand(rest * s ** (power % 2) * (1 - c**2) ** (power // 2)))
    return sp.Add(*result)
