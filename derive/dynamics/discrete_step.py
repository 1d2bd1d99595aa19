"""The discrete model an MPC or iLQR linearises every cycle: one step x+ = F(x, u, dt) of the
forward dynamics, x = (q, qd) and u = tau held over the step, and its exact Jacobians
Fx = dx+/dx and Fu = dx+/du. Semi-implicit (symplectic) Euler by default, the classical
RK4 when the robot asks for it (`dhgen generate --integrator rk4`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

from derive.dynamics import derivative_functions as df
from derive.model.robot import Robot
from derive.optimise.cse import OptimizedFunction, optimize
from derive.optimise.program_derivatives import Definitions, merged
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

USES = ("forward_dynamics", "mass_matrix", "inverse_dynamics")
NAMES = ("step", "step_derivatives")
INTEGRATORS = ("euler", "rk4")
_METHOD = {
    "euler": ("Semi-implicit (symplectic) Euler: qd+ = qd + dt qdd(q, qd, tau), q+ = q + dt qd+.",),
    "rk4": (
        "Classical RK4 on x' = (qd, qdd(q, qd, tau)) with tau held over the step: four",
        "evaluations of the forward dynamics, x+ = x + dt/6 (k1 + 2 k2 + 2 k3 + k4).",
    ),
}


@dataclass(frozen=True)
class _Stage:
    """One evaluation of the forward dynamics inside the step, as named steps: qdd and,
    for the derivatives, d qdd/d q, d qdd/d qd and A^-1 at that stage's (q, qd)."""

    qdd: list[sp.Expr]
    dq: sp.Matrix | None
    dqd: sp.Matrix | None
    Ainv: sp.Matrix | None
    definitions: Definitions
    guards: tuple[Guard, ...]


def _evaluate(
    spec: FunctionSpec, q: Arg, qd: Arg, at: tuple[Sequence[sp.Expr], Sequence[sp.Expr]], tag: str
) -> _Stage:
    """`spec` (forward_dynamics or its derivatives) at (q, qd) = `at`, renamed with `tag`
    (unchanged for the step's own state)."""
    outputs = [e for out in spec.outputs for e in out.exprs] + [g.expr for g in spec.guards]
    values = dict(zip((*q.symbols, *qd.symbols), (*at[0], *at[1]), strict=True))
    if all(values[s] == s for s in values):
        definitions, exprs = spec.definitions, outputs
    else:
        shared, new, exprs = df.specialised(spec.definitions, outputs, values, tag)
        definitions = shared + new
    n = q.shape[0]
    guards = tuple(
        Guard(expr, g.status, g.tolerance, g.meaning)
        for expr, g in zip(exprs[len(exprs) - len(spec.guards) :], spec.guards, strict=True)
    )
    if len(spec.outputs) == 1:
        return _Stage(list(exprs[:n]), None, None, None, definitions, guards)
    blocks = [sp.Matrix(n, n, list(exprs[n + k * n * n : n + (k + 1) * n * n])) for k in range(3)]
    return _Stage(list(exprs[:n]), blocks[0], blocks[1], blocks[2], definitions, guards)


def _euler(
    fd: FunctionSpec, q: Arg, qd: Arg, dt: sp.Symbol, name: Namer
) -> tuple[list[sp.Expr], list[sp.Expr], list[_Stage], sp.Matrix | None, sp.Matrix | None]:
    n = q.shape[0]
    stage = _evaluate(fd, q, qd, (q.symbols, qd.symbols), "")
    qd_next = [name(v + dt * a) for v, a in zip(qd.symbols, stage.qdd, strict=True)]
    q_next = [p + dt * v for p, v in zip(q.symbols, qd_next, strict=True)]
    if stage.dq is None or stage.dqd is None or stage.Ainv is None:
        return q_next, qd_next, [stage], None, None
    eye = sp.eye(n)
    # qd+ = qd + dt a: d qd+/dx = [dt a_q, I + dt a_qd]; q+ = q + dt qd+: d q+/dx = [I, 0]
    # plus dt times those rows
    lower = sp.Matrix.hstack(dt * stage.dq, eye + dt * stage.dqd).applyfunc(name)
    upper = sp.Matrix.hstack(eye, sp.zeros(n, n)) + dt * lower
    Fx = sp.Matrix.vstack(upper, lower)
    lower_u = (dt * stage.Ainv).applyfunc(name)
    Fu = sp.Matrix.vstack(dt * lower_u, lower_u)
    return q_next, qd_next, [stage], Fx, Fu


def _rk4(
    fd: FunctionSpec, q: Arg, qd: Arg, dt: sp.Symbol, name: Namer
) -> tuple[list[sp.Expr], list[sp.Expr], list[_Stage], sp.Matrix | None, sp.Matrix | None]:
    n = q.shape[0]
    derivatives = len(fd.outputs) > 1
    x = [*q.symbols, *qd.symbols]
    eye = sp.eye(2 * n)
    weights = (1, 2, 2, 1)
    shifts = (sp.Rational(1, 2) * dt, sp.Rational(1, 2) * dt, dt)
    stages: list[_Stage] = []
    slopes: list[list[sp.Expr]] = []
    state_x: sp.Matrix = eye  # d x_i/d x of the stage's state
    state_u: sp.Matrix = sp.zeros(2 * n, n)  # d x_i/d u
    slopes_x: list[sp.Matrix] = []
    slopes_u: list[sp.Matrix] = []
    at = x
    for i in range(4):
        stage = _evaluate(fd, q, qd, (at[:n], at[n:]), f"_k{i + 1}")
        stages.append(stage)
        k = [*at[n:], *stage.qdd]
        slopes.append(k)
        if derivatives:
            assert stage.dq is not None and stage.dqd is not None and stage.Ainv is not None
            # d k/d x = [[0, I], [a_q, a_qd]] d x_i/d x; d k/d u adds [[0], [A^-1]]
            rate = sp.Matrix.hstack(stage.dq, stage.dqd)
            kx = sp.Matrix.vstack(state_x[n:, :], (rate * state_x).applyfunc(name))
            ku = sp.Matrix.vstack(state_u[n:, :], (rate * state_u + stage.Ainv).applyfunc(name))
            slopes_x.append(kx)
            slopes_u.append(ku)
        if i < 3:
            at = [name(s + shifts[i] * d) for s, d in zip(x, k, strict=True)]
            if derivatives:
                state_x = (eye + shifts[i] * slopes_x[-1]).applyfunc(name)
                state_u = (shifts[i] * slopes_u[-1]).applyfunc(name)
    sixth = dt / 6
    x_next = [
        s + sixth * sum((w * k[j] for w, k in zip(weights, slopes, strict=True)), sp.S.Zero)
        for j, s in enumerate(x)
    ]
    if not derivatives:
        return x_next[:n], x_next[n:], stages, None, None
    Fx = eye + sixth * sum(
        (w * m for w, m in zip(weights[1:], slopes_x[1:], strict=True)), slopes_x[0]
    )
    Fu = sixth * sum((w * m for w, m in zip(weights[1:], slopes_u[1:], strict=True)), slopes_u[0])
    return x_next[:n], x_next[n:], stages, Fx, Fu


def _step_spec(
    name: str,
    fd: FunctionSpec,
    robot: Robot,
    integrator: str,
    constants: Sequence[tuple[sp.Symbol, sp.Expr]],
) -> FunctionSpec:
    n = robot.n
    q, qd = joint_input(robot), velocity_input(robot)
    tau = Arg("tau", (n,), matrix_symbols("tau", n), "joint torques or forces, held over the step")
    dt = Arg("dt", (1,), matrix_symbols("dt", 1), "the step (s)")
    namer = Namer(f"_st{integrator}")
    build = _euler if integrator == "euler" else _rk4
    q_next, qd_next, stages, Fx, Fu = build(fd, q, qd, dt.symbols[0], namer)
    outputs = [
        Output("q_next", (n,), tuple(q_next), "joint positions after the step"),
        Output("qd_next", (n,), tuple(qd_next), "joint velocities after the step"),
    ]
    if Fx is not None and Fu is not None:
        outputs += [
            Output(
                "Fx", (2 * n, 2 * n), df.flat(Fx), f"{2 * n}x{2 * n} row-major: d(q+, qd+)/d(q, qd)"
            ),
            Output("Fu", (2 * n, n), df.flat(Fu), f"{2 * n}x{n} row-major: d(q+, qd+)/d tau"),
        ]
    # the stages share the steps that read neither q nor qd
    shared = merged(name, *(stage.definitions for stage in stages))
    derivative = Fx is not None
    return FunctionSpec(
        name,
        (
            "one step of the forward dynamics and its Jacobians Fx, Fu"
            if derivative
            else "one step of the forward dynamics: (q, qd) after dt with tau held"
        ),
        (
            *_METHOD[integrator],
            *(
                (
                    "Fx and Fu are the exact derivatives of that step (the discrete model's",
                    "linearisation), by the chain rule through each stage's d qdd/d(q, qd, tau).",
                )
                if derivative
                else ()
            ),
            "Same status as forward_dynamics (the LDL^T pivots of A at q; E_OVERFLOW when a",
            "stage overflows); on failure every output is zero.",
        ),
        (q, qd, tau, dt),
        tuple(outputs),
        # A's pivots at the caller's q; a later RK4 stage's state can overflow (then its
        # pivots are NaN), which the outputs' finiteness check reports as E_OVERFLOW
        guards=stages[0].guards,
        definitions=shared + tuple(namer.definitions),
        constants=tuple(constants),
        form=f"{integrator}, {fd.form}",
        record=(("integrator", integrator),),
    )


def step_functions(
    robot: Robot, made: Sequence[OptimizedFunction], wanted: frozenset[str] | None
) -> list[OptimizedFunction]:
    """The functions of NAMES that are wanted, by the robot's integrator, on the chosen forms
    of forward_dynamics (step) and of mass_matrix and inverse_dynamics (step_derivatives)."""
    chosen = {f.spec.name: f.spec for f in made}
    if any(name not in chosen for name in USES):
        return []
    integrator = robot.integrator
    result = []
    if wanted is None or "step" in wanted:
        fd = chosen["forward_dynamics"]
        result.append(optimize(_step_spec("step", fd, robot, integrator, fd.constants)))
    if wanted is None or "step_derivatives" in wanted:
        mass, torques = chosen["mass_matrix"], chosen["inverse_dynamics"]
        fdd = df.forward_dynamics_derivatives_spec(robot, mass, torques)
        spec = _step_spec("step_derivatives", fdd, robot, integrator, fdd.constants)
        result.append(optimize(spec))
    return result


GROUP = Group(
    "discrete step",
    "dynamics",
    tuple(Declared(name, "step_checks") for name in NAMES),
    step_functions,
    uses=USES,
)
