"""Pairs of terms shared by several sums of a straight-line program, up to a common factor:
c a - c b in one sum and a - b in another become c t and t with t = a - b computed once.
CSE matches only identical terms, and the bound numbers make 0.4318 a and a different terms;
each sum that uses t then saves an add, and t costs one (Khalil's backward recursion adds the
same rotated vector entries into several components with different coefficients)."""

from __future__ import annotations

import heapq
from collections import defaultdict
from collections.abc import Iterator

import sympy as sp

Key = tuple[sp.Expr, sp.Expr, int]  # (a, b, sign of b's coefficient relative to a's)
Size = tuple[object, ...]  # a coefficient's magnitude, exactly (see _split)

MAX_GROUP = 48  # terms of one coefficient in one sum beyond which pairs are not sought


def shared_pairs(
    temps: list[tuple[sp.Symbol, sp.Expr]], exprs: list[sp.Expr]
) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[sp.Expr]]:
    """The program with each pair of terms that appears (up to a common factor) in two or more
    of its sums taken out as a temporary, the most shared pair first; the temporaries come
    just before their first use."""
    program = [e for _, e in temps] + list(exprs)
    sums = {i: _Sum(expr) for i, expr in enumerate(program) if expr.is_Add}
    rank = _Ranks()
    holders: dict[Key, set[int]] = defaultdict(set)
    for i, terms in sums.items():
        for key in terms.pairs(rank):
            holders[key].add(i)
    counter = iter(sp.numbered_symbols("_pair"))
    inserted: dict[int, list[tuple[sp.Symbol, sp.Expr]]] = defaultdict(list)
    changed: set[int] = set()
    # most shared first; entries go stale as sums change and are checked when popped
    heap = [(-len(held), rank.of_key(k), k) for k, held in holders.items() if len(held) >= 2]
    heapq.heapify(heap)
    while heap:
        count, _, best = heapq.heappop(heap)
        if -count != len(holders[best]):
            if len(holders[best]) >= 2:
                heapq.heappush(heap, (-len(holders[best]), rank.of_key(best), best))
            continue
        a, b, sign = best
        t = next(counter)
        users = sorted(holders[best])
        inserted[users[0]].append((t, a + sign * b))
        changed.update(users)
        for i in users:
            terms = sums[i]
            for gone in (a, b):
                for key in terms.pairs_with(gone, rank):
                    holders[key].discard(i)
            terms.replace(a, b, t)
            for key in terms.pairs_with(t, rank):
                holders[key].add(i)
                if len(holders[key]) >= 2:
                    heapq.heappush(heap, (-len(holders[key]), rank.of_key(key), key))
    if not changed:
        return temps, exprs
    rebuilt = [sums[i].expr() if i in changed else e for i, e in enumerate(program)]
    out_temps: list[tuple[sp.Symbol, sp.Expr]] = []
    for i, (sym, _) in enumerate(temps):
        out_temps += inserted.get(i, [])
        out_temps.append((sym, rebuilt[i]))
    for i in range(len(temps), len(program)):
        out_temps += inserted.get(i, [])
    return out_temps, rebuilt[len(temps) :]


def _split(coeff: sp.Expr) -> tuple[Size, bool]:
    """A numeric coefficient's exact magnitude as a hashable key, and whether it is negative
    (from its mpmath or rational representation: sympy's comparisons are slow)."""
    if coeff.is_Float:
        negative, mantissa, exponent, _ = coeff._mpf_
        return ("float", mantissa, exponent), bool(negative)
    p, q = coeff.as_numer_denom()
    return ("rational", abs(int(p)), int(q)), int(p) < 0


class _Sum:
    """A sum's terms {rest: (coefficient, magnitude, negative)}."""

    def __init__(self, expr: sp.Expr) -> None:
        self.terms: dict[sp.Expr, tuple[sp.Expr, Size, bool]] = {}
        for arg in expr.args:
            coeff, rest = arg.as_coeff_Mul()
            if rest in self.terms:  # (not in a canonical sum; kept whole)
                coeff += self.terms[rest][0]
            self.terms[rest] = (coeff, *_split(coeff))

    def expr(self) -> sp.Expr:
        return sp.Add(*[c * r for r, (c, _, _) in self.terms.items()])

    def replace(self, a: sp.Expr, b: sp.Expr, t: sp.Symbol) -> None:
        """c a + c' b, with c' = +-c, becomes c t."""
        self.terms[t] = self.terms.pop(a)
        del self.terms[b]

    def key(self, a: sp.Expr, b: sp.Expr, rank: _Ranks) -> Key:
        if rank(b) < rank(a):
            a, b = b, a
        return a, b, -1 if self.terms[a][2] != self.terms[b][2] else 1

    def pairs(self, rank: _Ranks) -> Iterator[Key]:
        """The pairs of terms whose coefficients are equal up to sign."""
        groups: dict[Size, list[sp.Expr]] = defaultdict(list)
        for rest, (_, size, _) in self.terms.items():
            groups[size].append(rest)
        for members in groups.values():
            if len(members) <= MAX_GROUP:
                for i, a in enumerate(members):
                    for b in members[i + 1 :]:
                        yield self.key(a, b, rank)

    def pairs_with(self, term: sp.Expr, rank: _Ranks) -> Iterator[Key]:
        """The pairs of `pairs` that contain `term`."""
        size = self.terms[term][1]
        members = [r for r, (_, s, _) in self.terms.items() if r != term and s == size]
        if len(members) + 1 <= MAX_GROUP:
            for other in members:
                yield self.key(term, other, rank)


class _Ranks:
    """A deterministic order of the terms: the order in which they are first met."""

    def __init__(self) -> None:
        self.keys: dict[sp.Expr, int] = {}

    def __call__(self, expr: sp.Expr) -> int:
        return self.keys.setdefault(expr, len(self.keys))

    def of_key(self, key: Key) -> tuple[int, int, int]:
        return (self(key[0]), self(key[1]), key[2])
