"""Unit tests of derive's building blocks that the harness exercises only indirectly."""

from __future__ import annotations

import dataclasses

import numpy as np
import sympy as sp

from derive.dynamics import newton_euler as dyn
from derive.dynamics.derivative_functions import specialised
from derive.optimise.cse import Assignment, Binder, _without_dead_temps, optimize
from derive.optimise.dag import Derivative, Substitution
from derive.optimise.ir import Prod, Ref
from derive.optimise.program_derivatives import (
    directional_derivative,
    in_dependency_order,
    program_jacobian,
)
from derive.optimise.substitution import Namer
from derive.spec import Arg, FunctionSpec, Output


def test_dag_derivative_matches_sympy() -> None:
    x, y, q = sp.symbols("x y q")
    shared = sp.sin(q) * x + y**2
    expr = shared * (shared + x) * sp.cos(q * x) - 3 * x**3 * sp.sign(y) + x / (1 + y**2)
    for var in (x, y, q):
        assert (
            sp.simplify(
                Derivative(var)(expr) - sp.diff(expr, var).subs(sp.Derivative(sp.sign(y), y), 0)
            )
            == 0
        )


def test_program_jacobian_is_the_derivative_of_the_written_back_program() -> None:
    """Reverse-mode differentiation through named steps equals sympy's diff of the outputs
    with every step written back (a chain of definitions that reads earlier ones)."""
    q0, q1, v = sp.symbols("q0 q1 v")
    s0, s1, s2 = sp.symbols("s0 s1 s2")
    definitions = ((s0, sp.sin(q0) * v), (s1, s0 * sp.cos(q1) + q1**2), (s2, s1 * s0 - v))
    outputs = [s2 + q0, s1 * sp.sign(v)]
    name = Namer("_d")
    J = program_jacobian(outputs, definitions, [q0, q1, v], name)
    written = [o.subs(s2, definitions[2][1]).subs(s1, definitions[1][1]) for o in outputs]
    written = [w.subs(s0, definitions[0][1]) for w in written]
    back = {sym: expr for sym, expr in reversed(name.definitions)}
    for i, out in enumerate(written):
        for j, var in enumerate((q0, q1, v)):
            got = J[i][j]
            for _ in range(len(back) + 3):  # write back the derivative steps and the program
                got = got.subs(back).subs(s2, definitions[2][1]).subs(s1, definitions[1][1])
                got = got.subs(s0, definitions[0][1])
            want = sp.diff(out, var).subs(sp.Derivative(sp.sign(v), v), 0)
            assert sp.simplify(got - want) == 0, (i, var)


def test_directional_derivative_is_the_jacobian_times_the_direction() -> None:
    """One pass with dq/dt = qd gives J qd of the program_jacobian columns (chain rule)."""
    q0, q1, v0, v1 = sp.symbols("q0 q1 v0 v1")
    s0, s1 = sp.symbols("s0 s1")
    definitions = ((s0, sp.sin(q0) * sp.cos(q1)), (s1, s0**2 + q1 * s0))
    outputs = [s1 - q0, s0 * q1]
    columns, rates = Namer("_c"), Namer("_r")
    J = program_jacobian(outputs, definitions, [q0, q1], columns)
    rate = directional_derivative(outputs, definitions, {q0: v0, q1: v1}, rates)
    values = {q0: 0.3, q1: -1.1, v0: 0.7, v1: 2.0}
    for symbol, expr in (*definitions, *columns.definitions, *rates.definitions):
        values[symbol] = float(expr.xreplace(values))
    for i in range(2):
        want = float((J[i][0] * v0 + J[i][1] * v1).xreplace(values))
        assert abs(float(rate[i].xreplace(values)) - want) < 1e-12


def test_ldlt_inverse_named_steps_invert_a_numeric_matrix() -> None:
    rng = np.random.default_rng(4)
    M = rng.normal(size=(5, 5))
    A_num = M @ M.T + 5 * np.eye(5)
    solve = dyn.ldlt_inverse(sp.Matrix(A_num.tolist()), "_t")
    values: dict[sp.Symbol, float] = {}
    for symbol, expr in solve.definitions:
        values[symbol] = float(expr.xreplace(values))
    inverse = np.array([float(sp.sympify(x).xreplace(values)) for x in solve.x]).reshape(5, 5)
    assert np.abs(inverse @ A_num - np.eye(5)).max() < 1e-12
    assert all(values[d] > 0 for d in solve.pivots)


def test_dag_substitution_folds_zeros() -> None:
    x, y = sp.symbols("x y")
    assert Substitution({x: sp.Integer(0)})(x * y + sp.sin(x) + y) == y


def test_binder_folds_constant_subtrees_to_floats() -> None:
    k, x = sp.symbols("k x")
    bound = Binder({k: sp.Rational(1, 3)})(sp.sqrt(3) / 2 * x + sp.cos(k) * x**2)
    floats = [a for a in sp.preorder_traversal(bound) if a.is_Float]
    assert floats and not bound.has(sp.cos) and not bound.has(sp.sqrt(3))
    assert abs(float(bound.subs(x, 1)) - (np.sqrt(3) / 2 + np.cos(1 / 3))) < 1e-15


def test_constants_that_no_expression_reads_leave_the_program_as_without_them() -> None:
    from derive.optimise.cse import _mentions

    k, m, x, y = sp.symbols("k m x y")
    # a DAG whose tree has 2**40 nodes: the search visits each shared subtree once
    deep = x + y
    for _ in range(40):
        deep = deep * (deep + 1)
    assert _mentions([deep], {y: 1}) and not _mentions([deep], {k: 1})
    assert _mentions([deep + k], {k: 1}) and not _mentions([deep], {})
    q = Arg("q", (2,), (x, y), "joint positions")
    exprs = (sp.sin(x) * sp.cos(y) + sp.sin(x), sp.sin(x) * sp.cos(y) * 3)
    spec = FunctionSpec("f", "f", (), (q,), (Output("out", (2,), exprs, "out"),))
    unused = dataclasses.replace(spec, constants=((k, sp.Rational(1, 3)), (m, sp.Integer(2))))
    plain, bound = optimize(spec), optimize(unused)
    assert (bound.temps, bound.outputs, bound.ops) == (plain.temps, plain.outputs, plain.ops)
    # a constant that is read changes the program: 3 m sin(x) folds to 6.0 sin(x)
    used = dataclasses.replace(
        unused, outputs=(Output("out", (2,), (exprs[0], m * exprs[1]), "o"),)
    )
    assert optimize(used).outputs != plain.outputs


def test_ldlt_solve_named_steps_solve_a_numeric_system() -> None:
    rng = np.random.default_rng(0)
    M = rng.normal(size=(4, 4))
    A = M @ M.T + 4 * np.eye(4)
    b = rng.normal(size=4)
    solve = dyn.ldlt_solve(sp.Matrix(A.tolist()), [sp.Float(v) for v in b])
    values: dict[sp.Symbol, float] = {}
    for symbol, expr in solve.definitions:
        values[symbol] = float(expr.xreplace(values))
    x = np.array([values[s] for s in solve.x])
    np.testing.assert_allclose(A @ x, b, atol=1e-12)
    assert all(values[d] > 0 for d in solve.pivots)


def test_recorded_stack_figures_are_reused_only_for_the_same_c() -> None:
    """A regeneration keeps the manifest's stack figures only when the compiler and every C
    file compiled are the same as when they were measured."""
    from derive.targets.c import stack_usage as stack_usage
    from tests.conftest import require

    require("gcc")
    files = {"c/arm.c": "void arm_f(double *x) { x[0] = 1.0; }\n", "c/arm.h": ""}
    stack = stack_usage.measure(files, "ARM")
    assert stack is not None and "arm_f" in stack.bytes
    entry = {
        "stack_measured_with": stack.measured_with,
        "stack_source_sha256": stack.source_sha256,
        "functions": {"f": {"stack_bytes": stack.bytes["arm_f"]}},
        "controller_steps": {},
    }
    kept = stack_usage.recorded(entry, files, "arm")
    assert kept is not None and kept.bytes == {"arm_f": stack.bytes["arm_f"]}
    edited = {**files, "c/arm.c": "void arm_f(double *x) { x[0] = 2.0; }\n"}
    assert stack_usage.recorded(entry, edited, "arm") is None
    assert stack_usage.recorded({**entry, "stack_measured_with": "cc 1"}, files, "arm") is None
    assert stack_usage.recorded({**entry, "functions": {"f": {}}}, files, "arm") is None


def test_gyroscopic_moment_is_the_cross_product() -> None:
    """w x (J w) on the products w_i w_j equals the cross product, for a full symmetric J
    and for zero entries in J and w (the terms that vanish must be dropped, not mangled)."""
    j = sp.symbols("j0:6")
    J = sp.Matrix([[j[0], j[1], j[2]], [j[1], j[3], j[4]], [j[2], j[4], j[5]]])
    w = sp.Matrix(sp.symbols("w0:3"))
    for J_case, w_case in ((J, w), (J.subs(j[4], 0), w.subs(w[0], 0)), (sp.diag(*j[:3]), w)):
        difference = dyn.gyroscopic(J_case, w_case) - w_case.cross(J_case * w_case)
        assert difference.applyfunc(sp.expand) == sp.zeros(3, 1)


def test_grouped_puma_frames_keep_the_torques_without_the_last_angle() -> None:
    """Regrouped parameters and the last link's frame at q6 = 0 (its only inertia is axial)
    give the Newton-Euler torques of the robot file's parameters, and q6 is gone."""
    from derive.model.robot import load_robot

    robot = load_robot("robots/puma560.yaml")
    q, qd, qdd = (sp.symbols(f"{name}0:6") for name in ("q", "qd", "qdd"))
    full = dyn.joint_frames(robot, q, dyn.nominal_parameters(robot))
    grouped = dyn.grouped_frames(full, [-link.theta for link in robot.links])
    assert q[5] not in grouped[-1].R.free_symbols and q[5] in full[-1].R.free_symbols
    gravity = sp.Matrix(robot.gravity)
    rng = np.random.default_rng(7)
    for _ in range(3):
        state = dict(zip((*q, *qd, *qdd), rng.uniform(-2, 2, 18).tolist(), strict=True))
        exact, regrouped = (
            [float(t.xreplace(state)) for t in dyn.newton_euler(frames, qd, qdd, gravity)]
            for frames in (full, grouped)
        )
        np.testing.assert_allclose(regrouped, exact, rtol=0, atol=1e-12)


def test_sums_used_once_merge_into_their_user() -> None:
    from derive.optimise.cse import _merge_single_use_sums

    t, u, x, y = sp.symbols("t u x y")
    temps = [(t, 3 * x + y), (u, x * y)]
    kept, exprs = _merge_single_use_sums(temps, [t + 2 * x, u * x + u])
    assert kept == [(u, x * y)] and exprs == [5 * x + y, u * x + u]
    # a product used once, as a term scaled by a number: the inertia terms of one q̈ merge
    kept, exprs = _merge_single_use_sums([(t, 3 * x)], [2 * t + y + x / 2])
    assert kept == [] and exprs == [sp.Rational(13, 2) * x + y]


def _evaluate(program: dict[str, object], node: object, inputs: dict[str, float]) -> float:
    """An IR node's value, temporaries from `program` (name -> node), inputs by name."""
    from derive.optimise import ir as ir

    match node:
        case ir.Num(value):
            return value
        case ir.Ref(name, None):
            return _evaluate(program, program[name], inputs)
        case ir.Ref(name, index):
            return inputs[f"{name}{index}"]
        case ir.Neg(arg):
            return -_evaluate(program, arg, inputs)
        case ir.Sum(terms):
            return sum(s * _evaluate(program, t, inputs) for s, t in terms)
        case ir.Prod(factors):
            return float(np.prod([_evaluate(program, f, inputs) for f in factors]))
    raise TypeError(node)


def test_signs_chosen_to_save_negations_keep_every_value() -> None:
    """t = -(a a) and u = t - b = -(a a + b) cost two negations; holding a a and a a + b
    instead, the sums that use them absorb the signs (the PUMA's U diagonal)."""
    from derive.optimise import ir as ir
    from derive.optimise.signs import chosen_signs

    a, b, c = (ir.Ref(v, 0) for v in "abc")
    t, u = ir.Ref("t"), ir.Ref("u")
    program = {
        "t": ir.Neg(ir.Prod((a, a))),
        "u": ir.Sum(((1, t), (-1, b))),
        "v": ir.Sum(((1, c), (1, ir.Prod((ir.Num(2.0), u))))),
        "w": ir.Sum(((1, t), (-1, c))),
    }
    nodes = {name: node for name, node in program.items()}
    outputs = {"out0": ir.Ref("v"), "out1": ir.Prod((ir.Ref("w"), u))}
    chosen = chosen_signs({**nodes, **outputs}, {name: name for name in program})

    def ops(nodes: dict[str, object]) -> int:
        counts = dict.fromkeys(ir.OP_KINDS, 0)
        for node in nodes.values():
            ir.count_ops(node, counts)  # type: ignore[arg-type]
        return sum(counts.values())

    assert ops(chosen) < ops({**nodes, **outputs})
    assert not any(isinstance(chosen[n], ir.Neg) for n in ("t", "u", "out0", "out1"))
    inputs = {"a0": 1.7, "b0": -0.3, "c0": 2.9}
    for out in outputs:
        assert _evaluate(chosen, chosen[out], inputs) == _evaluate(program, outputs[out], inputs)


def test_pairs_shared_up_to_a_factor_are_computed_once() -> None:
    from derive.optimise.shared_pairs import shared_pairs

    a, b, c, d, e, s, t = sp.symbols("a b c d e s t")
    temps = [(s, 2 * a - 2 * b + c), (t, a - b + d)]
    out, exprs = shared_pairs(temps, [sp.Rational(1, 2) * b - sp.Rational(1, 2) * a + e, c + d])
    (pair, value), *rest = out
    assert value == a - b
    assert rest == [(s, 2 * pair + c), (t, pair + d)]
    assert exprs == [e - pair / 2, c + d]


def test_a_column_of_rounding_noise_is_not_a_base_column() -> None:
    """A regressor column that is zero but evaluates to ~1e-50 (a tree that does not cancel
    symbolically) is neither independent nor dependent (the oddball robot has one)."""
    from derive.dynamics import base_parameters as bp

    W = np.array([[1.0, 2e-50, 2.0], [0.0, -1e-50, 1.0], [3.0, 0.0, 0.5]])
    assert bp._independent(W)[0] == [0, 2]
    assert bp._acting(W).tolist() == [True, False, True]


def test_a_column_independent_by_less_than_double_sees_is_a_base_column() -> None:
    """sin q + 5e-12 sin 2q beside sin q and cos q: dependent to double's Gram-Schmidt
    (residual 5e-12 < 1e-9) but not at 50 digits. The exact check makes it a base column;
    it used to raise "column 2 is not the found combination"."""
    from derive.dynamics import base_parameters as bp

    q = sp.Symbol("q")
    tiny = sp.Rational(5, 10**12)
    Y = sp.Matrix([[sp.sin(q), sp.cos(q), sp.sin(q) + tiny * sp.sin(2 * q), 2 * sp.cos(q)]])
    found = bp.base_parameters(Y, [q], [])
    assert found.columns == (0, 1, 2)
    assert found.coefficients[1] == {1: 1, 3: 2}  # column 3 is exactly twice column 1


def test_base_parameter_solve_meets_fifty_digits_with_a_zero_pivot() -> None:
    """The K solve keeps 50 digits for several right-hand sides at once, and pivots past a
    zero on the diagonal (which plain elimination would divide by)."""
    import mpmath

    from derive.dynamics import base_parameters as bp

    rng = np.random.default_rng(7)
    with mpmath.workdps(bp.DIGITS):
        A = [[mpmath.mpf(float(v)) for v in row] for row in rng.uniform(-1, 1, (6, 6))]
        A[0][0] = mpmath.mpf(0)
        B = [[mpmath.mpf(float(v)) for v in row] for row in rng.uniform(-1, 1, (6, 3))]
        X = bp._solved([a + b for a, b in zip(A, B, strict=True)], 6)
        for i in range(6):
            for r in range(3):
                residual = sum(A[i][j] * X[j][r] for j in range(6)) - B[i][r]
                assert abs(residual) < mpmath.mpf("1e-45")


def test_in_dependency_order_puts_each_step_after_what_it_reads() -> None:
    """A step named before the one it reads moves after it; the rest keep their order."""
    x, a, b, c, d = sp.symbols("x a b c d")
    steps = ((a, x + 1), (b, c * 2), (d, a - x), (c, a**2))
    ordered = in_dependency_order(steps)
    assert [s for s, _ in ordered] == [a, c, b, d]
    assert in_dependency_order(ordered) == ordered


def test_specialised_renames_every_step_that_reads_a_changed_one() -> None:
    """A step that reads a changed step listed after it is renamed too (joined programs)."""
    x, y, a, b = sp.symbols("x y a b")
    shared, new, (out,) = specialised(((b, a * y), (a, x + 1)), [b + y], {x: sp.Integer(3)}, "_t")
    assert shared == ()
    values = {s: e for s, e in new}
    assert sp.simplify(Substitution(values)(Substitution(values)(out)) - (4 * y + y)) == 0


def test_a_temporary_no_one_reads_is_dropped_with_its_ops() -> None:
    """optimize's last pass removes a temporary that nothing live reads (C's -Werror would
    refuse it as an unused variable) and recounts the ops and the inputs read."""
    x = sp.symbols("x0:3")
    spec = FunctionSpec(
        "f", "f", (), (Arg("x", (3,), x, "x"),), (Output("y", (2,), (x[0] * x[1], x[0] ** 2), "y"),)
    )
    fn = optimize(spec)
    dead = (
        Assignment("dead0", Prod((Ref("x", 2), Ref("x", 0)))),
        Assignment("dead1", Prod((Ref("dead0"), Ref("x", 1)))),
    )
    padded = dataclasses.replace(
        fn,
        temps=fn.temps + dead,
        ops={**fn.ops, "mul": fn.ops["mul"] + 2, "total": fn.ops["total"] + 2},
    )
    cleaned = _without_dead_temps(padded)
    assert cleaned.temps == fn.temps
    assert cleaned.ops == fn.ops
    assert cleaned.used_inputs == fn.used_inputs == {"x"}
    assert _without_dead_temps(fn) is fn


def test_a_temporary_that_copies_another_is_replaced_by_it() -> None:
    """A named step left equal to an earlier temporary (a rotation by pi keeps a vector)
    prints as a copy `x1 = x0;`: its readers read the original instead."""
    from derive.optimise.cse import _without_repeated_temps

    x = sp.symbols("x0:2")
    product = Prod((Ref("x", 0), Ref("x", 1)))
    fn = optimize(
        FunctionSpec("f", "f", (), (Arg("x", (2,), x, "x"),), (Output("y", (1,), (x[0],), "y"),))
    )
    copied = dataclasses.replace(
        fn,
        temps=(Assignment("t0", product), Assignment("t1", Ref("t0"))),
        outputs=((fn.outputs[0][0], (Prod((Ref("t1"), Ref("t1"))),)),),
    )
    cleaned = _without_repeated_temps(copied)
    assert cleaned.temps == (Assignment("t0", product),)
    assert cleaned.outputs[0][1] == (Prod((Ref("t0"), Ref("t0"))),)
    assert cleaned.ops["total"] == 2


def test_trigonometric_zero_test_is_exact() -> None:
    """identically_zero: true zeros of trigonometric polynomials (constant angles, sums of
    angles, higher powers) are found without simplify, and near-zeros are not zeros."""
    from derive.kinematics.trig_zero import identically_zero

    q1, q2, d = sp.symbols("q1 q2 d", real=True)
    c = sp.Rational(3, 10)
    zeros = [
        sp.sin(q1) ** 2 + sp.cos(q1) ** 2 - 1,
        sp.sin(q1 + c) - sp.sin(q1) * sp.cos(c) - sp.cos(q1) * sp.sin(c),
        sp.sin(q1) ** 4 - sp.cos(q1) ** 4 + sp.cos(2 * q1),
        d * (sp.cos(q1 + q2) - sp.cos(q1) * sp.cos(q2) + sp.sin(q1) * sp.sin(q2)),
        sp.sin(2 * c) - 2 * sp.sin(c) * sp.cos(c),
        sp.sin(sp.Rational(3, 5)) - 2 * sp.sin(c) * sp.cos(c),  # needs the simplify fallback
        sp.tan(q1) - sp.sin(q1) / sp.cos(q1),  # not a polynomial: simplify decides
    ]
    for expr in zeros:
        assert identically_zero(expr), expr
    nonzeros = [
        sp.sin(q1) - sp.cos(q1),
        sp.sin(q1) ** 2 - sp.cos(q1) ** 2,
        d * sp.sin(q1 + q2) - d * sp.sin(q1) * sp.cos(q2),
        sp.sin(q1) ** 2 + sp.cos(q1) ** 2 - 1 + sp.Rational(1, 10**25),
        sp.sin(c) - sp.Float("0.29552020666133957510532074568502", 32),
        sp.sin(q1) / sp.cos(q1),
    ]
    for expr in nonzeros:
        assert not identically_zero(expr), expr


def test_armstrong_b_of_a_tree_skips_pairs_on_two_branches() -> None:
    """tests/data/robots/tree5.yaml: B from unit-velocity Newton-Euler passes (substituted)
    equals B from derivatives of h at random states, and its columns of joints on two
    branches (no body moves with both) are exactly zero without a pass of their own."""
    from derive.model.robot import load_robot

    robot = load_robot("tests/data/robots/tree5.yaml")
    n = robot.n
    q, qd = sp.symbols(f"q0:{n}"), sp.symbols(f"qd0:{n}")
    frames = dyn.joint_frames(robot, q, dyn.nominal_parameters(robot))
    name = Namer("_t")
    substituted = dyn.armstrong_b_substituted(frames, name)
    plain = dyn.armstrong_b(frames, qd)
    pairs = [(j, k) for j in range(n) for k in range(j + 1, n)]
    apart = [c for c, (j, k) in enumerate(pairs) if not dyn._ancestor(frames, j, k)]
    assert apart, "tree5 has joints on two branches"
    assert all(substituted[i, c] == 0 for i in range(n) for c in apart)
    rng = np.random.default_rng(3)
    for _ in range(2):
        state = dict(zip(q, rng.uniform(-2, 2, n).tolist(), strict=True))
        for symbol, value in name.definitions:
            state[symbol] = value.xreplace(state)
        values = np.array(substituted.xreplace(state).evalf(), dtype=float)
        expected = np.array(plain.xreplace(state).evalf(), dtype=float)
        np.testing.assert_allclose(values, expected, rtol=0, atol=1e-12)
