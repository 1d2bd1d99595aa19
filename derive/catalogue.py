"""The generated functions of a robot, as function specs, each in its cheapest exact form."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence

import sympy as sp

from derive import ik as ikm
from derive import inverse as inv
from derive import kinematics as kin
from derive import pivoting as piv
from derive import redundancy as red
from derive.ir import Select
from derive.optimize import OptimizedFunction, optimize
from derive.robot import Robot
from derive.spec import Arg, FunctionSpec, Guard, Output, matrix_symbols
from derive.status import STATUS_CODES


def joint_input(robot: Robot) -> Arg:
    """The joint vector q (rad for revolute joints, m for prismatic ones)."""
    return Arg("q", (robot.n,), matrix_symbols("q", robot.n), "joint positions (rad or m)")


def velocity_input(robot: Robot) -> Arg:
    """The joint velocities qd."""
    return Arg("qd", (robot.n,), matrix_symbols("qd", robot.n), "joint velocities (rad/s or m/s)")


def flat(matrix: sp.Matrix) -> tuple[sp.Expr, ...]:
    """Row-major entries of a matrix."""
    return tuple(matrix[i, j] for i in range(matrix.rows) for j in range(matrix.cols))


def kinematic_functions(
    robot: Robot, wanted: frozenset[str] | None = None
) -> list[OptimizedFunction]:
    """fk, link_transforms, link_frames, jacobian0, jacobianN, fk_pose, fk_pose_jacobian (those
    in `wanted` when it is given).

    Each is derived in several exact forms and the cheapest after CSE is kept (its `form` is
    recorded in the manifest): "merged" walks the chain with rotations about parallel axes
    combined (cos/sin of q2+q3 from those of q2 and q3), "summed" likewise but with cos and
    sin of the summed angle itself, "walked" applies each elementary factor in turn,
    "plain" multiplies full 4x4 DH matrices (the baseline), "backward" computes the tool-frame
    Jacobian from the tool back to the base.
    """
    q = joint_input(robot)
    n = robot.n
    plain = _plain_chain(robot, q.symbols)
    chains = {
        "merged": kin.walk_chain(robot, q.symbols, merge_parallel=True),
        "summed": kin.walk_chain(robot, q.symbols, merge_parallel=True, direct_sums=True),
        "walked": kin.walk_chain(robot, q.symbols, merge_parallel=False),
        "plain": plain.chain,
    }
    sources = tuple(chains)
    ops_of = _baseline_ops(q)

    def fk(merge: str) -> FunctionSpec:
        R, p = chains[merge].tool
        return FunctionSpec(
            "fk",
            "forward kinematics: pose of the tool in the world frame",
            ("T = base * T(0,1)(q1) * ... * T(n-1,n)(qn) * tool, a 4x4 homogeneous transform.",),
            (q,),
            (Output("T", (4, 4), flat(kin.homogeneous(R, p)), "tool pose, 4x4 row-major"),),
            baseline_ops=ops_of("fk", (flat(plain.tool_T),)),
        )

    def link_frames(merge: str) -> FunctionSpec:
        exprs = sum((flat(kin.homogeneous(R, p)) for R, p in chains[merge].frames), ())
        return FunctionSpec(
            "link_frames",
            "every link frame in the world frame",
            ("F[16*i .. 16*i+15] is base * T(0,1) * ... * T(i,i+1), frame i+1 (tool excluded).",),
            (q,),
            (Output("F", (n, 4, 4), exprs, f"{n} 4x4 row-major frames"),),
        )

    def jacobian0(merge: str) -> FunctionSpec:
        J = kin.jacobian_world(chains[merge])
        return FunctionSpec(
            "jacobian0",
            "geometric Jacobian in the world (base) frame, 0Jn",
            (
                "Rows [v; w]: v the linear velocity of the tool origin, w the angular velocity,",
                "both in the world frame: [v; w] = J qd.",
            ),
            (q,),
            (Output("J", (6, n), flat(J), f"6x{n} row-major"),),
            baseline_ops=ops_of("jacobian0", (flat(kin.jacobian_world(plain.chain)),)),
        )

    def jacobian_n(variant: str) -> FunctionSpec:
        if variant == "backward":
            J = kin.jacobian_tool_backward(robot, q.symbols)
        else:
            J = kin.jacobian_tool_rotated(chains[variant])
        return FunctionSpec(
            "jacobianN",
            "geometric Jacobian in the tool frame, nJn",
            ("Rows [v; w]: the tool origin's linear and angular velocity in the tool frame.",),
            (q,),
            (Output("J", (6, n), flat(J), f"6x{n} row-major"),),
        )

    def fk_pose(merge: str) -> FunctionSpec:
        R, p = chains[merge].tool
        return FunctionSpec(
            "fk_pose",
            "tool position and roll-pitch-yaw angles",
            (
                "x = (x, y, z, roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll),",
                "pitch in [-pi/2, pi/2]; at pitch = +-pi/2 yaw is 0 and roll takes the rest.",
            ),
            (q,),
            (Output("x", (6,), (*p, *kin.rpy_angles(R)), "position (m) then angles (rad)"),),
        )

    def fk_pose_jacobian(merge: str) -> FunctionSpec:
        chain = chains[merge]
        R = chain.tool[0]
        Ja = kin.analytic_jacobian(R, kin.jacobian_world(chain))
        guard = Guard(
            kin.rpy_cos_pitch_squared(R),
            "E_SINGULAR",
            "SINGULAR_TOL",
            "cos(pitch)^2 below tolerance: roll-pitch-yaw singularity (pitch = +-pi/2)",
        )
        return FunctionSpec(
            "fk_pose_jacobian",
            "analytic Jacobian d(x, y, z, roll, pitch, yaw)/dq (thesis eq. 3.4)",
            (
                "Rows as in fk_pose. Singular where cos(pitch) = 0: the status is then",
                "E_SINGULAR and Ja is zero.",
            ),
            (q,),
            (Output("Ja", (6, n), flat(Ja), f"6x{n} row-major"),),
            guards=(guard,),
        )

    def link_transforms(_: str) -> FunctionSpec:
        T: tuple[sp.Expr, ...] = ()
        Tinv: tuple[sp.Expr, ...] = ()
        for i in range(n):
            T += flat(kin.homogeneous(*kin.link_transform(robot, q.symbols, i)))
            Tinv += flat(kin.homogeneous(*kin.link_transform_inverse(robot, q.symbols, i)))
        return FunctionSpec(
            "link_transforms",
            "the elementary DH transforms T(i-1,i) and their inverses",
            (f"T[16*i ..] is T(i,i+1) of the {robot.convention} DH convention; Tinv its inverse.",),
            (q,),
            (
                Output("T", (n, 4, 4), T, f"{n} 4x4 row-major transforms"),
                Output("Tinv", (n, 4, 4), Tinv, f"{n} 4x4 row-major inverses"),
            ),
        )

    builders = {
        "fk": (fk, sources),
        "link_transforms": (link_transforms, ("elementary",)),
        "link_frames": (link_frames, sources),
        "jacobian0": (jacobian0, sources),
        "jacobianN": (jacobian_n, (*sources, "backward")),
        "fk_pose": (fk_pose, sources),
        "fk_pose_jacobian": (fk_pose_jacobian, sources),
    }
    return [
        _cheapest(build, variants)
        for name, (build, variants) in builders.items()
        if wanted is None or name in wanted
    ]


def _cheapest(build: Callable[[str], FunctionSpec], variants: Sequence[str]) -> OptimizedFunction:
    """Optimise every exact variant and keep the one with the fewest operations (the first
    on ties, so the choice is deterministic)."""
    candidates = [optimize(dataclasses.replace(build(v), form=v, prefactor=True)) for v in variants]
    return min(candidates, key=lambda f: f.ops["total"])


class _PlainChain:
    """The plain chain product with full 4x4 DH matrices: the baseline for op counts."""

    def __init__(self, tool_T: sp.Matrix, chain: kin.Chain) -> None:
        self.tool_T = tool_T
        self.chain = chain


def _plain_chain(robot: Robot, q: Sequence[sp.Symbol]) -> _PlainChain:
    def matrix_of(ops: list[kin.ElementaryOp]) -> sp.Matrix:
        M = sp.eye(4)
        for op in ops:
            E = sp.eye(4)
            if op.kind in ("tx", "ty", "tz"):
                E[{"tx": 0, "ty": 1, "tz": 2}[op.kind], 3] = op.value
            else:
                E[:3, :3] = kin.rotation(op.kind, sp.cos(op.value), sp.sin(op.value))
            M = M * E
        return M

    T = matrix_of(kin.placement_ops(robot.base))
    frames, axes = [], []
    for ops in kin.link_ops(robot, q):
        before = T
        T = T * matrix_of(ops)
        frame = before if robot.convention == "standard" else T
        revolute = any(op.joint is not None and op.kind == "rz" for op in ops)
        axes.append(kin.Axis(frame[:3, 2], frame[:3, 3], revolute))
        frames.append((T[:3, :3], T[:3, 3]))
    tool = T * matrix_of(kin.placement_ops(robot.tool))
    chain = kin.Chain(tuple(frames), (tool[:3, :3], tool[:3, 3]), tuple(axes))
    return _PlainChain(tool, chain)


def _baseline_ops(q: Arg) -> Callable[[str, tuple[tuple[sp.Expr, ...], ...]], dict[str, int]]:
    """The op counter of the baselines: each function's is counted once, not once per form."""
    counted: dict[str, dict[str, int]] = {}

    def ops_of(name: str, outputs: tuple[tuple[sp.Expr, ...], ...]) -> dict[str, int]:
        if name not in counted:
            spec = FunctionSpec(
                name,
                "",
                (),
                (q,),
                tuple(Output(f"o{i}", (len(o),), o, "") for i, o in enumerate(outputs)),
            )
            counted[name] = optimize(spec).ops
        return counted[name]

    return ops_of


def all_functions(robot: Robot) -> list[OptimizedFunction]:
    """Every generated function of a robot: kinematics, inverse models, dynamics, model."""
    made: list[OptimizedFunction] = []
    for stage in STAGES:
        made += stage.build(robot, made, None)
    return made


def _dynamic_functions(
    robot: Robot, made: Sequence[OptimizedFunction], wanted: frozenset[str] | None
) -> list[OptimizedFunction]:
    from derive.dynamics_catalogue import dynamic_functions  # it imports this module

    return dynamic_functions(robot, wanted)


def _model_functions(
    robot: Robot, made: Sequence[OptimizedFunction], wanted: frozenset[str] | None
) -> list[OptimizedFunction]:
    from derive.control_cycle import model_functions  # it imports this module

    return model_functions(robot, made) if wanted is None or "model" in wanted else []


def skipped(robot: Robot) -> list[str]:
    """Functions not generated for this robot, with the reason (printed, not an error)."""
    if robot.n > 6:
        return [
            f"ik, ik_nearest, jacobian_inverse, singularity_factors skipped: a {robot.n}-joint "
            "arm is redundant (no closed-form IK, no square Jacobian); jacobian_dls and "
            "nullspace_projector give its differential IK"
        ]
    notes = []
    ik_reason = ikm.ik_reason(robot)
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
    jacobian_inverse by pivoted elimination and manipulability for other 6-joint arms."""
    ik = ik_functions(robot) if ikm.ik_reason(robot) is None else []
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
    Gauss-Jordan elimination with partial pivoting unrolled (derive.pivoting)."""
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
    (derive.redundancy), from the world-frame Jacobian jacobian0."""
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


IK_BRANCH_DOC = (
    "Branch k = 4 s + 2 e + w: s shoulder, e elbow (for a polar arm the prismatic root), w wrist;",
    "a 0 bit takes the + square root (see derive/ik.py). status[k]: 0 valid, 1 valid at the wrist",
    "singularity (q4 = 0, q6 takes the rest), -3 unreachable (q zero), -4 outside the joint",
    "limits (q still returned).",
)


def ik_functions(robot: Robot) -> list[OptimizedFunction]:
    """ik (every closed-form branch) and ik_nearest (the closest valid one to q_ref)."""
    n = robot.n
    T = Arg("T", (4, 4), matrix_symbols("T", 16), "tool pose in the world frame, 4x4 row-major")
    arm_steps = inv.NamedSteps([])
    branches = ikm.ik_branches(robot, T.symbols, name=arm_steps.scalar)
    valid = [ikm.positive(b.status + sp.Rational(1, 2)) for b in branches]
    ik = FunctionSpec(
        "ik",
        "inverse geometric model: every closed-form solution for a tool pose",
        (*IK_BRANCH_DOC, "Angles are brought into the joint limits by +-2 pi where possible."),
        (T,),
        (
            Output(
                "q",
                (ikm.BRANCHES, n),
                tuple(v for b in branches for v in b.q),
                f"{ikm.BRANCHES} solutions of {n} joints, row k = branch k",
            ),
            Output(
                "status", (ikm.BRANCHES,), tuple(b.status for b in branches), "per branch", "int"
            ),
        ),
        returns=Output(
            "count", (1,), (sp.Add(*valid),), "the number of valid solutions (status >= 0)"
        ),
        codes=("IK_WRIST_SINGULAR", "E_UNREACHABLE", "E_JOINT_LIMIT"),
        definitions=tuple(arm_steps.steps),
    )
    q_ref = Arg("q_ref", (n,), matrix_symbols("qr", n), "reference joint positions")
    steps = inv.NamedSteps([])
    branches = ikm.ik_branches(robot, T.symbols, q_ref.symbols[3], steps.scalar)
    valid = [ikm.positive(b.status + sp.Rational(1, 2)) for b in branches]
    big = sp.Integer(10) ** 30
    best_q: list[sp.Expr] = [sp.Integer(0)] * n
    best_d: sp.Expr = big
    for k, (b, ok) in enumerate(zip(branches, valid, strict=True)):
        q_k = [steps.scalar(f"s{k}_{j}", v) for j, v in enumerate(b.q)]
        ok = steps.scalar(f"ok{k}", ok)
        # only a joint whose range exceeds 2 pi can have a second turn inside its limits
        q_near = [
            steps.scalar(f"n{k}_{j}", ikm.nearest_turn(v, r, link.limits))
            if link.joint == "revolute" and link.limits[1] - link.limits[0] > 2 * sp.pi
            else v
            for j, (v, r, link) in enumerate(zip(q_k, q_ref.symbols, robot.links, strict=True))
        ]
        distance = sp.Add(*[(v - r) ** 2 for v, r in zip(q_near, q_ref.symbols, strict=True)])
        d = steps.scalar(f"d{k}", Select(ok - sp.Rational(1, 2), distance, big))
        better = steps.scalar(f"better{k}", best_d - d)
        best_q = [
            steps.scalar(f"q{k}_{j}", Select(better, v, old))
            for j, (v, old) in enumerate(zip(q_near, best_q, strict=True))
        ]
        best_d = steps.scalar(f"best{k}", Select(better, d, best_d))
    found = ikm.positive(big / 2 - best_d)
    nearest = FunctionSpec(
        "ik_nearest",
        "the valid in-limit ik solution closest to q_ref (sum of squared joint differences)",
        (
            "Each joint takes the turn (value +- 2 pi) inside its limits that is closest to q_ref;",
            "at the wrist singularity q4 stays at q_ref's q4 and q6 takes the rest.",
            "Returns OK, or E_NO_SOLUTION (-8, q zero) when no branch is valid.",
        ),
        (T, q_ref),
        (Output("q", (n,), tuple(found * v for v in best_q), "the nearest solution"),),
        returns=Output(
            "status",
            (1,),
            (Select(found - sp.Rational(1, 2), 0, STATUS_CODES["E_NO_SOLUTION"][0]),),
            "OK or E_NO_SOLUTION",
        ),
        codes=("E_NO_SOLUTION",),
        definitions=tuple(steps.steps),
    )
    return [optimize(ik), optimize(nearest)]


@dataclasses.dataclass(frozen=True)
class Stage:
    """A group of functions derived together: its name, the functions it can produce (a robot
    may get fewer, see `skipped`) and the function that derives them."""

    name: str
    functions: tuple[str, ...]
    # (robot, the functions of the earlier stages, the functions wanted or None for all) ->
    # this stage's functions (at least the wanted ones it can produce)
    build: Callable[
        [Robot, Sequence[OptimizedFunction], frozenset[str] | None], list[OptimizedFunction]
    ]
    # functions of the earlier stages it builds on, derived when it is wanted
    uses: tuple[str, ...] = ()
    # groups of its functions that can be derived apart, side by side (derive.parallel)
    parts: tuple[tuple[str, ...], ...] = ()


_VELOCITY_MATRICES = ("coriolis_b", "centrifugal_c", "coriolis_matrix")
_BAKED_DYNAMICS = (
    *("mass_matrix", *_VELOCITY_MATRICES, "gravity"),
    *("inverse_dynamics", "forward_dynamics", "kinetic_energy", "potential_energy"),
    "inverse_dynamics_pruned",
)
_PARAMETRIC_DYNAMICS = (
    *("mass_matrix_param", "coriolis_matrix_param", "gravity_param"),
    *("inverse_dynamics_param", "forward_dynamics_param"),
)
_IDENTIFICATION = ("regressor", "base_regressor", "base_parameters", "nominal_parameters")
STAGES = (
    Stage(
        "kinematics",
        (
            *("fk", "link_transforms", "link_frames", "jacobian0", "jacobianN", "fk_pose"),
            "fk_pose_jacobian",
        ),
        lambda robot, made, wanted: kinematic_functions(robot, wanted),
    ),
    Stage(
        "inverse models",
        (
            *("ik", "ik_nearest", "jacobian_inverse", "manipulability", "singularity_factors"),
            *("jacobian_dls", "nullspace_projector"),
        ),
        lambda robot, made, wanted: inverse_functions(robot),
    ),
    Stage(
        "dynamics",
        (*_BAKED_DYNAMICS, *_PARAMETRIC_DYNAMICS, *_IDENTIFICATION),
        _dynamic_functions,
        # each velocity matrix apart from the other baked functions: jobs of one to four
        # seconds each for the PUMA and of at most six for the Panda (whose velocity matrices
        # took eleven together), which two processes share more evenly than a few long ones
        parts=(
            tuple(f for f in _BAKED_DYNAMICS if f not in _VELOCITY_MATRICES),
            *((f,) for f in _VELOCITY_MATRICES),
            _PARAMETRIC_DYNAMICS,
            _IDENTIFICATION,
        ),
    ),
    Stage(
        "control cycle",
        ("model",),
        _model_functions,
        uses=("fk", "jacobian0", "mass_matrix", "gravity"),
    ),
)
FUNCTION_NAMES = tuple(name for stage in STAGES for name in stage.functions)
