"""Sign choice of the temporaries of a straight-line program: a temporary may hold -t instead
of t when that saves negations (a negation counts as an add), e.g. t = -(a + b) costs an add
more than s = a + b, and the uses of t absorb the sign (c + t becomes c - s). Negation is exact
in floating point, so the values do not change (only the order of a sum's terms may)."""

from __future__ import annotations

from collections import ChainMap
from collections.abc import Hashable, Mapping
from typing import TypeVar

from derive.optimise.ir import Call, Div, Neg, Node, Prod, Ref, Sum, operands, own_ops

PASSES = 3  # sweeps over the candidates (a program settles after two)
DEPTH = 3  # how far a flip may pass its sign on through uses that it left negated

K = TypeVar("K", bound=Hashable)


def chosen_signs(nodes: dict[K, Node], defines: dict[str, K]) -> dict[K, Node]:
    """Every node of a program by key (`defines`: the key of each temporary's definition),
    with temporaries negated wherever that lowers the op count. Once normalised, a node pays
    for a negation only at its top (or inside a call), so only a temporary near one is tried
    (_near_negations); a use that its flip leaves negated may in turn flip (up to DEPTH
    temporaries deep), and the whole cascade is kept if it saves."""
    nodes = {key: normalise(node) for key, node in nodes.items()}
    cost = _Costs()
    uses: dict[int, tuple[Node, frozenset[str]]] = {}
    users: dict[str, list[K]] = {name: [] for name in defines}
    for key, node in nodes.items():
        for name in _temporaries(node, uses):
            if name in users and key != defines[name]:
                users[name].append(key)
    owner = {key: name for name, key in defines.items()}

    def flip(view: ChainMap[K, Node], name: str, depth: int) -> int:
        """Negate `name` in `view` (its first map takes the changes), passing the sign on to
        uses left negated where that pays; the change of the op count."""
        key = defines[name]
        before = {k: view[k] for k in (key, *users[name])}
        for k in users[name]:
            view.maps[0][k] = _negated_uses(before[k], name, uses) or before[k]
        view.maps[0][key] = _shallow(Neg(before[key]))
        delta = sum(cost(view[k]) - cost(node) for k, node in before.items())
        if depth == 0:
            return delta
        for k in users[name]:
            if k in owner and isinstance(view[k], Neg) and not isinstance(before[k], Neg | Call):
                trial = view.new_child()
                gain = flip(trial, owner[k], depth - 1)
                if gain <= 0:  # (a neutral flip passes the sign on: it may pay later)
                    view.maps[0].update(trial.maps[0])
                    delta += gain
        return delta

    for _ in range(PASSES):
        improved = False
        for name in _near_negations(nodes, defines, owner):
            trial: ChainMap[K, Node] = ChainMap({}, nodes)
            if flip(trial, name, DEPTH) < 0:
                nodes.update(trial.maps[0])
                improved = True
        if not improved:
            break
    return nodes


def _near_negations(
    nodes: Mapping[K, Node], defines: dict[str, K], owner: Mapping[K, str]
) -> list[str]:
    """The temporaries whose flip can remove a negation: those defined as one, and those
    used by a node that is a negation or by a negated argument of a call (the only places a
    normalised program pays for signs); a flip elsewhere can only add negations. A
    temporary that is a libm call keeps its sign (the C printer pairs sin and cos)."""
    near: set[str] = set()
    for key, node in nodes.items():
        if isinstance(node, Neg) and key in owner:
            near.add(owner[key])
        for negation in _negations(node):
            near |= _temporaries(negation)
    return [n for n, key in defines.items() if n in near and not isinstance(nodes[key], Call)]


def _negations(node: Node) -> list[Node]:
    """The negations a normalised node pays for: its top, and negated call arguments."""
    found: list[Node] = [node] if isinstance(node, Neg) else []
    stack = [node]
    while stack:
        current = stack.pop()
        if isinstance(current, Call):
            found += [a for a in current.args if isinstance(a, Neg)]
        stack.extend(operands(current))
    return found


def normalise(node: Node) -> Node:
    """The same value with negations moved outwards: into the signs of sums (-(a - b) is
    b - a), out of products and quotients, and double negations cancelled; a sum of negative
    terms only becomes the negation of a positive sum, so that its sign too can move on."""
    match node:
        case Neg(arg):
            inner = normalise(arg)
            rebuilt: Node = node if inner is arg else Neg(inner)
        case Sum(terms):
            new_terms = tuple((s, normalise(t)) for s, t in terms)
            same = all(n is t for (_, n), (_, t) in zip(new_terms, terms, strict=True))
            rebuilt = node if same else Sum(new_terms)
        case Prod(factors):
            new_factors = tuple(normalise(f) for f in factors)
            same = all(n is f for n, f in zip(new_factors, factors, strict=True))
            rebuilt = node if same else Prod(new_factors)
        case Div(num, den):
            new_num, new_den = normalise(num), normalise(den)
            rebuilt = node if new_num is num and new_den is den else Div(new_num, new_den)
        case Call(fn, args):
            new_args = tuple(normalise(a) for a in args)
            same = all(n is a for n, a in zip(new_args, args, strict=True))
            return node if same else Call(fn, new_args)
        case _:
            return node
    return _shallow(rebuilt)


def _shallow(node: Node) -> Node:
    """normalise of a node whose children are normalised already (the node itself when it
    is normalised, so that unchanged subtrees stay shared)."""
    match node:
        case Neg(Neg(inner)):
            return inner
        case Neg(Sum(terms)) if any(sign < 0 for sign, _ in terms):
            return _shallow(Sum(tuple((-sign, term) for sign, term in terms)))
        case Sum(terms):
            signed = [(-s, t.arg) if isinstance(t, Neg) else (s, t) for s, t in terms]
            if len(signed) == 1:
                sign, term = signed[0]
                return term if sign > 0 else Neg(term)
            positive = [t for t in signed if t[0] > 0]
            negative = [t for t in signed if t[0] < 0]
            if not positive:
                return Neg(Sum(tuple((1, term) for _, term in negative)))
            ordered = positive + negative
            if all(a[0] == b[0] and a[1] is b[1] for a, b in zip(ordered, terms, strict=True)):
                return node
            return Sum(tuple(ordered))
        case Prod(factors):
            if not any(isinstance(f, Neg) for f in factors):
                return node
            stripped, odd = _strip(factors)
            return Neg(Prod(stripped)) if odd else Prod(stripped)
        case Div(num, den):
            if not isinstance(num, Neg) and not isinstance(den, Neg):
                return node
            (num, den), odd = _strip((num, den))
            return Neg(Div(num, den)) if odd else Div(num, den)
    return node


def _strip(factors: tuple[Node, ...]) -> tuple[tuple[Node, ...], bool]:
    """Factors without their negations, and whether an odd number was removed."""
    negated = [isinstance(f, Neg) for f in factors]
    stripped = tuple(f.arg if isinstance(f, Neg) else f for f in factors)
    return stripped, sum(negated) % 2 == 1


def _negated_uses(
    node: Node, name: str, memo: dict[int, tuple[Node, frozenset[str]]]
) -> Node | None:
    """Normalised `node` with every use of temporary `name` negated, rebuilding only the
    paths to those uses; None where `name` does not occur (`memo` as for _temporaries)."""
    if name not in _temporaries(node, memo):
        return None
    match node:
        case Ref(n, None) if n == name:
            return Neg(node)
        case Neg(arg):
            new = _negated_uses(arg, name, memo)
            return None if new is None else _shallow(Neg(new))
        case Sum(terms):
            changed = [_negated_uses(t, name, memo) for _, t in terms]
            if all(c is None for c in changed):
                return None
            return _shallow(
                Sum(
                    tuple(
                        (s, t if c is None else c) for (s, t), c in zip(terms, changed, strict=True)
                    )
                )
            )
        case Prod(factors) | Call(_, factors):
            changed = [_negated_uses(f, name, memo) for f in factors]
            if all(c is None for c in changed):
                return None
            new_factors = tuple(
                f if c is None else c for f, c in zip(factors, changed, strict=True)
            )
            if isinstance(node, Call):
                return Call(node.fn, new_factors)
            return _shallow(Prod(new_factors))
        case Div(num, den):
            new_num, new_den = _negated_uses(num, name, memo), _negated_uses(den, name, memo)
            if new_num is None and new_den is None:
                return None
            return _shallow(Div(new_num or num, new_den or den))
    return None


_NONE: frozenset[str] = frozenset()


def _temporaries(
    node: Node, memo: dict[int, tuple[Node, frozenset[str]]] | None = None
) -> frozenset[str]:
    """The temporaries a node uses (memoised per node object when `memo` is given)."""
    if memo is not None:
        hit = memo.get(id(node))
        if hit is not None and hit[0] is node:
            return hit[1]
    if isinstance(node, Ref):
        found = frozenset((node.name,)) if node.index is None else _NONE
    else:
        found = _NONE.union(*(_temporaries(operand, memo) for operand in operands(node)))
    if memo is not None:
        memo[id(node)] = (node, found)
    return found


class _Costs:
    """Ops of a node as ir.count_ops counts them (every kind together), memoised per node
    object: a flip rebuilds only the paths to the uses, so the rest is counted once."""

    def __init__(self) -> None:
        self.memo: dict[int, tuple[Node, int]] = {}

    def __call__(self, node: Node) -> int:
        hit = self.memo.get(id(node))
        if hit is not None and hit[0] is node:
            return hit[1]
        total = own_ops(node)[1] + sum(self(operand) for operand in operands(node))
        self.memo[id(node)] = (node, total)
        return total
