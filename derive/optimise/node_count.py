"""A memoised node count for sympy's canonical ordering. sympy's cse(order="canonical")
sorts the arguments of every Add and Mul it rebuilds by their tree size, and its
sympy.core.sorting._node_count walks the whole tree each time: on Newton-Euler expressions,
whose subtrees are shared many times over, that walk was half of the generation time. The
count is the same number, so the order, and the generated code, do not change."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from contextlib import contextmanager

import sympy as sp
from sympy.core import sorting


@contextmanager
def memoised_node_count() -> Iterator[None]:
    """Within the block, sympy's ordering counts each distinct subexpression once."""
    original = sorting._node_count
    cache: dict[sp.Basic, float] = {}

    def count(expr: sp.Basic) -> float:
        cached = cache.get(expr)
        if cached is None:
            cached = 0.5 if expr.is_Float else 1 + sum(map(count, expr.args))
            cache[expr] = cached
        return cached

    sorting._node_count = count
    try:
        yield
    finally:
        sorting._node_count = original


def tree_size(exprs: Iterable[sp.Basic], limit: int | None = None) -> int:
    """Nodes of the expressions written out as trees (shared subtrees counted at every use):
    the work of CSE and of sympy's canonical ordering grows with it, not with the DAG. Each
    distinct subexpression is visited once; with `limit`, stops once the count passes it."""
    memo: dict[sp.Basic, int] = {}

    def size(expr: sp.Basic) -> int:
        cached = memo.get(expr)
        if cached is None:
            cached = 1 + sum(map(size, expr.args))
            memo[expr] = cached
        return cached

    total = 0
    for expr in exprs:
        total += size(sp.sympify(expr))
        if limit is not None and total > limit:
            break
    return total


# The expression-size budget: a form on sympy trees is tried only when its outputs, written
# out as trees, have at most this many nodes (CSE's work grows with that size, which explodes
# on general twists, where every number times a sum is distributed); the substituted forms,
# whose size grows as the recursion's steps, are always there.
TREE_BUDGET = 5_000_000


def affordable(exprs: Iterable[sp.Basic], budget: int = TREE_BUDGET) -> bool:
    """Whether a form on sympy trees is within the expression-size budget."""
    return tree_size(exprs, budget) <= budget


def inlined_size(
    exprs: Iterable[sp.Basic], definitions: Iterable[tuple[sp.Symbol, sp.Basic]]
) -> int:
    """tree_size of the expressions with every named definition written back in place: the
    size of the same recursion on sympy trees, known from its substituted form without
    building the trees (whose construction alone explodes with them)."""
    sizes: dict[sp.Basic, int] = {}
    memo: dict[sp.Basic, int] = {}

    def size(expr: sp.Basic) -> int:
        cached = memo.get(expr)
        if cached is None:
            cached = sizes.get(expr, 1) if not expr.args else 1 + sum(map(size, expr.args))
            memo[expr] = cached
        return cached

    for symbol, expr in definitions:
        sizes[symbol] = size(sp.sympify(expr))
    return sum(size(sp.sympify(e)) for e in exprs)
