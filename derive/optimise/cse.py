"""Optimisation of function specs: CSE across all outputs, lowering to the IR, op counts."""

from __future__ import annotations

import dataclasses
import heapq
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import ClassVar

import sympy as sp

from derive.optimise.ir import OP_KINDS, Node, Ref, Tolerance, count_ops, lower, operands, renamed
from derive.optimise.node_count import memoised_node_count
from derive.optimise.shared_pairs import shared_pairs
from derive.optimise.signs import chosen_signs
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
    returned: Node | None = None
    macros: frozenset[str] = frozenset()

    @property
    def n_temps(self) -> int:
        return len(self.guard_temps) + len(self.temps)


class Stopwatch:
    """Seconds spent in optimize() since the last reset, for the generation-time report;
    `listener`, when set, is told of every optimised candidate (`dhgen generate --verbose`)."""

    seconds = 0.0
    listener: ClassVar[Callable[[OptimizedFunction, float], None] | None] = None

    @classmethod
    def reset(cls) -> float:
        elapsed, cls.seconds = cls.seconds, 0.0
        return elapsed


def optimize(spec: FunctionSpec) -> OptimizedFunction:
    """CSE over guards and all outputs together, then lower every expression to the IR.

    Variants, the cheapest kept: numeric parameters bound before or after CSE (when the spec
    has placeholders), and the CSE'd program as it is or with negated temporaries folded into
    their uses and sums factored."""
    start = time.perf_counter()
    try:
        result = _optimize(spec)
    finally:
        Stopwatch.seconds += time.perf_counter() - start
    if Stopwatch.listener is not None:
        Stopwatch.listener(result, time.perf_counter() - start)
    return result


def _optimize(spec: FunctionSpec) -> OptimizedFunction:
    """optimize without the timing."""
    defined = [sym for sym, _ in spec.definitions]
    if len(set(defined)) != len(defined):
        raise ValueError(f"{spec.name}: a named definition is given twice")
    exact = [e for _, e in spec.definitions]
    exact += [g.expr for g in spec.guards] + [e for out in spec.outputs for e in out.exprs]
    if spec.returns is not None:
        exact += list(spec.returns.exprs)
    constants = dict(spec.constants)
    programs = []
    # with no placeholder in the expressions both bindings give the same program (binding
    # after CSE then finds nothing to substitute or fold), and ties keep the first
    for late in (False, True) if _mentions(exact, constants) else (False,):
        early = Binder({} if late else constants)
        exprs = [early(e) for e in exact]
        bind = Binder(constants) if late else None
        temps, reduced = _cse(exprs, defined, bind)
        programs.append((_lowered(spec, temps, reduced), exprs, bind, temps, reduced))
    # the binding whose plain program is cheaper gets the rewrites (trying them on both cost a
    # sixth of the CSE work and won 3 ops over the 6 robots of robots/)
    plain, exprs, bind, temps, reduced = min(programs, key=lambda p: p[0].ops["total"])
    candidates = [plain]
    # (the negations inlined without factoring never beat both of these on robots/)
    candidates.append(_lowered(spec, *_factored(*_inline_negations(temps, reduced))))
    if spec.prefactor:
        # sums factored before CSE, on sin and cos too (c1 a + c1 b = c1 (a + b), with
        # a + b then shared by the rows that repeat it: the tool position of fk)
        collect = _Collector(trig=True)
        pre = [collect(e) for e in exprs]
        candidates.append(_lowered(spec, *_inline_negations(*_cse(pre, defined, bind))))
    return _without_dead_temps(
        _without_repeated_temps(_with_chosen_signs(min(candidates, key=lambda f: f.ops["total"])))
    )


def _mentions(exprs: Iterable[sp.Expr], symbols: Mapping[sp.Symbol, object]) -> bool:
    """Whether any of `symbols` occurs in the expressions (each shared subtree visited once:
    sympy's free_symbols walks the expressions as trees)."""
    if not symbols:
        return False
    seen: set[sp.Basic] = set()
    stack: list[sp.Basic] = list(exprs)
    while stack:
        expr = stack.pop()
        if expr in seen:
            continue
        seen.add(expr)
        if expr.is_Symbol:
            if expr in symbols:
                return True
        else:
            stack.extend(expr.args)
    return False


def _without_dead_temps(fn: OptimizedFunction) -> OptimizedFunction:
    """`fn` without the temporaries that no guard, output, return value or live temporary
    reads: a rewrite after CSE can leave one behind (a product that a shared pair or a
    repeated temporary replaced in its last use), which C would warn about as unused."""
    roots = [n for n, _ in fn.guards] + [n for _, ns in fn.outputs for n in ns]
    roots += [] if fn.returned is None else [fn.returned]
    read = set().union(*map(_refs, roots))
    kept = []
    for a in reversed(fn.guard_temps + fn.temps):
        if Ref(a.name) in read:
            read |= _refs(a.node)
            kept.append(a.name)
    if len(kept) == fn.n_temps:
        return fn
    live = set(kept)
    guard_temps = tuple(a for a in fn.guard_temps if a.name in live)
    temps = tuple(a for a in fn.temps if a.name in live)
    return dataclasses.replace(
        fn,
        guard_temps=guard_temps,
        temps=temps,
        ops=_counted([a.node for a in guard_temps + temps] + roots),
        used_inputs=frozenset(r.name for r in read if r.index is not None),
    )


def _refs(node: Node) -> set[Ref]:
    """The temporaries (Refs without an index) and input elements a node reads."""
    found: set[Ref] = set()
    stack = [node]
    while stack:
        current = stack.pop()
        if isinstance(current, Ref):
            found.add(current)
        else:
            stack.extend(operands(current))
    return found


def _without_repeated_temps(fn: OptimizedFunction) -> OptimizedFunction:
    """`fn` with every temporary that computes what an earlier one does replaced by it: the
    rewrites after CSE (hoisted powers, shared pairs, chosen signs) can make two temporaries
    equal, e.g. a product of a symbol by a parameter that two definitions both named; and
    every copy of another temporary (a named step that a rotation by pi or a zero term left
    equal to an earlier one) replaced by the original."""
    first: dict[Node, str] = {}
    names: dict[str, str] = {}

    def kept(assignments: tuple[Assignment, ...]) -> tuple[Assignment, ...]:
        result = []
        for a in assignments:
            node = renamed(a.node, names)
            earlier = node.name if isinstance(node, Ref) and node.index is None else None
            earlier = earlier or first.get(node)
            if earlier is not None:
                names[a.name] = earlier
                continue
            first[node] = a.name
            result.append(Assignment(a.name, node))
        return tuple(result)

    guard_temps, temps = kept(fn.guard_temps), kept(fn.temps)
    if not names:
        return fn
    guards = tuple((renamed(node, names), g) for node, g in fn.guards)
    outputs = tuple(
        (out, tuple(renamed(node, names) for node in nodes)) for out, nodes in fn.outputs
    )
    returned = None if fn.returned is None else renamed(fn.returned, names)
    nodes = [a.node for a in guard_temps + temps] + [n for n, _ in guards]
    nodes += [n for _, ns in outputs for n in ns] + ([] if returned is None else [returned])
    return dataclasses.replace(
        fn,
        guard_temps=guard_temps,
        temps=temps,
        guards=guards,
        outputs=outputs,
        ops=_counted(nodes),
        returned=returned,
    )


def _with_chosen_signs(fn: OptimizedFunction) -> OptimizedFunction:
    """`fn` with its temporaries negated where that saves negations (optimise/signs.py)."""
    nodes: dict[tuple[str, int, int], Node] = {}
    defines = {}
    for kind, assignments in (("guard_temp", fn.guard_temps), ("temp", fn.temps)):
        for i, a in enumerate(assignments):
            nodes[kind, i, 0] = a.node
            defines[a.name] = (kind, i, 0)
    for i, (node, _) in enumerate(fn.guards):
        nodes["guard", i, 0] = node
    for k, (_, exprs) in enumerate(fn.outputs):
        for i, node in enumerate(exprs):
            nodes["output", k, i] = node
    if fn.returned is not None:
        nodes["returned", 0, 0] = fn.returned
    chosen = chosen_signs(nodes, defines)
    if chosen == nodes:
        return fn
    guard_temps, temps = (
        tuple(Assignment(a.name, chosen[kind, i, 0]) for i, a in enumerate(assignments))
        for kind, assignments in (("guard_temp", fn.guard_temps), ("temp", fn.temps))
    )
    return dataclasses.replace(
        fn,
        guard_temps=guard_temps,
        temps=temps,
        guards=tuple((chosen["guard", i, 0], g) for i, (_, g) in enumerate(fn.guards)),
        outputs=tuple(
            (out, tuple(chosen["output", k, i] for i in range(len(exprs))))
            for k, (out, exprs) in enumerate(fn.outputs)
        ),
        ops=_counted(chosen.values()),
        returned=chosen.get(("returned", 0, 0)),
    )


def _counted(nodes: Iterable[Node]) -> dict[str, int]:
    """The ops of a program's nodes by kind, and their total."""
    counts = dict.fromkeys(OP_KINDS, 0)
    for node in nodes:
        count_ops(node, counts)
    counts["total"] = sum(counts[k] for k in OP_KINDS)
    return counts


def _in_dependency_order(temps: list[tuple[sp.Symbol, sp.Expr]]) -> list[tuple[sp.Symbol, sp.Expr]]:
    """Order CSE temporaries and named definitions so each comes after what it uses (stable:
    the earliest item whose dependencies are met goes first; Kahn's algorithm with the
    ready items in a heap by position)."""
    names = {sym: index for index, (sym, _) in enumerate(temps)}
    if len(names) != len(temps):
        raise ValueError("a temporary is defined twice")
    waiting = [0] * len(temps)
    dependents: list[list[int]] = [[] for _ in temps]
    for index, (_, expr) in enumerate(temps):
        for dep in {names[s] for s in expr.free_symbols if s in names}:
            waiting[index] += 1
            dependents[dep].append(index)
    ready = [index for index, count in enumerate(waiting) if count == 0]
    heapq.heapify(ready)
    ordered = []
    while ready:
        index = heapq.heappop(ready)
        ordered.append(temps[index])
        for user in dependents[index]:
            waiting[user] -= 1
            if waiting[user] == 0:
                heapq.heappush(ready, user)
    if len(ordered) != len(temps):
        raise ValueError("cyclic definitions")
    return ordered


class Binder:
    """Substitutes numbers for placeholder symbols and folds every constant subtree that is
    not already a plain number (sqrt(3)/2 from cos(pi/6), cos(3/10) of a tool rotation) into
    a float literal of CONSTANT_DIGITS digits, so the final rounding to double is the only
    one. Memoised per subexpression: the expressions are DAGs whose trees are exponential."""

    def __init__(self, constants: dict[sp.Symbol, sp.Expr]) -> None:
        self.constants = constants
        self.cache: dict[sp.Expr, tuple[sp.Expr, bool]] = {}

    def __call__(self, expr: sp.Expr) -> sp.Expr:
        return self._visit(expr)[0]

    def _visit(self, expr: sp.Expr) -> tuple[sp.Expr, bool]:
        """(rewritten expression, whether it is constant)."""
        cached = self.cache.get(expr)
        if cached is not None:
            return cached
        if expr.is_Symbol:
            value = self.constants.get(expr)
            result = (expr, False) if value is None else self._visit(value)
        elif expr.is_Number:
            result = (expr, True)
        elif not expr.args:
            result = (sp.Float(expr.evalf(CONSTANT_DIGITS), CONSTANT_DIGITS), True)
        else:
            visited = [
                (a, True) if (expr.is_Pow and i == 1) else self._visit(a)
                for i, a in enumerate(expr.args)
            ]
            args = [a for a, _ in visited]
            rebuilt = expr.func(*args) if args != list(expr.args) else expr
            if all(const for _, const in visited) and not rebuilt.is_Number:
                rebuilt = sp.Float(rebuilt.evalf(CONSTANT_DIGITS), CONSTANT_DIGITS)
            result = (rebuilt, all(const for _, const in visited) or rebuilt.is_Number)
        self.cache[expr] = result
        return result


def _lowered(
    spec: FunctionSpec,
    replacements: list[tuple[sp.Symbol, sp.Expr]],
    reduced: list[sp.Expr],
) -> OptimizedFunction:
    """Lower a CSE'd program to the IR, split off the guards' temporaries, count the ops."""
    free_of = _FreeSymbols()  # sympy walks the tree at every call; most temps stay the same
    # binding numbers can cancel terms: drop dead temps
    live = _closure(reduced, replacements, free_of)
    merged = _merge_single_use_sums([t for t in replacements if t[0] in live], reduced)
    temps, reduced = _hoist_power_bases(*shared_pairs(*merged))
    names = {sym: f"{TEMP_PREFIX}{i}" for i, (sym, _) in enumerate(temps)}
    refs: dict[sp.Symbol, Ref] = {sym: Ref(name) for sym, name in names.items()}
    for arg in spec.inputs:
        for index, sym in enumerate(arg.symbols):
            refs[sym] = Ref(arg.name, index)
    program = [e for _, e in temps] + list(reduced)
    program_symbols = set().union(*(free_of(e) for e in program))
    macros = frozenset(s.name for s in program_symbols if isinstance(s, Tolerance))
    n_guards = len(spec.guards)
    needed = _closure(reduced[:n_guards], temps, free_of)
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
    counts = _counted([a.node for a in guard_temps + body_temps] + nodes)
    used = {
        refs[s].name
        for s in program_symbols
        if not isinstance(s, Tolerance) and refs[s].index is not None
    }
    returned = nodes[offset] if spec.returns is not None else None
    return OptimizedFunction(
        spec,
        guard_temps,
        guards,
        body_temps,
        tuple(outputs),
        counts,
        frozenset(used),
        returned,
        macros,
    )


def _cse(
    exprs: list[sp.Expr], defined: list[sp.Symbol], bind: Binder | None
) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[sp.Expr]]:
    """CSE of the named definitions followed by the other expressions: the definitions join
    the temporaries in dependency order; `bind`, when given, then substitutes the constants
    bound late."""
    with memoised_node_count():
        temps, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("_cse"), order="canonical")
    if defined:
        named = list(zip(defined, reduced[: len(defined)], strict=True))
        temps = _in_dependency_order(temps + named)
        reduced = reduced[len(defined) :]
    if bind is None:
        return temps, reduced
    return [(sym, bind(e)) for sym, e in temps], [bind(e) for e in reduced]


def _inline_negations(
    temps: list[tuple[sp.Symbol, sp.Expr]], exprs: list[sp.Expr]
) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[sp.Expr]]:
    """Drop temporaries of the form t = -u and write -u where t was used: the sign is then
    usually absorbed by a subtraction instead of costing a negation of its own."""
    negated: dict[sp.Symbol, sp.Expr] = {}
    kept = []
    for sym, expr in temps:
        expr = expr.xreplace(negated)
        if expr.is_Mul and len(expr.args) == 2 and expr.args[0] == -1 and expr.args[1].is_Symbol:
            negated[sym] = expr
        else:
            kept.append((sym, expr))
    return kept, [e.xreplace(negated) for e in exprs]


def _factored(
    temps: list[tuple[sp.Symbol, sp.Expr]], exprs: list[sp.Expr]
) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[sp.Expr]]:
    """Two rewrites that CSE misses (the caller keeps the variant only if it is cheaper):
    a sum containing the terms of an earlier temporary's sum, up to a common factor, uses
    that temporary (sympy flattens c (a + b) + d into c a + c b + d, hiding t = a + b), and
    a symbol multiplying several terms of a sum is factored out of them (x a + x b =
    x (a + b), greedily, the most frequent first)."""
    index = _SumIndex()
    collect = _Collector()
    result: list[tuple[sp.Symbol, sp.Expr]] = []
    for sym, expr in temps:
        expr = collect(index.reuse(expr))
        result.append((sym, expr))
        index.add(expr, sym)
    return result, [collect(index.reuse(e)) for e in exprs]


def _terms(expr: sp.Expr) -> dict[sp.Expr, sp.Expr]:
    """A sum as {term without its numeric coefficient: coefficient}."""
    terms: dict[sp.Expr, sp.Expr] = {}
    for term in expr.args:
        coeff, base = term.as_coeff_Mul()
        terms[base] = terms.get(base, 0) + coeff
    return terms


class _SumIndex:
    """Earlier sums, found from any one of their terms."""

    def __init__(self) -> None:
        self.by_term: dict[sp.Expr, list[tuple[dict[sp.Expr, sp.Expr], sp.Symbol]]] = {}
        self.cache: dict[sp.Expr, sp.Expr] = {}

    def add(self, expr: sp.Expr, sym: sp.Symbol) -> None:
        if expr.is_Add and len(expr.args) >= 2:
            terms = _terms(expr)
            first = min(terms, key=sp.default_sort_key)
            self.by_term.setdefault(first, []).append((terms, sym))

    def reuse(self, expr: sp.Expr) -> sp.Expr:
        if expr.is_Atom:
            return expr
        cached = self.cache.get(expr)
        if cached is not None:
            return cached
        args = [self.reuse(a) for a in expr.args]
        result = expr.func(*args) if args != list(expr.args) else expr
        if result.is_Add:
            result = self._replace(result)
        self.cache[expr] = result
        return result

    def _replace(self, expr: sp.Expr) -> sp.Expr:
        terms = _terms(expr)
        changed = True
        while changed:
            changed = False
            for base in sorted(terms, key=sp.default_sort_key):
                for key, sym in self.by_term.get(base, ()):
                    if len(key) >= len(terms) or base not in terms:
                        continue
                    ratio = terms[base] / key[base]
                    if all(terms.get(b) == ratio * c for b, c in key.items()):
                        for b in key:
                            del terms[b]
                        terms[sym] = terms.get(sym, 0) + ratio
                        changed = True
                        break
                if changed:
                    break
        return sp.Add(*[c * b for b, c in terms.items()])


class _Collector:
    """Sums with a symbol (or, with `trig`, a sine or cosine) that multiplies several terms
    factored greedily, the most frequent first: x a + x b + c = x (a + b) + c. Memoised per
    subexpression, as the expressions before CSE are DAGs."""

    def __init__(self, trig: bool = False) -> None:
        self.trig = trig
        self.memo: dict[sp.Expr, sp.Expr] = {}

    def __call__(self, expr: sp.Expr) -> sp.Expr:
        if expr.is_Atom:
            return expr
        done = self.memo.get(expr)
        if done is None:
            done = self.memo[expr] = self._collected(expr)
        return done

    def _collected(self, expr: sp.Expr) -> sp.Expr:
        args = [self(a) for a in expr.args]
        expr = expr.func(*args) if args != list(expr.args) else expr
        if not expr.is_Add:
            return expr
        counts: dict[sp.Symbol, int] = {}
        for term in expr.args:
            for factor in set(sp.Mul.make_args(term)):
                if factor.is_Symbol or (self.trig and isinstance(factor, (sp.sin, sp.cos))):
                    counts[factor] = counts.get(factor, 0) + 1
        best = max(sorted(counts, key=sp.default_sort_key), key=lambda f: counts[f], default=None)
        if best is None or counts[best] < 2:
            return expr
        inner = [t / best for t in expr.args if best in sp.Mul.make_args(t)]
        rest = [t for t in expr.args if best not in sp.Mul.make_args(t)]
        return sp.Add(sp.Mul(best, self(sp.Add(*inner)), evaluate=False), self(sp.Add(*rest)))


class _FreeSymbols:
    """expr.free_symbols, remembered per expression."""

    def __init__(self) -> None:
        self.known: dict[sp.Expr, set[sp.Basic]] = {}

    def __call__(self, expr: sp.Expr) -> set[sp.Basic]:
        found = self.known.get(expr)
        if found is None:
            found = self.known[expr] = expr.free_symbols
        return found


def _closure(
    exprs: list[sp.Expr],
    temps: list[tuple[sp.Symbol, sp.Expr]],
    free_of: Callable[[sp.Expr], set[sp.Basic]] = lambda e: e.free_symbols,
) -> set[sp.Symbol]:
    """Temporaries that `exprs` depend on, directly or through other temporaries (`free_of`:
    an expression's free symbols, e.g. a _FreeSymbols that remembers them)."""
    uses = {t: free_of(e) for t, e in temps}
    needed: set[sp.Symbol] = set()
    stack = [s for e in exprs for s in free_of(e) if s in uses]
    while stack:
        sym = stack.pop()
        if sym not in needed:
            needed.add(sym)
            stack.extend(s for s in uses[sym] if s in uses)
    return needed


def _merge_single_use_sums(
    temps: list[tuple[sp.Symbol, sp.Expr]], exprs: list[sp.Expr]
) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[sp.Expr]]:
    """Write a sum or product that is used once, as a term of another sum, into that sum
    (a product also when the term scales it by a number): the ops are the same, and terms of
    one symbol then merge (3.15 qdd0 + ... + 1.14 qdd0 of the PUMA's first torque, the link's
    inertia and the motor's)."""
    defined = {sym for sym, _ in temps}
    uses: dict[sp.Basic, int] = {}
    as_term: set[sp.Basic] = set()
    as_scaled_term: set[sp.Basic] = set()
    for expr in [e for _, e in temps] + exprs:
        stack = [expr]  # (every occurrence in the tree, as printed; faster than preorder_traversal)
        while stack:
            node = stack.pop()
            if node in defined:
                uses[node] = uses.get(node, 0) + 1
            else:
                stack.extend(node.args)
        if expr.is_Add:
            for a in expr.args:
                coeff, rest = a.as_coeff_Mul()
                if rest in defined:
                    (as_term if coeff == 1 else as_scaled_term).add(rest)
    sums = dict(temps)
    inline = {s for s in as_term if uses.get(s) == 1 and (sums[s].is_Add or sums[s].is_Mul)}
    inline |= {s for s in as_scaled_term if uses.get(s) == 1 and sums[s].is_Mul}
    if not inline:
        return temps, exprs
    written: dict[sp.Symbol, sp.Expr] = {}
    kept = []
    for sym, expr in temps:
        expr = expr.xreplace(written)
        if sym in inline:
            written[sym] = expr
        else:
            kept.append((sym, expr))
    return kept, [e.xreplace(written) for e in exprs]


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


def cheapest(build: Callable[[str], FunctionSpec], variants: Sequence[str]) -> OptimizedFunction:
    """Optimise every exact variant and keep the one with the fewest operations (the first
    on ties, so the choice is deterministic)."""
    candidates = [optimize(dataclasses.replace(build(v), form=v, prefactor=True)) for v in variants]
    return min(candidates, key=lambda f: f.ops["total"])
