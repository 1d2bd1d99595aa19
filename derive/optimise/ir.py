"""A tiny expression IR between sympy and the printers, so every target prints the same tree
and the op counter counts exactly what is printed (a negation counts as an add)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import sympy as sp


@dataclass(frozen=True)
class Num:
    """A literal (non-negative; negative literals only as a whole-expression constant)."""

    value: float


@dataclass(frozen=True)
class Ref:
    """A temporary (`index` None) or an entry of an input array."""

    name: str
    index: int | None = None


@dataclass(frozen=True)
class Macro:
    """A precision-dependent named constant (a tolerance)."""

    name: str


@dataclass(frozen=True)
class Neg:
    arg: Node


@dataclass(frozen=True)
class Sum:
    """Terms with signs: +1 added, -1 subtracted; a leading -1 is a negation."""

    terms: tuple[tuple[int, Node], ...]


@dataclass(frozen=True)
class Prod:
    factors: tuple[Node, ...]


@dataclass(frozen=True)
class Div:
    num: Node
    den: Node


@dataclass(frozen=True)
class Call:
    """A libm function: sin, cos, atan2, sqrt, fabs; or sign (-1, 0, 1; two comparisons,
    not counted as arithmetic)."""

    fn: str
    args: tuple[Node, ...]


Node = Num | Ref | Macro | Neg | Sum | Prod | Div | Call

OP_KINDS = ("mul", "add", "div", "trig", "sqrt")
_TRIG = {"sin", "cos", "atan2"}


class Atan2(sp.Function):  # type: ignore[misc]
    """atan2(y, x) kept as written: sympy's own atan2 rewrites itself to atan(y/x) when it
    can prove x > 0, which loses the quadrant handling and costs a division."""

    nargs = 2

    def _eval_evalf(self, prec: int) -> sp.Expr:
        return sp.atan2(*self.args)._eval_evalf(prec)


class Select(sp.Function):  # type: ignore[misc]
    """Select(c, a, b) = a if c > 0 else b (also b when c is NaN): a branch without control
    flow, printed as ?: in C, if_else in CasADi, where in numpy."""

    nargs = 3

    @classmethod
    def eval(cls, c: sp.Expr, a: sp.Expr, b: sp.Expr) -> sp.Expr | None:
        if c.is_Number:
            return a if c > 0 else b
        return None


class Finite(sp.Function):  # type: ignore[misc]
    """1 if x is finite, 0 for NaN and +-inf (x - x would be simplified away by sympy)."""

    nargs = 1

    @classmethod
    def eval(cls, x: sp.Expr) -> sp.Expr | None:
        return sp.Integer(1) if x.is_Number and x.is_finite else None


class Tolerance(sp.Symbol):  # type: ignore[misc]
    """A named tolerance whose value depends on the precision: a macro in C
    (PREFIX_NAME, see derive.status.TOLERANCES), the double value in Python."""


_SYMPY_CALLS = {
    sp.sin: "sin",
    sp.cos: "cos",
    Atan2: "atan2",
    sp.Abs: "fabs",
    sp.sign: "sign",
    Select: "select",
    Finite: "finite",
}


def count_ops(node: Node, counts: dict[str, int]) -> None:
    """Add the operations of `node` (as printed) to `counts`."""
    kind, number = own_ops(node)
    if kind is not None:
        counts[kind] += number
    for operand in operands(node):
        count_ops(operand, counts)


def own_ops(node: Node) -> tuple[str | None, int]:
    """The kind and number of the operations `node` itself prints, its operands apart."""
    match node:
        case Neg():
            return "add", 1
        case Sum(terms):
            return "add", len(terms) - 1 + (1 if terms[0][0] < 0 else 0)
        case Prod(factors):
            return "mul", len(factors) - 1
        case Div():
            return "div", 1
        case Call(fn):
            if fn in _TRIG:
                return "trig", 1
            if fn == "sqrt":
                return "sqrt", 1
    return None, 0


def operands(node: Node) -> tuple[Node, ...]:
    """The nodes `node` applies its operation to."""
    match node:
        case Neg(arg):
            return (arg,)
        case Sum(terms):
            return tuple(term for _, term in terms)
        case Prod(factors):
            return factors
        case Div(num, den):
            return (num, den)
        case Call(_, args):
            return args
    return ()


def renamed(node: Node, names: Mapping[str, str]) -> Node:
    """`node` with the temporaries named in `names` read under their new names."""
    match node:
        case Ref(name, None) if name in names:
            return Ref(names[name])
        case Neg(arg):
            return Neg(renamed(arg, names))
        case Sum(terms):
            return Sum(tuple((sign, renamed(term, names)) for sign, term in terms))
        case Prod(factors):
            return Prod(tuple(renamed(f, names) for f in factors))
        case Div(num, den):
            return Div(renamed(num, names), renamed(den, names))
        case Call(fn, args):
            return Call(fn, tuple(renamed(a, names) for a in args))
    return node


def lower(expr: sp.Expr, refs: Mapping[sp.Symbol, Ref]) -> Node:
    """Translate a sympy expression (after CSE) into the IR; `refs` names every free symbol."""
    if isinstance(expr, Tolerance):
        return Macro(expr.name)
    if expr.is_Symbol:
        return refs[expr]
    if expr.is_number:  # (not free_symbols, which walks the whole tree at every level)
        return Num(float(expr))
    if expr.is_Add:
        return _lower_add(expr, refs)
    if expr.is_Mul:
        coeff, rest = expr.as_coeff_Mul()
        if coeff < 0:
            return Neg(_lower_product(-coeff, rest, refs))
        return _lower_product(coeff, rest, refs)
    if expr.is_Pow:
        return _lower_product(sp.Integer(1), expr, refs)
    if expr.func in _SYMPY_CALLS:
        return Call(_SYMPY_CALLS[expr.func], tuple(lower(a, refs) for a in expr.args))
    raise ValueError(f"cannot lower {type(expr).__name__}: {expr}")


def _lower_add(expr: sp.Expr, refs: Mapping[sp.Symbol, Ref]) -> Node:
    """A sum with positive terms first; terms sharing a numeric factor are grouped, so
    0.4318*a + 0.4318*b prints as 0.4318 * (a + b) (sympy distributes numbers over sums)."""
    groups: dict[sp.Expr, list[tuple[int, sp.Expr]]] = {}
    for term in expr.args:
        coeff, rest = term.as_coeff_Mul()
        sign = -1 if coeff < 0 else 1
        groups.setdefault(abs(coeff), []).append((sign, rest))
    terms: list[tuple[int, Node]] = []
    for coeff, members in groups.items():
        if coeff == 1 or len(members) == 1:
            terms += [(sign, _lower_product(coeff, rest, refs)) for sign, rest in members]
            continue
        inner = _signed_sum([(sign, lower(rest, refs)) for sign, rest in members])
        if inner.terms[0][0] < 0:
            inner = Sum(tuple((-sign, node) for sign, node in inner.terms))
            terms.append((-1, Prod((Num(float(coeff)), inner))))
        else:
            terms.append((1, Prod((Num(float(coeff)), inner))))
    return _signed_sum(terms)


def _signed_sum(terms: list[tuple[int, Node]]) -> Sum:
    """A Sum with its positive terms first, so a negation is printed only when needed."""
    return Sum(tuple([t for t in terms if t[0] > 0] + [t for t in terms if t[0] < 0]))


def _lower_product(coeff: sp.Expr, expr: sp.Expr, refs: Mapping[sp.Symbol, Ref]) -> Node:
    numerator: list[Node] = [] if coeff == 1 else [Num(float(coeff))]
    denominator: list[Node] = []
    for factor in sp.Mul.make_args(expr):
        if factor == 1:
            continue
        if factor.is_Pow and factor.exp.is_Rational:
            base, exp = factor.base, factor.exp
            target = denominator if exp < 0 else numerator
            target.extend(_lower_power(base, abs(exp), refs))
        else:
            numerator.append(lower(factor, refs))
    num: Node = _product(numerator) if numerator else Num(1.0)
    return Div(num, _product(denominator)) if denominator else num


def _lower_power(base: sp.Expr, exp: sp.Rational, refs: Mapping[sp.Symbol, Ref]) -> list[Node]:
    """x**n as n factors (x*x*...), x**(1/2) as sqrt(x), x**(n/2) as sqrt(x)*x*..."""
    whole, half = divmod(exp, 1)
    if half not in (0, sp.Rational(1, 2)):
        raise ValueError(f"unsupported exponent {exp}")
    lowered = lower(base, refs)
    factors = [lowered] * int(whole)
    if half:
        factors.append(Call("sqrt", (lowered,)))
    return factors


def _product(factors: list[Node]) -> Node:
    return factors[0] if len(factors) == 1 else Prod(tuple(factors))
