"""Memoised rewriting of sympy expressions seen as DAGs. The derivation shares subtrees
heavily (a Newton-Euler recursion reuses every link's velocity), so sympy's own diff and
xreplace, which walk the expanded tree, take exponential time; these visit each distinct
subexpression once."""

from __future__ import annotations

from collections.abc import Mapping

import sympy as sp


class Substitution:
    """expr with symbols replaced by the values in `mapping` (sympy re-evaluates, so zeros
    fold); one cache for every expression it is applied to."""

    def __init__(self, mapping: Mapping[sp.Symbol, sp.Expr]) -> None:
        self.mapping = dict(mapping)
        self.cache: dict[sp.Expr, sp.Expr] = {}

    def __call__(self, expr: sp.Expr) -> sp.Expr:
        cached = self.cache.get(expr)
        if cached is not None:
            return cached
        if expr.is_Symbol:
            result = self.mapping.get(expr, expr)
        elif not expr.args:
            result = expr
        else:
            args = [self(a) for a in expr.args]
            result = expr.func(*args) if args != list(expr.args) else expr
        self.cache[expr] = result
        return result


class Derivative:
    """d expr / d var by the sum, product, power and chain rules, for the functions the
    derivation uses (sin, cos, sign); one cache for every expression it is applied to."""

    def __init__(self, var: sp.Symbol) -> None:
        self.var = var
        self.cache: dict[sp.Expr, sp.Expr] = {}

    def __call__(self, expr: sp.Expr) -> sp.Expr:
        cached = self.cache.get(expr)
        if cached is not None:
            return cached
        result = self._rule(expr)
        self.cache[expr] = result
        return result

    def _rule(self, expr: sp.Expr) -> sp.Expr:
        zero = sp.Integer(0)
        if expr == self.var:
            return sp.Integer(1)
        if not expr.args:
            return zero
        if expr.is_Add:
            return sp.Add(*[self(a) for a in expr.args])
        if expr.is_Mul:
            terms = []
            for i, factor in enumerate(expr.args):
                d = self(factor)
                if d != 0:
                    terms.append(sp.Mul(d, *expr.args[:i], *expr.args[i + 1 :]))
            return sp.Add(*terms) if terms else zero
        if expr.is_Pow and expr.exp.is_Number:
            d = self(expr.base)
            return zero if d == 0 else expr.exp * expr.base ** (expr.exp - 1) * d
        if isinstance(expr, sp.sin):
            d = self(expr.args[0])
            return zero if d == 0 else sp.cos(expr.args[0]) * d
        if isinstance(expr, sp.cos):
            d = self(expr.args[0])
            return zero if d == 0 else -sp.sin(expr.args[0]) * d
        if isinstance(expr, sp.sign):
            return zero  # almost everywhere
        if all(self(a) == 0 for a in expr.args):
            return zero
        raise ValueError(f"no derivative rule for {type(expr).__name__}")
