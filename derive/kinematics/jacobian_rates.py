"""The Jacobian's rate of change along a motion: J-dot(q, qd) = sum_k dJ/dq_k qd_k, and the
tool's bias acceleration J-dot qd (the term of xdd = J qdd + J-dot qd an operational-space or
task-space controller cancels). Both by one forward-mode pass over the chosen jacobian0's
program with dq_k/dt = qd_k (optimise/program_derivatives.py)."""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from derive.model.robot import Robot
from derive.optimise.cse import OptimizedFunction, optimize
from derive.optimise.program_derivatives import directional_derivative
from derive.optimise.substitution import Namer
from derive.spec import Declared, FunctionSpec, Group, Output, joint_input, velocity_input

NAMES = ("jacobian0_dot", "jacobian_dot_qd")


def _times(M: Sequence[sp.Expr], v: Sequence[sp.Expr]) -> list[sp.Expr]:
    """A 6 x n row-major matrix times a vector of n."""
    n = len(v)
    return [sum((M[r * n + c] * v[c] for c in range(n)), sp.Integer(0)) for r in range(6)]


def rate_specs(jacobian: FunctionSpec, robot: Robot) -> dict[str, list[FunctionSpec]]:
    """J-dot, and J-dot qd in two forms: the derivative of J qd at fixed qd, J-dot times qd."""
    n = robot.n
    q, qd = joint_input(robot), velocity_input(robot)
    J = list(jacobian.outputs[0].exprs)
    direction = dict(zip(q.symbols, qd.symbols, strict=True))
    name = Namer("_jd")
    Jd = directional_derivative(J, jacobian.definitions, direction, name)
    bias = directional_derivative(_times(J, qd.symbols), jacobian.definitions, direction, name)
    definitions = jacobian.definitions + tuple(name.definitions)
    product = _times(Jd, qd.symbols)
    rate = FunctionSpec(
        "jacobian0_dot",
        "time derivative of jacobian0 along qd: J-dot = sum_k dJ/dq_k qd_k",
        ("Rows [v; w] in the base frame, as jacobian0.",),
        (q, qd),
        (Output("Jd", (6, n), tuple(Jd), f"6x{n} row-major"),),
        form=f"forward-mode derivative of jacobian0 ({jacobian.form})",
        constants=jacobian.constants,
        definitions=definitions,
    )
    summary = "the tool's bias acceleration J-dot qd (xdd = J qdd + J-dot qd)"
    details = (
        "[a; alpha] in the base frame: the tool's linear and angular acceleration at qdd = 0.",
    )
    biases = [
        FunctionSpec(
            "jacobian_dot_qd",
            summary,
            details,
            (q, qd),
            (Output("a", (6,), tuple(exprs), "[a; alpha] (m/s^2, rad/s^2)"),),
            form=form,
            constants=jacobian.constants,
            definitions=definitions,
        )
        for form, exprs in (
            (f"derivative of jacobian0 ({jacobian.form}) times qd at fixed qd", bias),
            (f"J-dot of jacobian0 ({jacobian.form}) times qd", product),
        )
    ]
    return {"jacobian0_dot": [rate], "jacobian_dot_qd": biases}


def rate_functions(
    robot: Robot, made: Sequence[OptimizedFunction], wanted: frozenset[str] | None
) -> list[OptimizedFunction]:
    """The functions of NAMES that are wanted, on the chosen form of jacobian0 among `made`,
    each the cheapest of its forms."""
    chosen = {f.spec.name: f.spec for f in made}
    if "jacobian0" not in chosen:
        return []
    result = []
    for function, specs in rate_specs(chosen["jacobian0"], robot).items():
        if wanted is None or function in wanted:
            result.append(min((optimize(s) for s in specs), key=lambda f: f.ops["total"]))
    return result


GROUP = Group(
    "kinematic rates",
    "kinematics",
    tuple(Declared(name, "derivative_checks") for name in NAMES),
    rate_functions,
    uses=("jacobian0",),
)
