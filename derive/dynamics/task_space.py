"""The operational-space model of the tool (Khatib 1987): Lambda xdd + mu + p = F with
Lambda = (J A^-1 J^T)^-1, mu = Lambda (J A^-1 h - J-dot qd) and p = Lambda J A^-1 G, where
J is jacobian0, h the velocity terms and G gravity; tau = J^T F then gives the tool the
acceleration xdd. Built on the chosen forms of the functions of USES."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

from derive.dynamics import newton_euler as dyn
from derive.dynamics.derivative_functions import constants_of, flat, specialised
from derive.kinematics import jacobian_rates
from derive.model.robot import Robot
from derive.optimise.cse import OptimizedFunction, optimize
from derive.optimise.program_derivatives import Definitions, merged
from derive.optimise.substitution import Namer
from derive.spec import (
    Declared,
    FunctionSpec,
    Group,
    Guard,
    Output,
    joint_input,
    matrix_symbols,
    velocity_input,
)

USES = ("jacobian0", "mass_matrix", "inverse_dynamics", "gravity")
NAMES = ("task_space_inertia", "task_space_dynamics")
SKIP_NOTE = (
    "task_space_inertia, task_space_dynamics skipped: with {n} joints J A^-1 J^T (6x6) has "
    "rank {n} < 6 and no inverse"
)


def tool_joints(robot: Robot) -> int:
    """How many joints move the tool: all of a chain's, one branch's of a tree."""
    return len(robot.path(robot.n - 1))


def skipped(robot: Robot) -> list[str]:
    """The note for an arm of fewer than 6 joints moving the tool, which cannot take every
    force."""
    n = tool_joints(robot)
    return [SKIP_NOTE.format(n=n)] if n < 6 else []


def _guards(a_pivots: Sequence[sp.Expr], task_pivots: Sequence[sp.Expr]) -> tuple[Guard, ...]:
    """A^-1 needs A's pivots above PD_TOL, as forward_dynamics; Lambda needs each pivot of
    M = J A^-1 J^T above TASK_TOL times the trace of its row's block (_row_scale: the pivots
    vanish at a kinematic singularity, where the tool loses a direction)."""
    return tuple(
        Guard(
            d, "E_NOT_POSITIVE_DEFINITE", "PD_TOL", "a pivot of the LDL^T of A is below tolerance"
        )
        for d in a_pivots
    ) + tuple(
        Guard(
            d,
            "E_SINGULAR",
            "TASK_TOL",
            "a pivot of the LDL^T of J A^-1 J^T, over its block's trace, is below tolerance",
        )
        for d in task_pivots
    )


@dataclass(frozen=True)
class _TaskSpace:
    """Lambda and J A^-1 b for the extra columns b, as named steps and their guards."""

    Lambda: sp.Matrix
    projected: list[list[sp.Expr]]  # J A^-1 b, one 6-vector per extra column
    definitions: Definitions
    guards: tuple[Guard, ...]


def _task_space(J: sp.Matrix, A: sp.Matrix, extra: Sequence[Sequence[sp.Expr]]) -> _TaskSpace:
    """A^-1 [J^T, extra] by one LDL^T of A, J times each column, then the inverse of the
    symmetric J A^-1 J^T by a second LDL^T."""
    n = A.rows
    columns = [list(J.row(r)) for r in range(6)] + [list(b) for b in extra]
    a_steps, solutions, a_pivots = dyn.ldlt_solve_columns(A, columns, "_tsa")
    name = Namer("_tsj")
    # J A^-1 J^T is symmetric: its lower triangle only, and J A^-1 b for every extra b
    JX = {
        (r, c): name(sum((J[r, k] * solutions[c][k] for k in range(n)), sp.S.Zero))
        for c in range(len(columns))
        for r in range(6)
        if c >= 6 or c <= r
    }
    M = sp.Matrix(6, 6, lambda r, c: JX[max(r, c), min(r, c)])
    inverse = dyn.ldlt_inverse(M, "_tsl")
    return _TaskSpace(
        sp.Matrix(6, 6, list(inverse.x)),
        [[JX[r, c] for r in range(6)] for c in range(6, len(columns))],
        a_steps + tuple(name.definitions) + inverse.definitions,
        _guards(a_pivots, [d / _row_scale(M, j) for j, d in enumerate(inverse.pivots)]),
    )


def _row_scale(M: sp.Matrix, j: int) -> sp.Expr:
    """What pivot D_j of M is measured against: the trace of the block of row j, linear
    (rows 0-2, 1/kg) or angular (3-5, 1/(kg m^2)), so that the test holds alike for light and
    heavy arms, and a row that is zero with its pivot (the tool cannot move along that axis
    at all: 0/0 against M_jj alone) is singular too."""
    block = range(0, 3) if j < 3 else range(3, 6)
    return sp.Add(*(M[k, k] for k in block))


def _specs(
    chosen: dict[str, FunctionSpec], robot: Robot, wanted: frozenset[str] | None
) -> list[FunctionSpec]:
    n = robot.n
    q, qd = joint_input(robot), velocity_input(robot)
    jacobian, mass = chosen["jacobian0"], chosen["mass_matrix"]
    J = sp.Matrix(6, n, list(jacobian.outputs[0].exprs))
    A = sp.Matrix(n, n, list(mass.outputs[0].exprs))
    form = f"LDL^T of J A^-1 J^T, A by {mass.form}, J by {jacobian.form}"
    method = (
        "Lambda = (J A^-1 J^T)^-1 with J = jacobian0 (rows [v; w] at the tool, base frame), by",
        "LDL^T of A and of M = J A^-1 J^T (no allocation). Fails with E_SINGULAR and zero",
        "output when a pivot D_j of M is below TASK_TOL times the trace of its block of M,",
        "linear (rows 0-2) or angular (3-5): a kinematic singularity, where the tool loses a",
        "direction and Lambda grows without bound.",
    )
    specs = []
    if wanted is None or "task_space_inertia" in wanted:
        inertia = _task_space(J, A, [])
        specs.append(
            FunctionSpec(
                "task_space_inertia",
                "operational-space inertia of the tool, Lambda = (J A^-1 J^T)^-1",
                method,
                (q,),
                (Output("Lambda", (6, 6), flat(inertia.Lambda), _LAMBDA_DOC),),
                guards=inertia.guards,
                definitions=merged(
                    "task_space_inertia",
                    jacobian.definitions,
                    mass.definitions,
                    inertia.definitions,
                ),
                constants=constants_of([jacobian, mass]),
                form=form,
            )
        )
    if wanted is None or "task_space_dynamics" in wanted:
        torques, gravity = chosen["inverse_dynamics"], chosen["gravity"]
        # J-dot qd as d(J qd)/dt at fixed qd, the form jacobian_dot_qd chooses on robots/
        bias = jacobian_rates.rate_specs(jacobian, robot)["jacobian_dot_qd"][0]
        G = list(gravity.outputs[0].exprs)
        rest = {symbol: sp.S.Zero for symbol in matrix_symbols("qdd", n)}
        shared, h_steps, h_full = specialised(
            torques.definitions, torques.outputs[0].exprs, rest, "_ts"
        )
        velocity = Namer("_tsh")
        h = [velocity(t - g) for t, g in zip(h_full, G, strict=True)]  # velocity terms, friction
        model = _task_space(J, A, [h, G])
        a = list(bias.outputs[0].exprs)
        mu = model.Lambda * sp.Matrix([model.projected[0][r] - a[r] for r in range(6)])
        p = model.Lambda * sp.Matrix(model.projected[1])
        specs.append(
            FunctionSpec(
                "task_space_dynamics",
                "operational-space model of the tool: Lambda xdd + mu + p = F, tau = J^T F",
                (
                    *method,
                    "mu = Lambda (J A^-1 h - J-dot qd) with h = inverse_dynamics(q, qd, 0) - G",
                    "(velocity terms and friction), p = Lambda J A^-1 G; xdd = J qdd + J-dot qd.",
                ),
                (q, qd),
                (
                    Output("Lambda", (6, 6), flat(model.Lambda), _LAMBDA_DOC),
                    Output("mu", (6,), tuple(mu), "velocity force [f; m] (N, N m)"),
                    Output("p", (6,), tuple(p), "gravity force [f; m] (N, N m)"),
                ),
                guards=model.guards,
                definitions=merged(
                    "task_space_dynamics",
                    *(f.definitions for f in (jacobian, mass, gravity, bias)),
                    shared,
                    h_steps,
                    tuple(velocity.definitions),
                    model.definitions,
                ),
                constants=constants_of([jacobian, mass, torques, gravity, bias]),
                form=form,
            )
        )
    return specs


_LAMBDA_DOC = "6x6 row-major, symmetric (kg, kg m, kg m^2)"


def task_space_functions(
    robot: Robot, made: Sequence[OptimizedFunction], wanted: frozenset[str] | None
) -> list[OptimizedFunction]:
    """The functions of NAMES that are wanted, on the chosen forms of USES among `made`;
    none for an arm of fewer than 6 joints (skipped)."""
    chosen = {f.spec.name: f.spec for f in made}
    if tool_joints(robot) < 6 or any(name not in chosen for name in USES):
        return []
    return [optimize(spec) for spec in _specs(chosen, robot, wanted)]


GROUP = Group(
    "task space",
    "dynamics",
    tuple(Declared(name, "task_space_checks") for name in NAMES),
    task_space_functions,
    uses=USES,
)
