"""Optimisation of function specs: CSE across all outputs, lowering to the IR, op counts."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.ir import OP_KINDS, Node, Ref, count_ops, lower
from derive.spec import FunctionSpec, Guard, Output

TEMP_PREFIX = "x"
CONSTANT_DIGITS = 30


@dataclass(frozen=True)
class Assignment:
    """`name = node`, a temporary of the straight-line program."""

    name: str
    node: Node


@dataclass(frozen=True)
class OptimizedFunction:
    """A function as a straight-line program: temporaries, guard checks, then outputs."""

    spec: FunctionSpec
    guard_temps: tuple[Assignment, ...]
    guards: tuple[tuple[Node, Guard], ...]
    temps: tuple[Assignment, ...]
    outputs: tuple[tuple[Output, tuple[Node, ...]], ...]
    ops: dict[str, int]
    used_inputs: frozenset[str]

    @property
    def n_temps(self) -> int:
        return len(self.guard_temps) + len(self.temps)


def optimize(spec: FunctionSpec) -> OptimizedFunction:
    """CSE over guards and all outputs together, then lower every expression to the IR;
    with and without folding negated temporaries into their uses, keeping the cheaper."""
    exact = [g.expr for g in spec.guards] + [e for out in spec.outputs for e in out.exprs]
    # Fold constants (sqrt(3)/2 from cos(pi/6), cos(3/10) of a tool rotation) into literals;
    # 30 digits so that the final rounding to double is the only one.
    exprs = [fold_constants(e) for e in exact]
    replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("_cse"), order="canonical")
    plain = _lowered(spec, exprs, replacements, reduced)
    folded = _lowered(spec, exprs, *_inline_negations(replacements, reduced))
    return folded if folded.ops["total"] < plain.ops["total"] else plain


def _lowered(
    spec: FunctionSpec,
    exprs: list[sp.Expr],
    replacements: list[tuple[sp.Symbol, sp.Expr]],
    reduced: list[sp.Expr],
) -> OptimizedFunction:
    """Lower a CSE'd program to the IR, split off the guards' temporaries, count the ops."""
    temps, reduced = _hoist_power_bases(replacements, reduced)
    names = {sym: f"{TEMP_PREFIX}{i}" for i, (sym, _) in enumerate(temps)}
    refs: dict[sp.Symbol, Ref] = {sym: Ref(name) for sym, name in names.items()}
    for arg in spec.inputs:
        for index, sym in enumerate(arg.symbols):
            refs[sym] = Ref(arg.name, index)
    n_guards = len(spec.guards)
    needed = _closure(reduced[:n_guards], temps)
    lowered = [(names[sym], lower(expr, refs)) for sym, expr in temps]
    guard_temps = tuple(
        Assignment(n, node)
        for (sym, _), (n, node) in zip(temps, lowered, strict=True)
        if sym in needed
    )
    body_temps = tuple(
        Assignment(n, node)
        for (sym, _), (n, node) in zip(temps, lowered, strict=True)
        if sym not in needed
    )
    nodes = [lower(e, refs) for e in reduced]
    guards = tuple(zip(nodes[:n_guards], spec.guards, strict=True))
    outputs = []
    offset = n_guards
    for out in spec.outputs:
        outputs.append((out, tuple(nodes[offset : offset + len(out.exprs)])))
        offset += len(out.exprs)
    counts = dict.fromkeys(OP_KINDS, 0)
    for node in [a.node for a in guard_temps + body_temps] + nodes:
        count_ops(node, counts)
    counts["total"] = sum(counts[k] for k in OP_KINDS)
    used = {refs[s].name for e in exprs for s in e.free_symbols if refs[s].index is not None}
    return OptimizedFunction(
        spec, guard_temps, guards, body_temps, tuple(outputs), counts, frozenset(used)
    )


def _inline_negations(
    temps: list[tuple[sp.Symbol, sp.Expr]], exprs: list[sp.Expr]
) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[sp.Expr]]:
    """Drop temporaries of the form t = -u and write -u where t was used: the sign is then
    usually absorbed by a subtraction instead of costing a negation of its own."""
    negated: dict[sp.Symbol, sp.Expr] = {}
    kept = []
    for sym, expr in temps:
        expr = expr.xreplace(negated)
        if (-expr).is_Symbol:
            negated[sym] = expr
        else:
            kept.append((sym, expr))
    return kept, [e.xreplace(negated) for e in exprs]


def _closure(exprs: list[sp.Expr], temps: list[tuple[sp.Symbol, sp.Expr]]) -> set[sp.Symbol]:
    """Temporaries that `exprs` depend on, directly or through other temporaries."""
    definitions = dict(temps)
    needed: set[sp.Symbol] = set()
    stack = [s for e in exprs for s in e.free_symbols if s in definitions]
    while stack:
        sym = stack.pop()
        if sym not in needed:
            needed.add(sym)
            stack.extend(s for s in definitions[sym].free_symbols if s in definitions)
    return needed


def _hoist_power_bases(
    temps: list[tuple[sp.Symbol, sp.Expr]], exprs: list[sp.Expr]
) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[sp.Expr]]:
    """Give every compound base of an integer power its own temporary, so x**2 of a sum
    prints as t*t with t computed once instead of the sum printed twice."""
    counter = iter(sp.numbered_symbols("_pow"))
    hoisted: dict[sp.Expr, sp.Symbol] = {}
    result: list[tuple[sp.Symbol, sp.Expr]] = []

    def visit(expr: sp.Expr) -> sp.Expr:
        if expr.is_Atom:
            return expr
        args = [visit(a) for a in expr.args]
        expr = expr.func(*args) if args != list(expr.args) else expr
        if expr.is_Pow and not expr.base.is_Atom and _printed_copies(expr.exp) >= 2:
            if expr.base not in hoisted:
                hoisted[expr.base] = next(counter)
                result.append((hoisted[expr.base], expr.base))
            return sp.Pow(hoisted[expr.base], expr.exp, evaluate=False)
        return expr

    for sym, expr in temps:
        result.append((sym, visit(expr)))
    return result, [visit(e) for e in exprs]


def _printed_copies(exp: sp.Expr) -> int:
    """How many times the IR prints the base of base**exp (see ir._lower_power)."""
    if not exp.is_Rational:
        return 1
    whole, half = divmod(abs(exp), 1)
    return int(whole) + (1 if half else 0)


def fold_constants(expr: sp.Expr) -> sp.Expr:
    """Replace every constant subtree that is not already a plain number (sqrt(3)/2,
    cos(3/10), pi) by a float literal of CONSTANT_DIGITS digits, leaving exponents alone."""
    if expr.is_Number or expr.is_Symbol:
        return expr
    if not expr.free_symbols:
        return sp.Float(expr.evalf(CONSTANT_DIGITS), CONSTANT_DIGITS)
    args = [a if (expr.is_Pow and i == 1) else fold_constants(a) for i, a in enumerate(expr.args)]
    return expr.func(*args) if args != list(expr.args) else expr
