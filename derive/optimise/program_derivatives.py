"""Exact derivatives of a substituted program (outputs over named definitions, as the on-the-fly
substituted Newton-Euler recursion produces them) by forward-mode differentiation: one pass
over the definitions per variable, each derivative named in turn, so the derivative program
grows as the program times the number of variables and never as the expanded trees do. This
is the differentiated recursion of Carpentier and Mansard (RSS 2018), obtained by the chain
rule from the recursion's own steps instead of being written out by hand."""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from derive.optimise.dag import Derivative
from derive.optimise.substitution import Namer

Definitions = tuple[tuple[sp.Symbol, sp.Expr], ...]


class _ThroughDefinitions(Derivative):
    """d expr / d var where a defined symbol's derivative is the one already named for it."""

    def __init__(self, var: sp.Symbol, known: dict[sp.Symbol, sp.Expr]) -> None:
        # `var`'s own derivative is 1; a directional derivative seeds `known` instead
        super().__init__(var)
        self.known = known

    def _rule(self, expr: sp.Expr) -> sp.Expr:
        if expr.is_Symbol and expr != self.var:
            return self.known.get(expr, sp.Integer(0))
        return super()._rule(expr)


def program_jacobian(
    outputs: Sequence[sp.Expr],
    definitions: Definitions,
    variables: Sequence[sp.Symbol],
    name: Namer,
) -> list[list[sp.Expr]]:
    """J[i][j] = d outputs[i] / d variables[j], with the definitions' derivatives named by
    `name` (its definitions come after `definitions`, which they read)."""
    columns = []
    for var in variables:
        known: dict[sp.Symbol, sp.Expr] = {}
        rule = _ThroughDefinitions(var, known)
        for symbol, expr in definitions:
            derivative = rule(expr)
            if derivative != 0:
                known[symbol] = name(derivative)
        columns.append([rule(out) for out in outputs])
    return [[column[i] for column in columns] for i in range(len(outputs))]


def directional_derivative(
    outputs: Sequence[sp.Expr],
    definitions: Definitions,
    direction: dict[sp.Symbol, sp.Expr],
    name: Namer,
) -> list[sp.Expr]:
    """sum_k d outputs/d x_k * direction[x_k] (a time derivative with direction[q_k] = qd_k)
    in one pass, the definitions' derivatives named by `name`."""
    known = dict(direction)
    rule = _ThroughDefinitions(sp.Dummy("unused"), known)
    for symbol, expr in definitions:
        derivative = rule(expr)
        if derivative != 0:
            known[symbol] = name(derivative)
    return [rule(out) for out in outputs]
