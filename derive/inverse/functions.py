"""The inverse models of a robot as function specs: closed-form ik and ik_nearest
(inverse/closed_form_ik.py), the Jacobian inverse of a spherical-wrist arm
(inverse/spherical_wrist.py) or by pivoted elimination (inverse/gauss_jordan.py), and the
damped least-squares inverse of a redundant arm (inverse/damped_least_squares.py)."""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from derive.inverse import closed_form_ik as ikm
from derive.inverse import damped_least_squares as red
from derive.inverse import gauss_jordan as piv
from derive.inverse import spherical_wrist as inv
from derive.inverse.arm_angle_ik import arm_angle_reason
from derive.inverse.selections import positive
from derive.inverse.seven_joint_functions import arm_angle_functions, free_joint_functions
from derive.kinematics import chain as kin
from derive.model.robot import Robot
from derive.optimise.cse import OptimizedFunction, optimize
from derive.optimise.ir import Select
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
)
from derive.status import STATUS_CODES


def skipped(robot: Robot) -> list[str]:
    """Functions not generated for this robot, with the reason (printed, not an error)."""
    if robot.is_tree:
        return [
            "ik, ik_nearest, jacobian_inverse, manipulability, singularity_factors skipped: "
            f"{robot.name} is a tree (a link hangs from another than the link before it), and "
            "the closed forms are made for serial chains; jacobian_dls and nullspace_projector "
            "give the tool's differential IK"
        ]
    notes = []
    ik_reason = ikm.ik_reason(robot)
    if robot.n > 6:
        if robot.n > 7:
            ik_reason = f"at most 7 joints (this arm has {robot.n})"
        if ik_reason is not None:
            notes.append(f"ik, ik_nearest, arm_angle skipped: the closed form needs {ik_reason}")
        return [
            *notes,
            f"jacobian_inverse, singularity_factors skipped: a {robot.n}-joint arm is "
            "redundant (no square Jacobian); jacobian_dls and nullspace_projector give its "
            "differential IK",
        ]
    if ik_reason is not None:
        notes.append(f"ik, ik_nearest skipped: the closed form needs {ik_reason}")
    reason = inv.decoupled_reason(robot)
    if reason is not None and robot.n == 6:
        notes.append(
            "singularity_factors skipped and jacobian_inverse by pivoted elimination: the "
            f"closed form needs {reason}"
        )
    elif reason is not None:
        notes.append(
            "jacobian_inverse, manipulability, singularity_factors skipped: they need 6 joints"
        )
    return notes


def inverse_functions(robot: Robot) -> list[OptimizedFunction]:
    """jacobian_inverse, manipulability and singularity_factors of a spherical-wrist arm;
    jacobian_inverse by pivoted elimination and manipulability for other 6-joint arms; the
    damped least-squares inverse for redundant arms and trees."""
    if robot.is_tree:
        return [f for f in redundant_functions(robot) if f.spec.name != "manipulability"]
    ik: list[OptimizedFunction] = []
    if ikm.ik_reason(robot) is None:
        if robot.n < 7:
            ik = ik_functions(robot)
        elif arm_angle_reason(ikm.as_standard(robot)) is None:
            ik = arm_angle_functions(robot)
        else:
            ik = free_joint_functions(robot)
    if robot.n > 6:
        return ik + redundant_functions(robot)
    if inv.decoupled_reason(robot) is not None:
        return ik + (pivoted_inverse_functions(robot) if robot.n == 6 else [])
    q = joint_input(robot)
    d = inv.decoupled_jacobian(robot, q.symbols)
    Jinv, steps = inv.jacobian_inverse(d)
    n = robot.n
    guards = (
        Guard(
            d.shoulder**2,
            "E_SHOULDER_SINGULAR",
            "SINGULAR_TOL",
            "the shoulder factor (distance of the wrist centre from axis 1, m) is below tolerance",
        ),
        Guard(
            d.elbow**2,
            "E_ELBOW_SINGULAR",
            "SINGULAR_TOL",
            "the elbow factor (a3-d4 lever times sin of the elbow angle, m) is below tolerance",
        ),
        Guard(
            d.wrist**2,
            "E_WRIST_SINGULAR",
            "SINGULAR_TOL",
            "the wrist factor (sin q5) is below tolerance",
        ),
    )
    inverse = FunctionSpec(
        "jacobian_inverse",
        "closed-form inverse of the geometric Jacobian jacobian0 (spherical wrist)",
        (
            "J_W = [A 0; B C] at the wrist centre, J^-1 = J_W^-1 [I [r]x; 0 I] (thesis 3.2);",
            "det J = det A det C with det A = -sin(alpha1) a2 shoulder elbow, det C = wrist.",
            "Fails (zero output) when a factor squared is below SINGULAR_TOL (|factor| < 1e-6).",
        ),
        (q,),
        (Output("Jinv", (n, 6), flat(Jinv), f"{n}x6 row-major: qd = Jinv [v; w]"),),
        guards=guards,
        definitions=steps,
    )
    manipulability = FunctionSpec(
        "manipulability",
        "Yoshikawa manipulability sqrt(det(J J^T)) = |det J| = |det A det C|",
        ("Zero exactly at the shoulder, elbow and wrist singularities.",),
        (q,),
        (Output("w", (1,), (sp.Abs(d.det_A * d.wrist),), "manipulability (m^2)"),),
    )
    factors = FunctionSpec(
        "singularity_factors",
        "the three factors of det J: shoulder, elbow, wrist",
        (
            "f[0] shoulder (m): distance of the wrist centre from axis 1 in the arm plane;",
            "f[1] elbow (m): zero with the arm stretched or folded; f[2] wrist: det C = +-sin(q5).",
        ),
        (q,),
        (Output("f", (3,), (d.shoulder, d.elbow, d.wrist), "shoulder, elbow, wrist factors"),),
    )
    return [*ik, optimize(inverse), optimize(manipulability), optimize(factors)]


def pivoted_inverse_functions(robot: Robot) -> list[OptimizedFunction]:
    """jacobian_inverse and manipulability of a 6-joint arm without the block structure:
    Gauss-Jordan elimination with partial pivoting unrolled (derive/inverse/gauss_jordan.py)."""
    q = joint_input(robot)
    J = kin.jacobian_world(kin.walk_chain(robot, q.symbols, merge_parallel=True))
    status_ok, status_singular = STATUS_CODES["OK"][0], STATUS_CODES["E_SINGULAR"][0]

    def solved(invert: bool) -> tuple[piv.Elimination, tuple[tuple[sp.Symbol, sp.Expr], ...]]:
        named = inv.NamedSteps([])
        elimination = piv.eliminate(named.matrix("J", J), named, "", invert)
        return elimination, tuple(named.steps)

    elimination, steps = solved(invert=True)
    assert elimination.inverse is not None
    regular = elimination.regular - sp.Rational(1, 2)
    inverse = FunctionSpec(
        "jacobian_inverse",
        "inverse of the geometric Jacobian jacobian0 by elimination with partial pivoting",
        (
            "Gauss-Jordan on [J | I], unrolled: each column's pivot is the entry of largest",
            "magnitude below the diagonal (a fixed sequence of conditional row swaps, no loops).",
            "Fails with E_SINGULAR and zero output when a pivot squared is below SINGULAR_TOL.",
        ),
        (q,),
        (
            Output(
                "Jinv",
                (6, 6),
                tuple(Select(regular, e, 0) for e in flat(elimination.inverse)),
                "6x6 row-major: qd = Jinv [v; w]",
            ),
        ),
        returns=Output(
            "status", (1,), (Select(regular, status_ok, status_singular),), "OK or E_SINGULAR"
        ),
        codes=("E_SINGULAR",),
        definitions=steps,
    )
    triangular, steps = solved(invert=False)
    manipulability = FunctionSpec(
        "manipulability",
        "Yoshikawa manipulability sqrt(det(J J^T)) = |det J|, the product of the pivots",
        ("J reduced to triangular form with partial pivoting; zero where a pivot is singular.",),
        (q,),
        (
            Output(
                "w",
                (1,),
                (triangular.regular * sp.Abs(sp.Mul(*triangular.pivots)),),
                "manipulability (m^3 for a 6R arm)",
            ),
        ),
        definitions=steps,
    )
    return [optimize(inverse), optimize(manipulability)]


def redundant_functions(robot: Robot) -> list[OptimizedFunction]:
    """jacobian_dls, nullspace_projector and manipulability of an arm with more than 6 joints
    (derive/inverse/damped_least_squares.py), from the world-frame Jacobian jacobian0."""
    q = joint_input(robot)
    n = robot.n
    damping = Arg(
        "damping",
        (1,),
        matrix_symbols("damping", 1),
        "damping factor lambda (0: the pseudo-inverse)",
    )
    J = kin.jacobian_world(kin.walk_chain(robot, q.symbols, merge_parallel=True))
    dls = red.damped_inverse(J, damping.symbols[0])
    guards = tuple(
        Guard(
            d,
            "E_SINGULAR",
            "SINGULAR_TOL",
            "a pivot of the LDL^T factorisation of J J^T + lambda^2 I is below tolerance",
        )
        for d in dls.pivots
    )
    method = (
        "J+ = J^T (J J^T + lambda^2 I)^-1 by an unrolled LDL^T of the 6x6 matrix (no allocation);",
        "fails with E_SINGULAR and zero output when a pivot is below SINGULAR_TOL, which can",
        "happen only with lambda^2 below it, at a singular configuration.",
    )
    inverse = FunctionSpec(
        "jacobian_dls",
        "damped least-squares inverse of the geometric Jacobian jacobian0 (redundant arm)",
        (*method, "qd = Jdls [v; w] is the joint rate of least norm (damped) for the twist."),
        (q, damping),
        (Output("Jdls", (n, 6), flat(dls.pseudo_inverse), f"{n}x6 row-major: qd = Jdls [v; w]"),),
        guards=guards,
        definitions=dls.definitions,
    )
    projector = FunctionSpec(
        "nullspace_projector",
        "null-space projector N = I - Jdls J0 of the geometric Jacobian (redundant arm)",
        (
            *method,
            "qd = Jdls [v; w] + N z adds no tool motion for any z when lambda = 0; with lambda > 0",
            "the leak is J N z = lambda^2 (J J^T + lambda^2 I)^-1 J z.",
        ),
        (q, damping),
        (Output("N", (n, n), flat(dls.projector), f"{n}x{n} row-major, symmetric"),),
        guards=guards,
        definitions=dls.definitions,
    )
    named = inv.NamedSteps([])
    gram = named.matrix("JJt", J * J.T)
    triangular = piv.eliminate(gram, named, "", invert=False)
    manipulability = FunctionSpec(
        "manipulability",
        "Yoshikawa manipulability sqrt(det(J J^T)), from the pivots of J J^T",
        (
            "J J^T reduced to triangular form with partial pivoting; zero where a pivot squared",
            "is below SINGULAR_TOL.",
        ),
        (q,),
        (
            Output(
                "w",
                (1,),
                (triangular.regular * sp.sqrt(sp.Abs(sp.Mul(*triangular.pivots))),),
                "manipulability (m^3 for an arm of revolute joints)",
            ),
        ),
        definitions=tuple(named.steps),
    )
    return [optimize(inverse), optimize(projector), optimize(manipulability)]


def ik_branch_doc(free: int | None) -> tuple[str, ...]:
    """The branch and status lines of ik's comment; `free` the joint given at the wrist
    singularity (closed_form_ik.free_joint; None for a SCARA)."""
    if free is None:
        return (
            "Branch k: the elbow, a 0 bit takes the + square root (derive/inverse/scara_ik.py).",
            "status[k]: 0 valid, -3 unreachable (q zero; also a tilted pose), -4 outside the",
            "joint limits (q still returned).",
        )
    given, rest = (f"q{free + 1}", "q4" if free == 5 else "q6")
    return (
        "Branch k = 4 s + 2 e + w: s shoulder, e elbow (for a polar arm the prismatic root),",
        "w wrist; a 0 bit takes the + square root (derive/inverse/closed_form_ik.py and",
        "parallel_axes_ik.py). status[k]: 0 valid, 1 valid at the wrist singularity",
        f"({given} = 0, {rest} takes the rest), -3 unreachable (q zero), -4 outside the joint",
        "limits (q still returned).",
    )


def ik_functions(robot: Robot) -> list[OptimizedFunction]:
    """ik (every closed-form branch) and ik_nearest (the closest valid one to q_ref)."""
    n = robot.n
    free = ikm.free_joint(robot)
    # the harness reads which joint is given at the wrist singularity from the manifest
    record = (("wrist_free_joint", free),)
    T = Arg("T", (4, 4), matrix_symbols("T", 16), "tool pose in the world frame, 4x4 row-major")
    arm_steps = inv.NamedSteps([])
    branches = ikm.ik_branches(robot, T.symbols, name=arm_steps.scalar)
    valid = [positive(b.status + sp.Rational(1, 2)) for b in branches]
    ik = FunctionSpec(
        "ik",
        "inverse geometric model: every closed-form solution for a tool pose",
        (
            *ik_branch_doc(free),
            "Angles are brought into the joint limits by +-2 pi where possible.",
        ),
        (T,),
        (
            Output(
                "q",
                (len(branches), n),
                tuple(v for b in branches for v in b.q),
                f"{len(branches)} solutions of {n} joints, row k = branch k",
            ),
            Output(
                "status", (len(branches),), tuple(b.status for b in branches), "per branch", "int"
            ),
        ),
        returns=Output(
            "count", (1,), (sp.Add(*valid),), "the number of valid solutions (status >= 0)"
        ),
        codes=("IK_WRIST_SINGULAR", "E_UNREACHABLE", "E_JOINT_LIMIT"),
        definitions=tuple(arm_steps.steps),
        record=record,
    )
    q_ref = Arg("q_ref", (n,), matrix_symbols("qr", n), "reference joint positions")
    steps = inv.NamedSteps([])
    given = q_ref.symbols[free] if free is not None else sp.Integer(0)
    branches = ikm.ik_branches(robot, T.symbols, given, steps.scalar)
    best_q, found = ikm.nearest_branch(robot, branches, q_ref.symbols, steps)
    nearest = ikm.nearest_spec(
        "the valid in-limit ik solution closest to q_ref (sum of squared joint differences)",
        (
            "Each joint takes the turn (value +- 2 pi) inside its limits that is closest to q_ref;",
            "at the wrist singularity the free joint stays at q_ref's, the others take the rest."
            if free is not None
            else "(a SCARA has no wrist singularity)",
            "Returns OK, or E_NO_SOLUTION (-8, q zero) when no branch is valid.",
        ),
        (T, q_ref),
        best_q,
        found,
        steps,
        record,
    )
    return [optimize(ik), optimize(nearest)]


def _build(
    robot: Robot, made: Sequence[OptimizedFunction], wanted: frozenset[str] | None
) -> list[OptimizedFunction]:
    return inverse_functions(robot)


GROUP = Group(
    "inverse models",
    "inverse models",
    (
        Declared("ik", "ik_checks"),
        Declared("ik_nearest", "ik_checks"),
        Declared("arm_angle", "arm_angle_checks"),
        Declared("jacobian_inverse", "inverse_checks"),
        Declared("manipulability", "inverse_checks"),
        Declared("singularity_factors", "inverse_checks"),
        Declared("jacobian_dls", "redundancy_checks"),
        Declared("nullspace_projector", "redundancy_checks"),
    ),
    _build,
    start=2,
)
