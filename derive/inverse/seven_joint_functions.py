"""The closed-form IK of 7-joint arms as function specs. An S-R-S arm (inverse/arm_angle_ik.py):
ik at a given arm angle with each branch's arm-angle range, ik_nearest at q_ref's arm angle,
and arm_angle(q), the arm angle of a configuration (what a controller holds constant). An arm
with joint 7 as the free parameter (inverse/free_joint_ik.py): ik(T, q_free) and ik_nearest
at q_ref's q7."""

from __future__ import annotations

import sympy as sp

from derive.inverse import closed_form_ik as ikm
from derive.inverse.arm_angle_ik import ArmAnglePose, arm_angle_of
from derive.inverse.free_joint_ik import FREE, free_joint_solutions
from derive.inverse.selections import positive
from derive.inverse.spherical_wrist import NamedSteps
from derive.model.robot import Robot
from derive.optimise.cse import OptimizedFunction, optimize
from derive.optimise.ir import Select
from derive.spec import Arg, FunctionSpec, Output, joint_input, matrix_symbols

HALF = sp.Rational(1, 2)
# ik_nearest: Gauss-Newton steps from q_ref's elbow angle towards the branch's arm angle
# closest to q_ref, each limited to MAX_STEP rad; the floor keeps a branch whose joints do
# not move with psi (rates 0) where it is
NEWTON_STEPS = 2
MAX_STEP = sp.Rational(1, 2)
CURVATURE_FLOOR = sp.Rational(1, 10**6)
# the harness reads the joints given at the singularities and the arm-angle input from here
RECORD = (("wrist_free_joint", 4), ("shoulder_free_joint", 0), ("arm_angle", True))
BRANCH_DOC = (
    "psi = 0 is the elbow of the same arm with q3 = 0 (in the vertical plane through the",
    "shoulder S and the wrist centre W); psi > 0 turns it about S->W (right-hand rule).",
    "Branch k = 4 s + 2 e + w: s shoulder, e elbow, w wrist; a 0 bit takes the + root",
    "(derive/inverse/arm_angle_ik.py). status[k]: 0 valid, 1 valid at a shoulder or wrist",
    "singularity (q1 or q5 = 0, q3 or q7 takes the rest), -3 unreachable (q zero), -4",
    "outside the joint limits (q still returned).",
)


def arm_angle_functions(robot: Robot) -> list[OptimizedFunction]:
    """ik(T, psi), ik_nearest(T, q_ref) and arm_angle(q) of an S-R-S arm."""
    return [_ik(robot), _nearest(robot), _arm_angle(robot)]


def _pose_input() -> Arg:
    return Arg("T", (4, 4), matrix_symbols("T", 16), "tool pose in the world frame, 4x4 row-major")


def _ik(robot: Robot) -> OptimizedFunction:
    n = robot.n
    T = _pose_input()
    psi = Arg("psi", (1,), matrix_symbols("psi", 1), "arm angle (rad)")
    steps = NamedSteps([])
    R, p, finite = ikm.target_pose(robot, T.symbols)
    pose = ArmAnglePose(ikm.as_standard(robot), R, p, steps.scalar)
    angle = psi.symbols[0]
    zero = sp.Integer(0)
    solutions = pose.branches({1: angle, -1: angle}, (zero, zero))
    branches = [ikm.branch(robot, q, finite * reach, sing) for q, reach, sing in solutions]
    valid = [positive(b.status + HALF) for b in branches]
    ranges = []
    for (lo, hi), ok in zip(pose.ranges(angle), valid, strict=True):
        ranges += [Select(ok - HALF, lo, angle), Select(ok - HALF, hi, angle)]
    spec = FunctionSpec(
        "ik",
        "inverse geometric model of an S-R-S 7-joint arm: every closed-form solution for a "
        "tool pose at the arm angle psi",
        (
            *BRANCH_DOC,
            "psi_range[k] = [lo, hi] about psi over which branch k stays within every joint limit",
            "(lo = hi = psi for a branch not valid at psi). Angles are brought into the joint",
            "limits by +-2 pi where possible.",
        ),
        (T, psi),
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
            Output(
                "psi_range",
                (len(branches), 2),
                tuple(ranges),
                "per branch: the arm angles lo <= psi <= hi that keep it within the limits",
            ),
        ),
        returns=Output(
            "count", (1,), (sp.Add(*valid),), "the number of valid solutions (status >= 0)"
        ),
        codes=("IK_WRIST_SINGULAR", "E_UNREACHABLE", "E_JOINT_LIMIT"),
        definitions=tuple(steps.steps),
        record=RECORD,
    )
    return optimize(spec)


def _nearest(robot: Robot) -> OptimizedFunction:
    n = robot.n
    T = _pose_input()
    q_ref = Arg("q_ref", (n,), matrix_symbols("qr", n), "reference joint positions")
    steps = NamedSteps([])
    R, p, finite = ikm.target_pose(robot, T.symbols)
    pose = ArmAnglePose(ikm.as_standard(robot), R, p, steps.scalar)
    qr = q_ref.symbols
    psi = {e: steps.scalar(f"psi{e + 1}", pose.angle_of(qr[0], qr[1], e)) for e in (1, -1)}
    given = (qr[0], qr[4])
    solutions = []
    for k in range(8):
        start = psi[1 if (k >> 1) & 1 == 0 else -1]
        solutions.append(pose.branch(k, _closest_arm_angle(pose, k, start, qr, steps), given))
    branches = [ikm.branch(robot, q, finite * reach, sing) for q, reach, sing in solutions]
    best_q, found = ikm.nearest_branch(robot, branches, qr, steps)
    spec = ikm.nearest_spec(
        "the valid in-limit ik solution closest to q_ref, at q_ref's arm angle",
        (
            "psi is the arm angle of q_ref's elbow about the pose's shoulder-wrist line (for",
            "each elbow root); of the 8 branches there the closest (sum of squared joint",
            "differences) is returned. At a shoulder or wrist singularity q1 or q5 stays at",
            "q_ref's. Returns OK, or E_NO_SOLUTION (-8, q zero) when no branch is valid.",
        ),
        (T, q_ref),
        best_q,
        found,
        steps,
        RECORD,
    )
    return optimize(spec)


def _closest_arm_angle(
    pose: ArmAnglePose, k: int, psi: sp.Expr, q_ref: tuple[sp.Symbol, ...], steps: NamedSteps
) -> sp.Expr:
    """Branch k's arm angle closest to q_ref: from psi (q_ref's elbow), NEWTON_STEPS
    Gauss-Newton steps on sum_j (q_j(psi) - q_ref_j)^2, each at most MAX_STEP rad."""
    for step in range(NEWTON_STEPS):
        q, _, _ = pose.branch(k, psi, (q_ref[0], q_ref[4]))
        rates = pose.rates(k, psi)
        gradient = sp.Add(*[(v - r) * d for v, r, d in zip(q, q_ref, rates, strict=True)])
        curvature = sp.Add(*[d**2 for d in rates]) + CURVATURE_FLOOR
        change = gradient / curvature
        limited = Select(change - MAX_STEP, MAX_STEP, Select(change + MAX_STEP, change, -MAX_STEP))
        psi = steps.scalar(f"gn{k}_{step}", psi - limited)
    return psi


def _arm_angle(robot: Robot) -> OptimizedFunction:
    q = joint_input(robot)
    steps = NamedSteps([])
    angle = arm_angle_of(ikm.as_standard(robot), q.symbols, steps.scalar)
    spec = FunctionSpec(
        "arm_angle",
        "the arm angle psi of a configuration: ik(fk(q), arm_angle(q)) contains q",
        (
            "The elbow's rotation about the shoulder-wrist line from the elbow of the same arm",
            "with q3 = 0 (ik's psi). Undefined (0) with the wrist centre on axis 1 or the arm",
            "stretched.",
        ),
        (q,),
        (Output("psi", (1,), (angle,), "arm angle (rad)"),),
        definitions=tuple(steps.steps),
    )
    return optimize(spec)


FREE_RECORD = (("wrist_free_joint", None), ("shoulder_free_joint", 0), ("free_parameter", FREE))


def free_joint_functions(robot: Robot) -> list[OptimizedFunction]:
    """ik(T, q_free) and ik_nearest(T, q_ref) of an arm with q7 as the free parameter."""
    n = robot.n
    T = _pose_input()
    q_free = Arg("q_free", (1,), matrix_symbols("qf", 1), f"the given value of q{FREE + 1}")
    steps = NamedSteps([])
    R, p, finite = ikm.target_pose(robot, T.symbols)
    standard = ikm.as_standard(robot)
    solutions = free_joint_solutions(standard, R, p, q_free.symbols[0], sp.Integer(0), steps.scalar)
    branches = [ikm.branch(robot, q, finite * reach, sing) for q, reach, sing in solutions]
    valid = [positive(b.status + HALF) for b in branches]
    ik = FunctionSpec(
        "ik",
        f"inverse geometric model of a 7-joint arm with q{FREE + 1} given: every closed-form "
        "solution for a tool pose",
        (
            f"q{FREE + 1} = q_free (the free parameter, as IKFast treats redundant arms); then q4",
            "from the shoulder-to-wrist distance, the shoulder's turn about that line from the",
            "twist between axes 5 and 6, the shoulder's ZYZ set, and q5, q6.",
            "Branch k = 4 s + 2 e + f: s shoulder, e elbow, f the turn's root; a 0 bit takes",
            "the first root (derive/inverse/free_joint_ik.py). status[k]: 0 valid, 1 valid at the",
            "shoulder singularity (q2 = 0: q1 = 0, q3 takes the rest), -3 unreachable (q zero),",
            "-4 outside the joint limits (q still returned).",
        ),
        (T, q_free),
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
        definitions=tuple(steps.steps),
        record=FREE_RECORD,
    )
    q_ref = Arg("q_ref", (n,), matrix_symbols("qr", n), "reference joint positions")
    steps = NamedSteps([])
    R, p, finite = ikm.target_pose(robot, T.symbols)
    qr = q_ref.symbols
    solutions = free_joint_solutions(standard, R, p, qr[FREE], qr[0], steps.scalar)
    branches = [ikm.branch(robot, q, finite * reach, sing) for q, reach, sing in solutions]
    best_q, found = ikm.nearest_branch(robot, branches, qr, steps)
    nearest = ikm.nearest_spec(
        f"the valid in-limit ik solution closest to q_ref, with q{FREE + 1} at q_ref's",
        (
            f"ik(T, q_ref[{FREE}]) and the closest valid branch (sum of squared joint",
            "differences); at the shoulder singularity q1 stays at q_ref's. Returns OK, or",
            "E_NO_SOLUTION (-8, q zero) when no branch is valid.",
        ),
        (T, q_ref),
        best_q,
        found,
        steps,
        FREE_RECORD,
    )
    return [optimize(ik), optimize(nearest)]
