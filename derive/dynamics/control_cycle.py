"""One control cycle's model in one function: the tool pose, jacobian0, A, the velocity
terms and G at one (q, qd), every sine, cosine and common subexpression computed once. A
computed-torque or operational-space controller needs them together, and the separate
functions each recompute the trigonometry and the link rotations."""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from derive.dynamics import functions as dc
from derive.dynamics import newton_euler as dyn
from derive.kinematics.functions import kinematic_specs
from derive.model.robot import Robot
from derive.optimise.cse import OptimizedFunction, optimize
from derive.optimise.program_derivatives import merged
from derive.optimise.substitution import Namer
from derive.spec import Declared, FunctionSpec, Group, Output, joint_input, velocity_input

# the functions whose chosen forms the model reuses, and the output each contributes
PARTS = (("fk", "T"), ("jacobian0", "J"), ("mass_matrix", "A"), ("gravity", "G"))


def model_functions(robot: Robot, made: Sequence[OptimizedFunction]) -> list[OptimizedFunction]:
    """[model] from the chosen forms of fk, jacobian0, mass_matrix and gravity among `made`
    plus the velocity terms by substituted Newton-Euler; [] when a part was not generated."""
    chosen = {f.spec.name: f.spec for f in made}
    if any(name not in chosen for name, _ in PARTS):
        return []
    # fk and jacobian0 each in its own cheapest form, and both in either form: the pair from
    # one chain shares its entries (the substituted chain with a tree form shares nothing)
    candidates = [chosen]
    for form in dict.fromkeys(chosen[name].form for name in ("fk", "jacobian0")):
        if chosen["fk"].form != chosen["jacobian0"].form:
            pair = kinematic_specs(robot, ("fk", "jacobian0"), form)
            candidates.append({**chosen, **pair})
    return [min((optimize(_model_spec(robot, c)) for c in candidates), key=_total)]


def _total(f: OptimizedFunction) -> int:
    return f.ops["total"]


def _model_spec(robot: Robot, chosen: dict[str, FunctionSpec]) -> FunctionSpec:
    """The model of these parts (fk, jacobian0, mass_matrix, gravity specs)."""
    n = robot.n
    q = joint_input(robot)
    qd = velocity_input(robot)
    # the grouped model of the dynamics stage: same placeholders, checked below
    model = dc.baked_model(robot, q, grouped=True)
    constants = dict(merged("model", model.constants, *(chosen[p].constants for p, _ in PARTS)))
    namer = Namer("_nh")
    zero = [sp.Integer(0)] * n
    rigid = dyn.newton_euler(model.frames, qd.symbols, zero, None, name=namer, products=True)
    friction = dyn.joint_terms(model.frames, qd.symbols, zero)
    h = tuple(r + f for r, f in zip(rigid, friction, strict=True))
    outputs = [_output(chosen[name], output) for name, output in PARTS[:3]]
    outputs.append(
        Output("h", (n,), h, "velocity terms C(q, qd) qd + Fv qd + Fc sign(qd) (N m or N)")
    )
    outputs.append(_output(chosen["gravity"], "G"))
    # fk and jacobian0 of the substituted chain share its named entries: each defined once
    definitions = merged("model", *(chosen[p].definitions for p, _ in PARTS))
    spec = FunctionSpec(
        "model",
        "one control cycle's model: tool pose, jacobian0, A, velocity terms h and G",
        (
            "T, J, A and G as fk, jacobian0, mass_matrix and gravity; tau = A qdd + h + G is",
            "inverse_dynamics. Every sin, cos and shared subexpression is computed once.",
        ),
        (q, qd),
        tuple(outputs),
        form="shared",
        constants=tuple(constants.items()),
        definitions=definitions + tuple(namer.definitions),
    )
    return spec


def _output(spec: FunctionSpec, name: str) -> Output:
    return next(output for output in spec.outputs if output.name == name)


def _build(
    robot: Robot, made: Sequence[OptimizedFunction], wanted: frozenset[str] | None
) -> list[OptimizedFunction]:
    return model_functions(robot, made) if wanted is None or "model" in wanted else []


GROUP = Group(
    "control cycle",
    "control cycle",
    (Declared("model", "model_checks"),),
    _build,
    uses=tuple(name for name, _ in PARTS),
)
