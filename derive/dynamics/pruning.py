"""Significance pruning of the inverse dynamics (Armstrong, Khatib and Burdick 1986 dropped
the terms of the explicit PUMA model below 1%; here automated, with a guarantee). The model
tau = A(q) qdd + B(q) [qd qd] + C(q) [qd^2] + G(q) + friction is written out term by term,
each a constant times a product of sines and cosines (and of prismatic joint variables);
over the workspace (q within the limits, |qd_j| <= V, |qdd_j| <= W) a term's contribution
to tau_i is at most |constant| times the bounds of its factors (1 for a sine or cosine, the
largest |limit| for a prismatic variable, W, V^2). Per joint the smallest terms are dropped
while their bounds add up to at most `fraction` of the joint's torque limit, so the pruned
torque is certified within that of the exact one everywhere in the workspace."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp


@dataclass(frozen=True)
class PrunedTorques:
    """The pruned torques, the certified bound of each joint's error, and term counts."""

    torques: tuple[sp.Expr, ...]
    bounds: tuple[float, ...]  # |pruned - exact| <= bounds[i] over the workspace
    kept: int
    dropped: int


@dataclass(frozen=True)
class _Term:
    expr: sp.Expr  # its contribution to the torque (with its qdd or qd factors)
    bound: float


def prune(
    rows: Sequence[Sequence[tuple[sp.Expr, sp.Expr, float]]],
    exact: Sequence[sp.Expr],
    limits: dict[sp.Symbol, float],
    torque_limits: Sequence[float],
    fraction: float,
) -> PrunedTorques:
    """rows[i]: (explicit coefficient of q, its multiplier such as qdd_j or qd_j qd_k, the
    multiplier's bound) for joint i; `exact` the terms kept as they are (friction); `limits`
    the largest |q_j| of each prismatic joint variable."""
    torques, bounds = [], []
    kept = dropped = 0
    for i, row in enumerate(rows):
        terms = [
            _Term(term * multiplier, _bound(term, limits) * scale)
            for coefficient, multiplier, scale in row
            for term in sp.Add.make_args(sp.expand(coefficient))
            if term != 0
        ]
        terms.sort(key=lambda t: t.bound)
        budget = fraction * torque_limits[i]
        spent = 0.0
        remaining = []
        for term in terms:
            if spent + term.bound <= budget:
                spent += term.bound
                dropped += 1
            else:
                remaining.append(term.expr)
        kept += len(remaining)
        torques.append(sp.Add(*remaining) + exact[i])
        bounds.append(spent)
    return PrunedTorques(tuple(torques), tuple(bounds), kept, dropped)


def _bound(term: sp.Expr, limits: dict[sp.Symbol, float]) -> float:
    """The largest |term| for q within the limits: |sin|, |cos| <= 1, |q_j| <= limits[q_j]."""
    coefficient, rest = term.as_coeff_Mul()
    bound = abs(float(coefficient))
    for factor in sp.Mul.make_args(rest):
        base, exponent = factor.as_base_exp()
        if factor == 1 or isinstance(base, (sp.sin, sp.cos)):
            continue
        if base in limits and exponent.is_Integer and exponent > 0:
            bound *= limits[base] ** int(exponent)
            continue
        raise ValueError(f"pruning: no bound for the factor {factor} of an explicit term")
    return bound
