"""On-the-fly substitution of a recursion's intermediates (newton_euler, elementary, the
substituted kinematic chain)."""

from __future__ import annotations

import sympy as sp
from sympy import Matrix


class Namer:
    """Khalil and Kleinfinger's on-the-fly substitution (Khalil and Dombre, Modeling,
    Identification and Control of Robots, 9.5.3): each intermediate of the recursion that is
    more than a symbol, a number or a number times a symbol becomes a named definition, so
    the expressions never grow and the op count is the sum of the recursion's steps."""

    def __init__(self, prefix: str) -> None:
        self.prefix = prefix
        self.definitions: list[tuple[sp.Symbol, sp.Expr]] = []

    def __call__(self, expr: sp.Expr) -> sp.Expr:
        if (
            expr.is_Atom
            or not expr.free_symbols  # a constant: bound to its number after CSE
            or (
                expr.is_Mul
                and len(expr.args) == 2
                and expr.args[0].is_Number
                and expr.args[1].is_Atom
            )
        ):
            return expr
        symbol = sp.Symbol(f"{self.prefix}{len(self.definitions)}")
        self.definitions.append((symbol, expr))
        return symbol

    def vector(self, v: Matrix) -> Matrix:
        """Each entry of a vector or matrix named."""
        return v.applyfunc(self)
