"""The derivatives an MPC, iLQR or operational-space controller needs: A^-1, the partial
derivatives of the inverse dynamics in q and qd, and those of the forward dynamics
(d qdd/d q = -A^-1 d tau/d q at qdd = FD(q, qd, tau); Carpentier and Mansard, RSS 2018,
section III). Each is built on the forms mass_matrix and inverse_dynamics chose, by
reverse-mode differentiation of their named steps (program_derivatives.py)."""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence

import sympy as sp

from derive.dynamics import newton_euler as dyn
from derive.model.robot import Robot
from derive.optimise.cse import OptimizedFunction, optimize
from derive.optimise.dag import Substitution
from derive.optimise.program_derivatives import (
    Definitions,
    in_dependency_order,
    merged,
    program_jacobian,
)
from derive.optimise.substitution import Namer
from derive.spec import (
    Arg,
    Declared,
    FunctionSpec,
    Group,
    Guard,
    Output,
    joint_input,
    matrix_symbols,
    velocity_input,
)

# the functions whose chosen forms these build on
USES = ("mass_matrix", "inverse_dynamics")
NAMES = ("mass_matrix_inverse", "inverse_dynamics_derivatives", "forward_dynamics_derivatives")


def _pivot_guards(pivots: Sequence[sp.Expr]) -> tuple[Guard, ...]:
    """forward_dynamics' status contract: a pivot of LDL^T below PD_TOL fails the call."""
    return tuple(
        Guard(
            d,
            "E_NOT_POSITIVE_DEFINITE",
            "PD_TOL",
            "a pivot of the LDL^T factorisation of A is below tolerance",
        )
        for d in pivots
    )


def constants_of(specs: Sequence[FunctionSpec]) -> tuple[tuple[sp.Symbol, sp.Expr], ...]:
    """The placeholders of specs derived on one model: the same symbol, the same value."""
    return merged("+".join(s.name for s in specs), *(s.constants for s in specs))


def specialised(
    definitions: Definitions, outputs: Sequence[sp.Expr], values: dict[sp.Symbol, sp.Expr], tag: str
) -> tuple[Definitions, Definitions, list[sp.Expr]]:
    """The program at `values` for some of its inputs: the definitions that do not read them
    (returned first) are shared unchanged, the others renamed with `tag` (returned second) or
    folded when they become atoms."""
    mapping: dict[sp.Symbol, sp.Expr] = dict(values)
    new: list[tuple[sp.Symbol, sp.Expr]] = []
    shared: list[tuple[sp.Symbol, sp.Expr]] = []
    for symbol, expr in in_dependency_order(definitions):
        changed = expr.xreplace(mapping)
        if changed == expr:
            shared.append((symbol, expr))
            continue
        if changed.is_Atom:
            mapping[symbol] = changed
        else:
            renamed = sp.Symbol(f"{symbol.name}{tag}")
            new.append((renamed, changed))
            mapping[symbol] = renamed
    replace = Substitution(mapping)
    return tuple(shared), tuple(new), [replace(e) for e in outputs]


def _inverse(A: sp.Matrix) -> dyn.Solve:
    return dyn.ldlt_inverse(A, "_minv")


def _mass_matrix_inverse(mass: FunctionSpec, q: Arg) -> FunctionSpec:
    n = q.shape[0]
    A = sp.Matrix(n, n, list(mass.outputs[0].exprs))
    solve = _inverse(A)
    return FunctionSpec(
        "mass_matrix_inverse",
        "inverse of the joint-space inertia matrix, A(q)^-1",
        (
            "By an unrolled LDL^T of A (no square roots): A^-1 = L^-T D^-1 L^-1, both",
            "triangles written. The forward dynamics' sensitivity to tau (d qdd/d tau).",
        ),
        (q,),
        (Output("Ainv", (n, n), solve.x, f"{n}x{n} row-major, symmetric"),),
        guards=_pivot_guards(solve.pivots),
        definitions=mass.definitions + solve.definitions,
        constants=mass.constants,
        form=f"LDL^T of A ({mass.form})",
    )


def _torque_jacobians(
    torques: FunctionSpec, q: Arg, qd: Arg
) -> tuple[list[list[sp.Expr]], list[list[sp.Expr]], Definitions]:
    """d tau/d q and d tau/d qd of inverse_dynamics' chosen form (friction's sign(qd) has
    derivative 0 wherever it is defined), and the named steps they add."""
    name = Namer("_dtau")
    tau = list(torques.outputs[0].exprs)
    jacobian = program_jacobian(tau, torques.definitions, [*q.symbols, *qd.symbols], name)
    n = q.shape[0]
    return (
        [row[:n] for row in jacobian],
        [row[n:] for row in jacobian],
        tuple(name.definitions),
    )


def _inverse_dynamics_derivatives(torques: FunctionSpec, q: Arg, qd: Arg, qdd: Arg) -> FunctionSpec:
    n = q.shape[0]
    dq, dqd, steps = _torque_jacobians(torques, q, qd)
    return FunctionSpec(
        "inverse_dynamics_derivatives",
        "partial derivatives of the inverse dynamics: d tau/d q and d tau/d qd",
        (
            "Of tau = inverse_dynamics(q, qd, qdd); d tau/d qdd is A (mass_matrix). Coulomb",
            "friction's sign(qd) counts as constant (its derivative is 0 wherever defined).",
        ),
        (q, qd, qdd),
        (
            Output("dtau_dq", (n, n), flat(dq), f"{n}x{n} row-major, [i*n+j] = d tau_i/d q_j"),
            Output("dtau_dqd", (n, n), flat(dqd), f"{n}x{n} row-major, [i*n+j] = d tau_i/d qd_j"),
        ),
        definitions=torques.definitions + steps,
        constants=torques.constants,
        form=f"reverse-mode differentiation of {torques.form}",
    )


def _forward_dynamics_derivatives(
    mass: FunctionSpec, torques: FunctionSpec, q: Arg, qd: Arg, qdd: Arg, tau: Arg
) -> FunctionSpec:
    """qdd = A^-1 (tau - h) with h = inverse_dynamics(q, qd, 0), then
    d qdd/d x = -A^-1 d tau/d x at that qdd (x = q, qd), with A^-1 by LDL^T."""
    n = q.shape[0]
    A = sp.Matrix(n, n, list(mass.outputs[0].exprs))
    solve = _inverse(A)
    Ainv = sp.Matrix(n, n, list(solve.x))
    zero = {symbol: sp.Integer(0) for symbol in qdd.symbols}
    _, h_steps, h = specialised(torques.definitions, torques.outputs[0].exprs, zero, "_h")
    differences = Namer("_fdr")
    residual = [differences(t - b) for t, b in zip(tau.symbols, h, strict=True)]
    # qdd's own symbols get the solved accelerations: the torques' steps read them there
    accelerations = tuple(
        (qdd.symbols[i], sum((Ainv[i, j] * residual[j] for j in range(n)), sp.Integer(0)))
        for i in range(n)
    )
    dq, dqd, steps = _torque_jacobians(torques, q, qd)
    name = Namer("_fdd")
    sensitivities = []
    for jacobian in (dq, dqd):
        J = sp.Matrix(jacobian).applyfunc(name)
        sensitivities.append(flat(-(Ainv * J)))
    return FunctionSpec(
        "forward_dynamics_derivatives",
        "forward dynamics and its partial derivatives in q and qd, with A^-1 (d qdd/d tau)",
        (
            "qdd = forward_dynamics(q, qd, tau); d qdd/d q = -A^-1 d tau/d q and d qdd/d qd =",
            "-A^-1 d tau/d qd, the torque derivatives taken at that qdd (Carpentier and",
            "Mansard 2018). Same status as forward_dynamics; on failure every output is zero.",
        ),
        (q, qd, tau),
        (
            Output("qdd", (n,), tuple(s for s, _ in accelerations), "joint accelerations"),
            Output("dqdd_dq", (n, n), sensitivities[0], f"{n}x{n} row-major, d qdd_i/d q_j"),
            Output("dqdd_dqd", (n, n), sensitivities[1], f"{n}x{n} row-major, d qdd_i/d qd_j"),
            Output("Ainv", (n, n), solve.x, f"{n}x{n} row-major: A^-1 = d qdd/d tau"),
        ),
        guards=_pivot_guards(solve.pivots),
        definitions=(
            mass.definitions
            + solve.definitions
            + h_steps
            + tuple(differences.definitions)
            + accelerations
            + torques.definitions
            + steps
            + tuple(name.definitions)
        ),
        constants=constants_of([mass, torques]),
        form=f"-A^-1 d tau/d x, A by {mass.form}, tau by {torques.form}",
    )


def flat(matrix: list[list[sp.Expr]] | sp.Matrix) -> tuple[sp.Expr, ...]:
    rows = matrix.tolist() if isinstance(matrix, sp.Matrix) else matrix
    return tuple(e for row in rows for e in row)


def forward_dynamics_derivatives_spec(
    robot: Robot, mass: FunctionSpec, torques: FunctionSpec
) -> FunctionSpec:
    """forward_dynamics_derivatives on the given forms of mass_matrix and inverse_dynamics."""
    q, qd, qdd, tau = _inputs(robot)
    return _forward_dynamics_derivatives(mass, torques, q, qd, qdd, tau)


def _inputs(robot: Robot) -> tuple[Arg, Arg, Arg, Arg]:
    """q, qd, qdd and tau."""
    n = robot.n
    qdd = Arg("qdd", (n,), matrix_symbols("qdd", n), "joint accelerations (rad/s^2 or m/s^2)")
    tau = Arg("tau", (n,), matrix_symbols("tau", n), "joint torques or forces (N m or N)")
    return joint_input(robot), velocity_input(robot), qdd, tau


def derivative_functions(
    robot: Robot, made: Sequence[OptimizedFunction], wanted: frozenset[str] | None
) -> list[OptimizedFunction]:
    """The functions of NAMES that are wanted, on the chosen forms of USES among `made`."""
    chosen = {f.spec.name: f.spec for f in made}
    if any(name not in chosen for name in USES):
        return []
    q, qd, qdd, tau = _inputs(robot)
    mass, torques = chosen["mass_matrix"], chosen["inverse_dynamics"]
    builders: dict[str, Callable[[], FunctionSpec]] = {
        "mass_matrix_inverse": lambda: _mass_matrix_inverse(mass, q),
        "inverse_dynamics_derivatives": lambda: _inverse_dynamics_derivatives(torques, q, qd, qdd),
        "forward_dynamics_derivatives": lambda: _forward_dynamics_derivatives(
            mass, torques, q, qd, qdd, tau
        ),
    }
    return [
        optimize(build()) for name, build in builders.items() if wanted is None or name in wanted
    ]


def _build_one(
    name: str, robot: Robot, made: Sequence[OptimizedFunction], wanted: frozenset[str] | None
) -> list[OptimizedFunction]:
    """One group's build (a module-level function: jobs with `uses` go to worker processes)."""
    return derivative_functions(robot, made, frozenset({name}) if wanted is None else wanted)


# one job per function: they are long and independent, and two processes share them better
GROUPS = tuple(
    Group(
        f"dynamics derivatives ({name})",
        "dynamics",
        (Declared(name, "derivative_checks"),),
        functools.partial(_build_one, name),
        uses=USES,
    )
    for name in NAMES
)
