"""The generated dynamics functions of a robot, each as a function spec in its cheapest form:
baked-in parameters (numbers bound after CSE) and the parametric variant with a parameter
vector input, plus the regressor."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import Any

import sympy as sp
from sympy import Matrix

from derive.dynamics import base_parameters as bp
from derive.dynamics import elementary as el
from derive.dynamics import newton_euler as dyn
from derive.dynamics import pruning as pruning
from derive.dynamics import trig_expansion as trig
from derive.model.robot import PruningRequest, Robot
from derive.optimise.cse import OptimizedFunction, optimize
from derive.optimise.node_count import TREE_BUDGET, affordable, inlined_size
from derive.optimise.substitution import Namer
from derive.spec import (
    Arg,
    Declared,
    FunctionSpec,
    Group,
    Guard,
    Output,
    flat,
    joint_input,
    matrix_symbols,
    velocity_input,
)


class Placeholders:
    """Stand-in symbols for nonzero numeric parameters (zeros stay exact zeros)."""

    def __init__(self) -> None:
        self.values: dict[sp.Symbol, sp.Expr] = {}

    def __call__(self, value: sp.Expr) -> sp.Expr:
        if value == 0:
            return sp.Integer(0)
        symbol = sp.Symbol(f"_k{len(self.values)}")
        self.values[symbol] = value
        return symbol

    def items(self) -> tuple[tuple[sp.Symbol, sp.Expr], ...]:
        return tuple(self.values.items())


@dataclasses.dataclass(frozen=True)
class _Model:
    """Joint frames, gravity and the constants to bind, for one parameter source."""

    frames: list[dyn.JointFrame]
    gravity: Matrix
    constants: tuple[tuple[sp.Symbol, sp.Expr], ...]
    params: Arg | None
    # results shared by several functions (A, explicit A and G), derived once per model
    derived: dict[str, Any] = dataclasses.field(default_factory=dict, compare=False)

    def once(self, key: str, build: Callable[[], Any]) -> Any:
        """build(), computed on the first call for this key only."""
        if key not in self.derived:
            self.derived[key] = build()
        return self.derived[key]


def baked_model(robot: Robot, q: Arg, grouped: bool = False) -> _Model:
    """The robot file's numbers behind placeholders; with `grouped`, regrouped first into
    fewer nonzero parameters (newton_euler.grouped_frames: same joint torques)."""
    bind = Placeholders()
    frames = dyn.joint_frames(robot, q.symbols, dyn.nominal_parameters(robot))
    if grouped:
        zero_angles = [-link.theta for link in robot.links]
        frames = dyn.grouped_frames(frames, zero_angles)
    frames = [
        dataclasses.replace(
            frame,
            body=dyn.LinkParameters.from_vector([bind(v) for v in frame.body.as_vector()]),
        )
        for frame in frames
    ]
    gravity = Matrix([bind(g) for g in robot.gravity])
    return _Model(frames, gravity, bind.items(), None)


def _parametric_model(robot: Robot, q: Arg) -> _Model:
    symbols, params = dyn.symbolic_parameters(robot.n)
    bind = Placeholders()
    gravity = Matrix([bind(g) for g in robot.gravity])
    arg = Arg(
        "params",
        (len(symbols),),
        symbols,
        f"standard parameters, {dyn.PARAMETERS_PER_LINK} per link: "
        + " ".join(dyn.PARAMETER_NAMES),
    )
    return _Model(dyn.joint_frames(robot, q.symbols, params), gravity, bind.items(), arg)


def dynamic_functions(
    robot: Robot, wanted: frozenset[str] | None = None
) -> list[OptimizedFunction]:
    """mass_matrix, coriolis_b, centrifugal_c, coriolis_matrix, gravity, inverse_dynamics,
    forward_dynamics, kinetic_energy, potential_energy; their _param variants; regressor;
    only those in `wanted` when it is given."""

    def want(name: str) -> bool:
        return wanted is None or name in wanted

    n = robot.n
    q = joint_input(robot)
    qd = velocity_input(robot)
    qdd = Arg("qdd", (n,), matrix_symbols("qdd", n), "joint accelerations (rad/s^2 or m/s^2)")
    tau = Arg("tau", (n,), matrix_symbols("tau", n), "joint torques or forces (N m or N)")
    result: list[OptimizedFunction] = []
    baked, grouped = baked_model(robot, q), baked_model(robot, q, grouped=True)
    for model, suffix in ((baked, ""), (_parametric_model(robot, q), "_param")):
        extra = (model.params,) if model.params is not None else ()
        for name, builder in _BUILDERS.items():
            if (suffix and name not in _PARAMETRIC) or not want(name + suffix):
                continue
            # joint-space torques are invariant under grouping, the energies are not
            use_grouped = not suffix and name not in ("kinetic_energy", "potential_energy")
            chosen = grouped if use_grouped else model
            built = builder(chosen, q, qd, qdd, tau)
            candidates = [
                optimize(
                    dataclasses.replace(
                        spec,
                        name=spec.name + suffix,
                        inputs=spec.inputs + extra,
                        constants=chosen.constants,
                        summary=spec.summary + (" (parameters as an input)" if suffix else ""),
                    )
                )
                for spec in (built if isinstance(built, list) else [built])
            ]
            best = min(candidates, key=lambda f: f.ops["total"])
            chosen.derived[f"form of {name}"] = best.spec.form  # read by _forward_dynamics
            result.append(best)
    if robot.pruning is not None and want("inverse_dynamics_pruned"):
        spec = _pruned_inverse_dynamics(robot, grouped, q, qd, qdd, robot.pruning)
        if spec is not None:
            result.append(optimize(spec))
    if any(want(name) for name in ("regressor", "base_regressor", "base_parameters")):
        result += [optimize(spec) for spec in _regressors(robot, q, qd, qdd)]
    if want("nominal_parameters"):
        result.append(optimize(_nominal(robot)))
    return result


def _sum(a: list[sp.Expr], b: list[sp.Expr]) -> list[sp.Expr]:
    return [x + y for x, y in zip(a, b, strict=True)]


# Beyond 6 joints the explicit A (and the forward dynamics built on it) lose to Newton-Euler
# by a factor of about 6 in ops on the 7-joint arms and cost much generation time: not tried.
EXPLICIT_JOINTS = 6
# The expansions into trigonometric polynomials are tried only when the trees they expand
# have at most this many nodes (node_count.TREE_BUDGET bounds the other tree forms).
EXPLICIT_BUDGET = 20_000

Definitions = tuple[tuple[sp.Symbol, sp.Expr], ...]


def _composite_mass_matrix(m: _Model) -> tuple[Matrix, Definitions]:
    """A by composite rigid bodies, substituted on the fly (derive/dynamics/elementary.py):
    O(n^2) ops on every geometry; shared by mass_matrix and forward_dynamics."""

    def build() -> tuple[Matrix, Definitions]:
        name = Namer("_crb")
        A = el.composite_mass_matrix(m.frames, name)
        return A, tuple(name.definitions)

    return m.once("composite A", build)


def _ne_mass_matrix(m: _Model) -> Matrix:
    """A by Newton-Euler (unit accelerations), shared by mass_matrix and forward_dynamics."""
    return m.once("A", lambda: dyn.mass_matrix(m.frames))


def _explicit_mass_matrix(m: _Model, q: Arg, A: Matrix) -> Matrix | None:
    """A with each entry a reduced trigonometric polynomial of the joint angles (numeric
    parameters only), or None when an entry is not a polynomial of the chain's angles or
    the arm has more than EXPLICIT_JOINTS joints."""
    if m.params is not None or len(m.frames) > EXPLICIT_JOINTS:
        return None
    if not affordable(flat(A), EXPLICIT_BUDGET):
        return None
    return m.once("explicit A", lambda: _reduced_matrix(m, q, A))


def _reduced_matrix(m: _Model, q: Arg, A: Matrix) -> Matrix | None:
    n = A.rows
    upper: dict[tuple[int, int], sp.Expr] = {}
    for i in range(n):
        for j in range(i, n):
            entry = _explicit_entry(m, q, A[i, j])
            if entry is None:
                return None
            upper[i, j] = entry
    return Matrix(n, n, lambda i, j: upper[min(i, j), max(i, j)])


def _polynomials(m: _Model, q: Arg) -> trig.TrigPolynomials:
    """The chain's trigonometric polynomials, made once per model."""
    return m.once("trig polynomials", lambda: trig.chain_polynomials(m.frames, q.symbols))


def _explicit_entry(m: _Model, q: Arg, expr: sp.Expr) -> sp.Expr | None:
    """expr with the numbers bound, as a reduced trigonometric polynomial of the joint
    angles; None when it is not a polynomial of the chain's angles."""
    return _polynomials(m, q).simplest(sp.expand(expr.xreplace(dict(m.constants))))


def _mass_matrices(m: _Model, q: Arg) -> dict[str, tuple[Matrix, Definitions]]:
    """The exact forms of A, each with the named definitions it uses: composite rigid
    bodies (always) and the explicit polynomial form (within its budget), expanded from the
    Newton-Euler columns with unit accelerations on sympy trees. (Those columns as a form of
    their own lost to composite rigid bodies on every robot of robots/ and the URDF arms.)"""
    forms = {"composite rigid bodies": _composite_mass_matrix(m)}
    if m.params is not None or len(m.frames) > EXPLICIT_JOINTS:
        return forms
    A = _ne_mass_matrix(m)
    if affordable(flat(A)):
        explicit = _explicit_mass_matrix(m, q, A)
        if explicit is not None:
            forms["explicit"] = (explicit, ())
    return forms


def _mass_matrix(m: _Model, q: Arg, qd: Arg, qdd: Arg, tau: Arg) -> list[FunctionSpec]:
    return [
        _mass_matrix_spec(A, q, form, definitions)
        for form, (A, definitions) in _mass_matrices(m, q).items()
    ]


def _mass_matrix_spec(A: Matrix, q: Arg, form: str, definitions: Definitions = ()) -> FunctionSpec:
    n = A.rows
    return FunctionSpec(
        "mass_matrix",
        "joint-space inertia matrix A(q), motor inertias on the diagonal",
        ("Symmetric positive definite; full matrix written (both triangles).",),
        (q,),
        (Output("A", (n, n), flat(A), f"{n}x{n} row-major"),),
        definitions=definitions,
        form=form,
    )


def _velocity_forms(
    m: _Model, qd: Arg, plain: Callable[[], Matrix], substituted: Callable[[Namer], Matrix]
) -> dict[str, tuple[Matrix, Definitions]]:
    """A velocity matrix on sympy trees when within the budget (judged on h, from which it
    is derived), else substituted on the fly: the tree forms won on every robot of robots/,
    and the substituted ones, O(n^3) Newton-Euler passes for B, cost generation time."""
    gauge = Namer("_nv")
    zero = [sp.Integer(0)] * len(m.frames)
    h = dyn.newton_euler(m.frames, qd.symbols, zero, None, name=gauge)
    if _trees_affordable(h, tuple(gauge.definitions)) and affordable(
        dyn.velocity_terms(m.frames, qd.symbols)
    ):
        return {"": (plain(), ())}
    name = Namer("_nv")
    return {"newton-euler, substituted": (substituted(name), tuple(name.definitions))}


def _coriolis_b(m: _Model, q: Arg, qd: Arg, qdd: Arg, tau: Arg) -> list[FunctionSpec]:
    forms = _velocity_forms(
        m,
        qd,
        lambda: dyn.armstrong_b(m.frames, qd.symbols),
        lambda name: dyn.armstrong_b_substituted(m.frames, name),
    )
    return [_coriolis_b_spec(B, q, form, definitions) for form, (B, definitions) in forms.items()]


def _coriolis_b_spec(B: Matrix, q: Arg, form: str, definitions: Definitions) -> FunctionSpec:
    n = B.rows
    return FunctionSpec(
        "coriolis_b",
        "Coriolis matrix B(q) of the Armstrong form (thesis eq. 4.6)",
        (
            "tau = A qdd + B [qd qd] + C [qd^2] + G with [qd qd] = (qd1 qd2, qd1 qd3, ...,",
            "qd(n-1) qdn), pairs j<k in lexicographic order; b_i,jk = 2 Gamma_i,jk.",
        ),
        (q,),
        (Output("B", (n, B.cols), flat(B), f"{n}x{B.cols} row-major"),),
        definitions=definitions,
        form=form,
    )


def _centrifugal_c(m: _Model, q: Arg, qd: Arg, qdd: Arg, tau: Arg) -> list[FunctionSpec]:
    forms = _velocity_forms(
        m, qd, lambda: dyn.armstrong_c(m.frames), lambda name: dyn.armstrong_c(m.frames, name)
    )
    return [
        _centrifugal_c_spec(C, q, form, definitions) for form, (C, definitions) in forms.items()
    ]


def _centrifugal_c_spec(C: Matrix, q: Arg, form: str, definitions: Definitions) -> FunctionSpec:
    n = C.rows
    return FunctionSpec(
        "centrifugal_c",
        "centrifugal matrix C(q) of the Armstrong form (thesis eq. 4.6)",
        ("Multiplies [qd^2] = (qd1^2, ..., qdn^2); c_ij = Gamma_i,jj.",),
        (q,),
        (Output("C", (n, n), flat(C), f"{n}x{n} row-major"),),
        definitions=definitions,
        form=form,
    )


def _coriolis_matrix(m: _Model, q: Arg, qd: Arg, qdd: Arg, tau: Arg) -> list[FunctionSpec]:
    forms = _velocity_forms(
        m,
        qd,
        lambda: dyn.christoffel_matrix(m.frames, qd.symbols),
        lambda name: dyn.christoffel_matrix_substituted(m.frames, qd.symbols, name),
    )
    return [
        _coriolis_matrix_spec(C, q, qd, form, definitions)
        for form, (C, definitions) in forms.items()
    ]


def _coriolis_matrix_spec(
    C: Matrix, q: Arg, qd: Arg, form: str, definitions: Definitions
) -> FunctionSpec:
    n = C.rows
    return FunctionSpec(
        "coriolis_matrix",
        "Christoffel matrix C(q, qd): C qd is the Coriolis/centrifugal torque",
        ("Built from Christoffel symbols of the first kind, so Adot - 2C is skew-symmetric.",),
        (q, qd),
        (Output("C", (n, n), flat(C), f"{n}x{n} row-major"),),
        definitions=definitions,
        form=form,
    )


def _explicit_gravity(m: _Model, q: Arg) -> list[sp.Expr] | None:
    """G as the gradient of the potential energy, each entry a reduced trigonometric
    polynomial (numeric parameters only, where the constants collapse terms; not tried
    beyond EXPLICIT_JOINTS, where it lost to Newton-Euler: Panda 323 against 122 ops)."""
    if m.params is not None or len(m.frames) > EXPLICIT_JOINTS:
        return None

    def build() -> list[sp.Expr] | None:
        U = dyn.potential_energy(m.frames, m.gravity)
        if not affordable([U], EXPLICIT_BUDGET):
            return None
        return trig.gradient(U.xreplace(dict(m.constants)), q.symbols, _polynomials(m, q))

    return m.once("explicit G", build)


def _gravity(m: _Model, q: Arg, qd: Arg, qdd: Arg, tau: Arg) -> list[FunctionSpec]:
    """Two exact forms, the cheaper kept: Newton-Euler with zero velocities, and the explicit
    gradient of the potential energy."""
    zero = [sp.Integer(0)] * len(m.frames)
    # its own prefix: functions that join G's steps with inverse_dynamics' (the task-space
    # model) must not find one name bound to two values
    name = Namer("_ng")
    substituted = dyn.newton_euler(m.frames, zero, zero, m.gravity, name=name)
    forms: dict[str, tuple[list[sp.Expr], Definitions]] = {
        "newton-euler, substituted": (substituted, tuple(name.definitions))
    }
    plain = (
        dyn.newton_euler(m.frames, zero, zero, m.gravity)
        if _trees_affordable(substituted, tuple(name.definitions))
        else None
    )
    if plain is not None and affordable(plain):
        forms["newton-euler"] = (plain, ())
        if affordable(plain, EXPLICIT_BUDGET):
            explicit = _explicit_gravity(m, q)
            if explicit is not None:
                forms["energy gradient"] = (explicit, ())
    return [
        FunctionSpec(
            "gravity",
            "gravity torques G(q) = dU/dq",
            ("The torques that hold the arm still against gravity.",),
            (q,),
            (Output("G", (len(G),), tuple(G), "joint torques (N m or N)"),),
            definitions=definitions,
            form=form,
        )
        for form, (G, definitions) in forms.items()
    ]


def _rigid_torques(
    m: _Model, qd: Sequence[sp.Expr], qdd: Sequence[sp.Expr]
) -> dict[str, tuple[list[sp.Expr], tuple[tuple[sp.Symbol, sp.Expr], ...]]]:
    """Newton-Euler torques, gravity in the recursion, in exact forms, each as (torques, the
    named definitions they use): substituted on the fly (Namer) with the gyroscopic moments on
    the products w_i w_j (dynamics.gyroscopic), the same through the joint frames' elementary
    factors (elementary.newton_euler_elementary), and on sympy trees within the budget.
    With symbolic parameters no tree form: the substituted ones won for
    inverse_dynamics_param and forward_dynamics_param on every robot of robots/, and the
    tree only cost generation time. (The explicit G added to the recursion without gravity
    lost to all on every robot of robots/.)"""
    name = Namer("_ne")
    substituted = dyn.newton_euler(m.frames, qd, qdd, m.gravity, name=name, products=True)
    forms = {"newton-euler, substituted": (substituted, tuple(name.definitions))}
    name = Namer("_nf")
    factored = el.newton_euler_elementary(m.frames, qd, qdd, m.gravity, name)
    forms["newton-euler, elementary factors"] = (factored, tuple(name.definitions))
    if m.params is None and _trees_affordable(substituted, forms["newton-euler, substituted"][1]):
        plain = dyn.newton_euler(m.frames, qd, qdd, m.gravity, products=True)
        if affordable(plain):
            forms = {"newton-euler": (plain, ()), **forms}
    return forms


def _trees_affordable(exprs: Sequence[sp.Expr], definitions: Definitions) -> bool:
    """Whether the tree form of a substituted recursion may be within the budget: its size
    with the definitions written back, known without building the trees (building them alone
    runs away on general twists; sympy's distribution makes the real trees larger still)."""
    return inlined_size(exprs, definitions) <= TREE_BUDGET


def _inverse_dynamics(m: _Model, q: Arg, qd: Arg, qdd: Arg, tau: Arg) -> list[FunctionSpec]:
    joint = dyn.joint_terms(m.frames, qd.symbols, qdd.symbols)
    return [
        FunctionSpec(
            "inverse_dynamics",
            "inverse dynamics: joint torques for q, qd, qdd (recursive Newton-Euler)",
            (
                "tau = A qdd + B [qd qd] + C [qd^2] + G + Fv qd + Fc sign(qd), sign(0) = 0,",
                "evaluated in its cheapest exact form (Newton-Euler in joint frames).",
            ),
            (q, qd, qdd),
            (Output("tau", (len(joint),), tuple(_sum(rigid, joint)), "joint torques (N m or N)"),),
            definitions=definitions,
            form=form,
        )
        for form, (rigid, definitions) in _rigid_torques(m, qd.symbols, qdd.symbols).items()
    ]


def _pruned_inverse_dynamics(
    robot: Robot, m: _Model, q: Arg, qd: Arg, qdd: Arg, request: PruningRequest
) -> FunctionSpec | None:
    """inverse_dynamics with the terms of its explicit form that stay below the request's
    fraction of the torque limits dropped (derive/dynamics/pruning.py); None without explicit forms
    (beyond EXPLICIT_JOINTS joints) or when a link has no torque limit."""
    limits = [link.torque_limit for link in robot.links]
    A = _explicit_mass_matrix(m, q, _ne_mass_matrix(m))
    G = _explicit_gravity(m, q)
    if A is None or G is None or any(limit is None for limit in limits):
        return None
    n = robot.n
    constants = dict(m.constants)

    def explicit(expr: sp.Expr) -> sp.Expr:
        reduced = _explicit_entry(m, q, expr)
        return sp.expand(expr.xreplace(constants)) if reduced is None else reduced

    B = dyn.armstrong_b(m.frames, qd.symbols)
    C = dyn.armstrong_c(m.frames)
    pairs = [(j, k) for j in range(n) for k in range(j + 1, n)]
    v2, w = request.velocity**2, request.acceleration
    v, a = qd.symbols, qdd.symbols
    rows = [
        [(A[i, j], a[j], w) for j in range(n)]
        + [(explicit(B[i, c]), v[j] * v[k], v2) for c, (j, k) in enumerate(pairs)]
        + [(explicit(C[i, j]), v[j] ** 2, v2) for j in range(n)]
        + [(G[i], sp.Integer(1), 1.0)]
        for i in range(n)
    ]
    zero = [sp.Integer(0)] * n
    friction = [t.xreplace(constants) for t in dyn.joint_terms(m.frames, v, zero)]
    prismatic = {
        q.symbols[i]: float(max(abs(link.limits[0]), abs(link.limits[1])))
        for i, link in enumerate(robot.links)
        if link.joint == "prismatic"
    }
    torque = [float(limit) for limit in limits if limit is not None]
    pruned = pruning.prune(rows, friction, prismatic, torque, request.fraction)
    bounds = ", ".join(f"{b:.3g}" for b in pruned.bounds)
    return FunctionSpec(
        "inverse_dynamics_pruned",
        "inverse dynamics with the insignificant terms of its explicit form dropped",
        (
            f"Certified: |tau_i - inverse_dynamics_i| <= ({bounds}) N m or N for q within the",
            f"limits, |qd| <= {request.velocity:g} and |qdd| <= {request.acceleration:g}, at most "
            f"{request.fraction:g} of each torque limit;",
            f"{pruned.dropped} of {pruned.dropped + pruned.kept} explicit terms dropped "
            "(derive/dynamics/pruning.py).",
        ),
        (q, qd, qdd),
        (Output("tau", (n,), pruned.torques, "joint torques (N m or N)"),),
        form=f"pruned to {request.fraction:g} of the torque limits",
        record=(
            (
                "pruning",
                {
                    "fraction": request.fraction,
                    "velocity": request.velocity,
                    "acceleration": request.acceleration,
                    "certified_bounds": list(pruned.bounds),
                    "terms_kept": pruned.kept,
                    "terms_dropped": pruned.dropped,
                },
            ),
        ),
    )


def _forward_dynamics(m: _Model, q: Arg, qd: Arg, qdd: Arg, tau: Arg) -> list[FunctionSpec]:
    """LDL^T of A, by Newton-Euler or explicit, with the bias by Newton-Euler on sympy trees
    or substituted (the substituted bias wins for the PUMA, the UR5, the Panda and the iiwa,
    the other for the Stanford arm and the SCARA)."""
    n = len(m.frames)
    zero = [sp.Integer(0)] * n
    joint = dyn.joint_terms(m.frames, qd.symbols, zero)
    # the form mass_matrix chose, when it was derived first on this model: pairing the other
    # forms of A with every bias only multiplied the candidates
    masses = {
        "explicit A" if name == "explicit" else name: A
        for name, A in _mass_matrices(m, q).items()
        if m.derived.get("form of mass_matrix", name) == name
    }
    biases = {
        _BIAS_SUFFIX[name]: bias for name, bias in _rigid_torques(m, qd.symbols, zero).items()
    }
    forms = {
        name + suffix: (A, bias) for name, A in masses.items() for suffix, bias in biases.items()
    }
    return [
        _forward_dynamics_spec(A, _sum(bias, joint), A_defs + definitions, q, qd, tau, form)
        for form, ((A, A_defs), (bias, definitions)) in forms.items()
    ]


_BIAS_SUFFIX = {
    "newton-euler": "",
    "newton-euler, substituted": ", substituted bias",
    "newton-euler, elementary factors": ", elementary-factor bias",
}


def _forward_dynamics_spec(
    A: Matrix,
    bias: list[sp.Expr],
    bias_definitions: tuple[tuple[sp.Symbol, sp.Expr], ...],
    q: Arg,
    qd: Arg,
    tau: Arg,
    form: str,
) -> FunctionSpec:
    n = A.rows
    solve = dyn.ldlt_solve(A, [t - b for t, b in zip(tau.symbols, bias, strict=True)])
    guards = tuple(
        Guard(
            d,
            "E_NOT_POSITIVE_DEFINITE",
            "PD_TOL",
            "a pivot of the LDL^T factorisation of A is below tolerance",
        )
        for d in solve.pivots
    )
    return FunctionSpec(
        "forward_dynamics",
        "forward dynamics: joint accelerations for q, qd, tau",
        (
            "qdd = A^-1 (tau - G - C(q,qd) qd - friction) by an unrolled LDL^T solve of the",
            "mass matrix (no allocation, no square roots).",
        ),
        (q, qd, tau),
        (Output("qdd", (n,), solve.x, "joint accelerations"),),
        guards=guards,
        definitions=bias_definitions + solve.definitions,
        form=form,
    )


def _kinetic_energy(m: _Model, q: Arg, qd: Arg, qdd: Arg, tau: Arg) -> FunctionSpec:
    K = dyn.kinetic_energy(m.frames, qd.symbols)
    return FunctionSpec(
        "kinetic_energy",
        "kinetic energy 1/2 qd^T A qd (links and rotors)",
        ("From link velocities (not from A), in joules.",),
        (q, qd),
        (Output("K", (1,), (K,), "kinetic energy (J)"),),
    )


def _potential_energy(m: _Model, q: Arg, qd: Arg, qdd: Arg, tau: Arg) -> FunctionSpec:
    U = dyn.potential_energy(m.frames, m.gravity)
    return FunctionSpec(
        "potential_energy",
        "gravitational potential energy U(q), zero with every COM at the world origin",
        ("U = -g^T sum m_i p_com,i in the world frame; G = dU/dq.",),
        (q,),
        (Output("U", (1,), (U,), "potential energy (J)"),),
    )


_Builder = Callable[[_Model, Arg, Arg, Arg, Arg], FunctionSpec | list[FunctionSpec]]
_BUILDERS: dict[str, _Builder] = {
    "mass_matrix": _mass_matrix,
    "coriolis_b": _coriolis_b,
    "centrifugal_c": _centrifugal_c,
    "coriolis_matrix": _coriolis_matrix,
    "gravity": _gravity,
    "inverse_dynamics": _inverse_dynamics,
    "forward_dynamics": _forward_dynamics,
    "kinetic_energy": _kinetic_energy,
    "potential_energy": _potential_energy,
}
_PARAMETRIC = {"mass_matrix", "coriolis_matrix", "gravity", "inverse_dynamics", "forward_dynamics"}
_IDENTIFICATION = ("regressor", "base_regressor", "base_parameters", "nominal_parameters")


def _regressors(robot: Robot, q: Arg, qd: Arg, qdd: Arg) -> list[FunctionSpec]:
    """regressor (of the standard parameters), base_regressor (its base columns) and
    base_parameters (the standard parameters' map to the base ones: tau = Yb beta)."""
    model = _parametric_model(robot, q)
    assert model.params is not None
    name = Namer("_ry")
    Y = dyn.regressor(model.frames, qd.symbols, qdd.symbols, model.gravity, name=name)
    definitions: Definitions = tuple(name.definitions)
    if _trees_affordable(flat(Y), definitions):
        tree = dyn.regressor(model.frames, qd.symbols, qdd.symbols, model.gravity)
        if affordable(flat(tree)):
            Y, definitions = tree, ()
    inputs = [*q.symbols, *qd.symbols, *qdd.symbols]
    base = bp.base_parameters(Y, inputs, model.constants, definitions)
    names = [
        f"{dyn.PARAMETER_NAMES[j % dyn.PARAMETERS_PER_LINK]}{j // dyn.PARAMETERS_PER_LINK + 1}"
        for j in range(Y.cols)
    ]
    r = len(base.columns)
    Yb = Y[:, list(base.columns)]
    regressor = FunctionSpec(
        "regressor",
        "regressor Y(q, qd, qdd) of the standard parameters: tau = Y params",
        (f"params as in the _param functions ({dyn.PARAMETERS_PER_LINK} per link).",),
        (q, qd, qdd),
        (Output("Y", (Y.rows, Y.cols), flat(Y), f"{Y.rows}x{Y.cols} row-major"),),
        constants=model.constants,
        definitions=definitions,
    )
    reduced = FunctionSpec(
        "base_regressor",
        f"regressor of the {r} base parameters: tau = Yb(q, qd, qdd) beta",
        (
            "The columns of regressor that are independent of the columns before them (exact",
            "numerical rank method, derive/dynamics/base_parameters.py): "
            + " ".join(names[j] for j in base.columns),
        ),
        (q, qd, qdd),
        (Output("Yb", (Yb.rows, Yb.cols), flat(Yb), f"{Yb.rows}x{Yb.cols} row-major"),),
        constants=model.constants,
        definitions=definitions,
    )
    combinations = tuple(
        f"beta[{k}] = " + " ".join(_term(c, names[j]) for j, c in row.items()).lstrip("+ ")
        for k, row in enumerate(base.coefficients)
    )
    mapping = FunctionSpec(
        "base_parameters",
        f"the {r} base parameters (identifiable combinations) of standard parameters",
        ("The combinations that base_regressor multiplies, exact:", *combinations),
        (model.params,),
        (Output("beta", (r,), tuple(base.beta(model.params.symbols)), "base parameters"),),
    )
    return [regressor, reduced, mapping]


def _term(coefficient: sp.Expr, name: str) -> str:
    """'+ 0.18645 M2' for a combination's listing (the coefficient's exact decimal when it
    has one of at most 12 significant digits)."""
    sign = "-" if coefficient < 0 else "+"
    magnitude = abs(coefficient)
    if magnitude == 1:
        return f"{sign} {name}"
    value = float(magnitude)
    text = repr(value) if sp.Rational(repr(value)) == magnitude else str(magnitude)
    return f"{sign} {text} {name}"


def _nominal(robot: Robot) -> FunctionSpec:
    values = [v for link in dyn.nominal_parameters(robot) for v in link.as_vector()]
    return FunctionSpec(
        "nominal_parameters",
        "the robot file's standard parameters, in the _param functions' order",
        ("Per link: " + " ".join(dyn.PARAMETER_NAMES) + " (inertia about the link frame origin).",),
        (),
        (Output("params", (len(values),), tuple(values), "standard parameters"),),
    )


def _builder(
    names: tuple[str, ...],
) -> Callable[[Robot, Sequence[OptimizedFunction], frozenset[str] | None], list[OptimizedFunction]]:
    """A group's build: the dynamic functions among `names` that are wanted."""

    def build(
        robot: Robot, made: Sequence[OptimizedFunction], wanted: frozenset[str] | None
    ) -> list[OptimizedFunction]:
        return dynamic_functions(robot, frozenset(names) if wanted is None else wanted & set(names))

    return build


_CHECKED = "dynamics_checks"
# in the order the generated files list them
FUNCTIONS = (
    *(Declared(name, _CHECKED) for name in _BUILDERS),
    Declared("inverse_dynamics_pruned", "pruning_checks"),
    *(Declared(name + "_param", _CHECKED) for name in _BUILDERS if name in _PARAMETRIC),
    *(Declared(name, _CHECKED) for name in _IDENTIFICATION),
)


def _group(name: str, names: tuple[str, ...], start: int) -> Group:
    functions = tuple(f for f in FUNCTIONS if f.name in names)
    return Group(name, "dynamics", functions, _builder(names), start=start)


_VELOCITY_MATRICES = ("coriolis_b", "centrifugal_c", "coriolis_matrix")
# each velocity matrix is a group of its own: jobs that two processes share more evenly than
# a few long ones
GROUPS = (
    _group(
        "dynamics",
        tuple(f for f in (*_BUILDERS, "inverse_dynamics_pruned") if f not in _VELOCITY_MATRICES),
        start=0,
    ),
    _group("dynamics (coriolis_b)", ("coriolis_b",), start=3),
    _group("dynamics (coriolis_matrix)", ("coriolis_matrix",), start=4),
    _group("dynamics (centrifugal_c)", ("centrifugal_c",), start=5),
    _group("parametric dynamics", tuple(f.name for f in FUNCTIONS if f.name.endswith("_param")), 1),
    _group("identification", _IDENTIFICATION, start=0),
)
