"""Exact derivatives of a substituted program (outputs over named definitions, as the on-the-fly
substituted Newton-Euler recursion produces them) by the chain rule over its steps: Jacobians
in reverse mode (one adjoint pass per output), directional derivatives in forward mode (one
pass), each derivative named in turn, so the derivative program grows as the program times
the number of passes and never as the expanded trees do. This is the differentiated recursion
of Carpentier and Mansard (RSS 2018), obtained from the recursion's own steps instead of being
written out by hand."""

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


def program_jacobian(
    outputs: Sequence[sp.Expr],
    definitions: Definitions,
    variables: Sequence[sp.Symbol],
    name: Namer,
) -> list[list[sp.Expr]]:
    """J[i][j] = d outputs[i] / d variables[j] by reverse mode: one adjoint pass over the
    definitions, last to first, per output (Griewank and Walther, Evaluating Derivatives,
    2nd ed., section 3.2), each adjoint and each local partial named by `name` (a partial
    once, shared by every pass; its definitions come after `definitions`, which they read).
    With fewer outputs than variables (n torques, 2n of q and qd) it takes half the passes
    of forward mode over cones of about the same size."""
    # only the steps that read a variable (transitively) can pass an adjoint on to one
    active = set(variables)
    for symbol, expr in definitions:
        if expr.free_symbols & active:
            active.add(symbol)
    rules = {var: Derivative(var) for var in active}
    # what each step reads that can carry an adjoint, sorted once for all the passes
    reads = {
        owner: sorted(expr.free_symbols & active, key=sp.default_sort_key)
        for owner, expr in definitions
    }
    partials: dict[tuple[sp.Symbol, sp.Symbol], sp.Expr] = {}

    def local(owner: sp.Symbol, expr: sp.Expr, symbol: sp.Symbol) -> sp.Expr:
        key = (owner, symbol)
        if key not in partials:
            partials[key] = name(rules[symbol](expr))
        return partials[key]

    rows = []
    for out in outputs:
        adjoints: dict[sp.Symbol, list[sp.Expr]] = {}
        for symbol in sorted(out.free_symbols & active, key=sp.default_sort_key):
            d = rules[symbol](out)
            if d != 0:
                adjoints.setdefault(symbol, []).append(d)
        for owner, expr in reversed(definitions):
            terms = adjoints.pop(owner, None)
            if not terms:
                continue
            adjoint = name(sp.Add(*terms))
            if adjoint == 0:
                continue
            for symbol in reads[owner]:
                d = local(owner, expr, symbol)
                if d != 0:
                    adjoints.setdefault(symbol, []).append(adjoint * d)
        rows.append([sp.Add(*adjoints.get(var, [])) for var in variables])
    return rows
