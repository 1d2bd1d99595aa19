"""Explicit trigonometric-polynomial forms of the dynamics (the "explicit model" of
Armstrong, Khatib and Burdick, 1986, derived exactly instead of truncated): an expression is
expanded into a sum of products of sines and cosines of the joint variables (angle sums of
parallel axes recombined by trigsimp), where the numeric constants of the robot collapse
terms that a recursive algorithm computes separately. Used where it is cheaper: gravity."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import sympy as sp


def gradient(U: sp.Expr, q: Sequence[sp.Symbol], polynomials: TrigPolynomials) -> list[sp.Expr]:
    """dU/dq_j for every j, each as a reduced trigonometric polynomial.

    U is expanded with every sin/cos atom replaced by a symbol (so that expansion does not
    touch the trigonometric functions), differentiated by the chain rule (d cos(a)/dq =
    -sin(a) da/dq) plus the explicit dependence on prismatic joint variables, and each entry
    is reduced by `polynomials` (c2 c3 - s2 s3 = cos(q2 + q3) on parallel axes)."""
    atoms = sorted(U.atoms(sp.sin, sp.cos), key=sp.default_sort_key)
    names: dict[sp.Expr, sp.Symbol] = {}
    for atom in atoms:
        for func in (sp.sin, sp.cos):
            partner = func(atom.args[0])
            names.setdefault(partner, sp.Symbol(f"_trig{len(names)}"))
    back = {symbol: atom for atom, symbol in names.items()}
    polynomial = sp.expand(U.xreplace(names))
    result = []
    for qj in q:
        derivative = sp.diff(polynomial, qj)  # prismatic joints appear explicitly
        for atom, symbol in names.items():
            slope = sp.diff(atom.args[0], qj)
            if slope == 0 or not polynomial.has(symbol):
                continue
            if atom.func == sp.cos:
                d_atom = -names[sp.sin(atom.args[0])] * slope
            else:
                d_atom = names[sp.cos(atom.args[0])] * slope
            derivative += sp.diff(polynomial, symbol) * d_atom
        entry = sp.expand(derivative).xreplace(back)
        reduced = polynomials.simplest(entry) if entry != 0 else sp.Integer(0)
        result.append(entry if reduced is None else reduced)
    return result


class TrigPolynomials:
    """Rewrites expressions of a chain's joint angles as reduced trigonometric polynomials:
    each revolute joint's angle a_i (q_i plus its offset) gets symbols c_i, s_i, and each run
    of parallel revolute axes the cumulative angles u_k = a_start + ... + a_k, so that a
    product such as c2 c3 - s2 s3 is the single cos(u3). Expressions are expanded in these
    symbols and reduced modulo s^2 + c^2 = 1 (a canonical form); of the plain and the merged
    polynomial the one with fewer operations is kept."""

    def __init__(self, angles: Sequence[sp.Expr | None], parallel: Sequence[bool]) -> None:
        """angles[i]: joint i's angle (None for a prismatic joint); parallel[i]: axis i is
        parallel to axis i-1 (both revolute)."""
        self.names: dict[sp.Expr, sp.Symbol] = {}
        self.back: dict[sp.Symbol, sp.Expr] = {}
        self.merge: dict[sp.Symbol, sp.Expr] = {}
        self.relations: list[sp.Expr] = []
        self.sines: list[sp.Symbol] = []
        self.cosines: list[sp.Symbol] = []
        cumulative: sp.Expr | None = None
        previous: tuple[sp.Symbol, sp.Symbol] | None = None
        for i, angle in enumerate(angles):
            if angle is None:
                cumulative, previous = None, None
                continue
            c, s = self._pair(f"c{i}", f"s{i}", angle)
            if parallel[i] and cumulative is not None and previous is not None:
                cumulative = cumulative + angle
                cu, su = self._pair(f"cu{i}", f"su{i}", cumulative)
                cp, sp_ = previous
                # a_i = u_i - u_(i-1)
                self.merge[c] = cu * cp + su * sp_
                self.merge[s] = su * cp - cu * sp_
                previous = (cu, su)
            else:
                cumulative, previous = angle, (c, s)

    def _pair(self, c_name: str, s_name: str, angle: sp.Expr) -> tuple[sp.Symbol, sp.Symbol]:
        c, s = sp.Symbol(f"_{c_name}"), sp.Symbol(f"_{s_name}")
        self.names[sp.cos(angle)] = c
        self.names[sp.sin(angle)] = s
        self.back[c], self.back[s] = sp.cos(angle), sp.sin(angle)
        self.relations.append(s**2 + c**2 - 1)
        self.sines.append(s)
        self.cosines.append(c)
        return c, s

    def _reduced(self, polynomial: sp.Expr) -> sp.Expr:
        gens = (*self.sines, *self.cosines)  # lex: s^2 is rewritten as 1 - c^2
        _, remainder = sp.reduced(polynomial, self.relations, *gens, order="lex")
        return remainder

    def simplest(self, expr: sp.Expr) -> sp.Expr | None:
        """The cheaper reduced polynomial form of expr, or None when expr has trigonometric
        atoms this chain does not name (the caller keeps its own form)."""
        named = expr.xreplace(self.names)
        if named.atoms(sp.sin, sp.cos):
            return None
        plain = self._reduced(sp.expand(named))
        merged = self._reduced(sp.expand(named.xreplace(self.merge))) if self.merge else plain
        best = min((plain, merged), key=sp.count_ops)
        return best.xreplace(self.back)


def chain_polynomials(frames: Sequence[Any], q: Sequence[sp.Symbol]) -> TrigPolynomials:
    """TrigPolynomials for joint frames (newton_euler.JointFrame): a revolute joint's angle
    is q_i plus the constant that its frame's rotation carries (q_i alone when that constant
    is a multiple of pi/2, which sympy folds into sin/cos of q_i), and an axis is parallel to
    the previous one when the relative rotation keeps z."""
    angles: list[sp.Expr | None] = []
    parallel: list[bool] = []
    for i, frame in enumerate(frames):
        if not frame.revolute:
            angles.append(None)
            parallel.append(False)
            continue
        atoms = [a for a in frame.R.atoms(sp.sin, sp.cos) if a.has(q[i])]
        arguments = {a.args[0] for a in atoms}
        angles.append(arguments.pop() if len(arguments) == 1 else q[i])
        z = [sp.simplify(v) for v in frame.R[:, 2]]
        # (a tree's link merges only with the link before it when it hangs from that one)
        chained = i > 0 and frame.parent == i - 1
        parallel.append(chained and frames[i - 1].revolute and z == [0, 0, 1])
    return TrigPolynomials(angles, parallel)
