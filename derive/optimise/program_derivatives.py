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


def merged(owner: str, *programs: Definitions) -> Definitions:
    """Bindings (named steps or placeholder values) of programs derived on one model, in
    order, each once; AssertionError when two bind one symbol to different values."""
    bound: dict[sp.Symbol, sp.Expr] = {}
    for program in programs:
        for symbol, value in program:
            if bound.setdefault(symbol, value) != value:
                raise AssertionError(f"{owner}: {symbol} is bound to two values")
    return tuple(bound.items())


def in_dependency_order(definitions: Definitions) -> Definitions:
    """The definitions with each after every definition it reads (a stable topological
    order): programs joined from several functions' steps may name a step before the one
    it reads, which a pass that substitutes in list order would miss."""
    position = {symbol: k for k, (symbol, _) in enumerate(definitions)}
    reads = [
        sorted(position[s] for s in expr.free_symbols if s in position) for _, expr in definitions
    ]
    placed = [False] * len(definitions)
    order: list[int] = []
    for start in range(len(definitions)):
        stack = [(start, 0)]
        while stack:
            k, i = stack.pop()
            if placed[k]:
                continue
            if i < len(reads[k]):
                stack.append((k, i + 1))
                if not placed[reads[k][i]]:
                    stack.append((reads[k][i], 0))
                continue
            placed[k] = True
            order.append(k)
    return tuple(definitions[k] for k in order)
