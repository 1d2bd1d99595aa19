"""Checks of the arm-angle IK of an S-R-S 7-joint arm (ik(T, psi), ik_nearest, arm_angle):
FK(IK(T, psi)) = T on every reachable branch, the original q among the branches at its arm
angle, the meaning of psi from the reference kinematics alone (psi = 0 has a branch with
q3 = 0; changing psi by d turns the elbow about the shoulder-wrist line by d), each branch's
arm-angle range (within the limits inside, a joint at its limit at each end), the shoulder
and wrist singularities, and a multi-start search that finds no solution the family misses."""

from __future__ import annotations

import numpy as np

from verify import ik_checks
from verify import reference as ref
from verify.backends import Backend, Signature
from verify.checks import Row
from verify.robot_data import NumericRobot

TOL_POSE = ik_checks.TOL_POSE
TOL_MATCH = ik_checks.TOL_MATCH
# the elbow turned by d about S->W: positions to rounding (m); float loses the atan2 digits
TOL_ELBOW = {"double": 1e-9, "float": 1e-3}
# a range's end is where a joint reaches its limit: double to the roots' rounding, float to
# the half mantissa of an acos near its branch point (rad)
TOL_RANGE_END = {"double": 1e-7, "float": 5e-3}
TURN = 0.3  # rad: the arm-angle change of the elbow-rotation check
RANGE_POINTS = 5  # interior arm angles per range
# The share of poses allowed to miss q or the pose tolerance: none in double; in float,
# near a singular arm angle (q2 or q6 near 0) the shoulder's or wrist's pivots lose digits
# as 1 / sin q2: measured 1 of 10,000 poses missing q and 1 over 1e-3 (worst 1.6e-3)
MISS_SHARE = {"double": 0.0, "float": 1e-3}
RANGE_POSES = 500  # poses whose ranges are checked: some 3,000 valid branches, 56 ik calls
# the share of range points and ends allowed to miss: none in double; in float a joint near
# a singular arm angle turns so fast that a psi rounded to 24 bits moves it by 1e-2 rad
# (measured: 4 of 5,710 ends and none of 14,275 inside points on 500 iiwa14 poses)
TOL_RANGE_FRACTION = {"double": 0.0, "float": 2e-3}
# float: an elbow within 1e-3 rad of stretched has cos q4 within 5e-7 of 1, a few float
# roundings, so its q4 (and with it the self-motion) is not recovered: left out there
STRETCHED = {"double": 0.0, "float": 1e-3}


def is_arm_angle(manifest: dict[str, Signature]) -> bool:
    """Whether ik takes an arm angle (an S-R-S 7-joint arm)."""
    return "ik" in manifest and bool(manifest["ik"].get("arm_angle"))


def call_ik(
    backend: Backend, manifest: dict[str, Signature], T: np.ndarray, value: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """q, status, psi_range (zeros when ik has none) and count of ik with its parameter (the
    arm angle psi, or q_free) at value, one per pose."""
    parameter = manifest["ik"]["inputs"][1]["name"]
    result = backend.call("ik", manifest["ik"], {"T": T, parameter: value.reshape(-1, 1)})
    out = result.outputs
    ranges = out.get("psi_range", np.zeros((len(T), out["q"].shape[1], 2)))
    return out["q"], out["status"], ranges, out["count"]


def pose_errors(robot: NumericRobot, Q: np.ndarray, T: np.ndarray, use: np.ndarray) -> np.ndarray:
    """Per pose, the largest |fk(q_k) - T| over the branches k in use."""
    worst = np.zeros(len(T))
    for k in range(Q.shape[1]):
        error = np.abs(ref.fk(robot, Q[:, k]).reshape(len(T), 16) - T).max(axis=1)
        worst = np.maximum(worst, np.where(use[:, k], error, 0.0))
    return worst


def pose_error(robot: NumericRobot, Q: np.ndarray, T: np.ndarray, use: np.ndarray) -> float:
    """The largest |fk(q_k) - T| over every pose and branch in use."""
    return float(pose_errors(robot, Q, T, use).max(initial=0.0))


def share_row(
    function: str,
    backend: str,
    check: str,
    errors: np.ndarray,
    tolerance: float,
    allowed: float,
    where: str,
) -> Row:
    """A row on the share of poses whose error exceeds the tolerance (`allowed` of them may),
    with the worst error of the others."""
    over = errors > tolerance
    kept = errors[~over]
    worst = float(kept.max()) if len(kept) else 0.0
    return Row(
        function,
        backend,
        f"{check} (share over {tolerance:.0e})",
        float(np.mean(over)) if len(errors) else 0.0,
        allowed,
        f"{int(over.sum())} of {where}, the rest within {worst:.1e}",
    )


def _elbow_and_line(robot: NumericRobot, q: np.ndarray) -> tuple[np.ndarray, ...]:
    """The shoulder S (frame 1's origin), elbow E (frame 3's) and wrist centre W (frame
    6's) of each configuration, from the reference frames."""
    F = ref.frames(robot, q)
    return F[:, 1, :3, 3], F[:, 3, :3, 3], F[:, 6, :3, 3]


def _rotate(axis: np.ndarray, v: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues: v turned about the unit axis by angle (rows)."""
    dot = np.einsum("ni,ni->n", axis, v)[:, None]
    return v * np.cos(angle) + ref.cross(axis, v) * np.sin(angle) + axis * dot * (1 - np.cos(angle))


def check_arm_angle_ik(
    robot: NumericRobot, backend: Backend, manifest: dict[str, Signature], samples: int
) -> list[Row]:
    if not is_arm_angle(manifest):
        return []
    name, precision = backend.name, backend.precision
    count_poses = ik_checks.POSES_PER_SAMPLE * samples
    q, T = ik_checks.poses(robot, count_poses)
    where = f"{count_poses} poses"
    psi = backend.call("arm_angle", manifest["arm_angle"], {"q": q}).outputs["psi"][:, 0]
    Q, status, ranges, count = call_ik(backend, manifest, T, psi)
    reachable, valid = status != -3, status >= 0
    distance = np.abs(ik_checks._wrap(Q - q[:, None, :])).max(axis=2)
    found = (distance < TOL_MATCH[precision]).any(axis=1)
    nearest_error = ik_checks.nearest_errors(backend, manifest, T, q)
    conditioned = np.abs(q[:, 3] + robot.theta[3]) >= STRETCHED[precision]
    rows = [
        share_row(
            "ik",
            name,
            "FK(IK(T, psi)) = T, reachable",
            pose_errors(robot, Q, T, reachable),
            TOL_POSE[precision],
            MISS_SHARE[precision],
            where,
        ),
        Row(
            "ik", name, "8 reachable branches", float((reachable.sum(axis=1) < 8).sum()), 0.0, where
        ),
        Row(
            "ik",
            name,
            "count = number of status >= 0",
            float(np.abs(count - valid.sum(axis=1)).max()),
            0.0,
            where,
        ),
        Row(
            "arm_angle",
            name,
            "q among ik(fk(q), arm_angle(q)) (share missed)",
            float(np.mean(~found)),
            MISS_SHARE[precision],
            f"{int((~found).sum())} of {where}",
        ),
        *(
            []
            if nearest_error is None
            else [
                Row(
                    "ik_nearest",
                    name,
                    "returns the original q",
                    float(np.where(conditioned, nearest_error, 0.0).max()),
                    TOL_MATCH[precision],
                    f"{int(conditioned.sum())} of {where}"
                    + (" (elbows 1e-3 from stretched left out)" if STRETCHED[precision] else ""),
                )
            ]
        ),
        *_meaning(robot, backend, manifest, T[:2000], psi[:2000]),
        *_ranges(
            robot, backend, manifest, T[:RANGE_POSES], ranges[:RANGE_POSES], valid[:RANGE_POSES]
        ),
        *rejected_rows(backend, manifest, T[:500]),
        *_singular(robot, backend, manifest),
        Row(
            "ik",
            name,
            "no NaN or inf in any output",
            float((~np.isfinite(Q)).sum() + (~np.isfinite(ranges)).sum()),
            0.0,
            where,
        ),
    ]
    return rows


def _meaning(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    T: np.ndarray,
    psi: np.ndarray,
) -> list[Row]:
    """psi = 0 has a branch with q3 = 0; the branches at psi + TURN have their elbows turned
    by TURN about S->W from those at psi (the reference frames of both)."""
    name, precision = backend.name, backend.precision
    Q0, status0, _, _ = call_ik(backend, manifest, T, np.zeros(len(T)))
    q3 = np.where(status0 != -3, np.abs(ik_checks._wrap(Q0[:, :, 2])), np.inf).min(axis=1)
    Qa, sa, _, _ = call_ik(backend, manifest, T, psi)
    Qb, sb, _, _ = call_ik(backend, manifest, T, psi + TURN)
    worst = 0.0
    for k in range(8):
        use = (sa[:, k] != -3) & (sb[:, k] != -3)
        S, Ea, W = _elbow_and_line(robot, Qa[use, k])
        _, Eb, _ = _elbow_and_line(robot, Qb[use, k])
        u = (W - S) / np.linalg.norm(W - S, axis=1, keepdims=True)
        error = np.abs(S + _rotate(u, Ea - S, TURN) - Eb).max(initial=0.0)
        worst = max(worst, float(error))
    where = f"{len(T)} poses"
    return [
        Row(
            "ik",
            name,
            "psi = 0: a branch with q3 = 0",
            float(q3.max()),
            TOL_MATCH[precision],
            where,
        ),
        Row(
            "ik",
            name,
            f"psi + {TURN}: elbow turned about SW",
            worst,
            TOL_ELBOW[precision],
            f"{where} x 8 branches",
        ),
    ]


def _ranges(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    T: np.ndarray,
    ranges: np.ndarray,
    valid: np.ndarray,
) -> list[Row]:
    """Inside a valid branch's range it stays valid and within the limits; at each end of a
    range narrower than 2 pi one of its joints is at a limit."""
    name, precision = backend.name, backend.precision
    lo, hi = ranges[..., 0], ranges[..., 1]
    whole = np.isclose(hi - lo, 2 * np.pi)
    outside = 0
    end_margins = []
    for k in range(8):
        for fraction in np.linspace(0.01, 0.99, RANGE_POINTS):
            Qk, sk, _, _ = call_ik(
                backend, manifest, T, lo[:, k] + fraction * (hi[:, k] - lo[:, k])
            )
            inside = (Qk[:, k] >= robot.lower - 1e-9) & (Qk[:, k] <= robot.upper + 1e-9)
            outside += int((valid[:, k] & ((sk[:, k] < 0) | ~inside.all(axis=1))).sum())
        for end in (lo[:, k], hi[:, k]):
            Qe, _, _, _ = call_ik(backend, manifest, T, end)
            margin = np.minimum(Qe[:, k] - robot.lower, robot.upper - Qe[:, k]).min(axis=1)
            use = valid[:, k] & ~whole[:, k]
            end_margins.append(np.abs(margin[use]))
    where = f"{int(valid.sum())} valid branches of {len(T)} poses"
    ends = np.concatenate(end_margins) if end_margins else np.zeros(0)
    inside_points = max(1, int(valid.sum()) * RANGE_POINTS)
    return [
        Row(
            "ik",
            name,
            "inside psi_range: valid, in limits",
            outside / inside_points,
            TOL_RANGE_FRACTION[precision],
            f"{outside} of {where} x {RANGE_POINTS}",
        ),
        Row(
            "ik",
            name,
            f"psi_range ends: a joint at a limit ({TOL_RANGE_END[precision]:.0e})",
            float(np.mean(ends > TOL_RANGE_END[precision])) if len(ends) else 0.0,
            TOL_RANGE_FRACTION[precision],
            f"{len(ends)} ends, worst {ends.max(initial=0.0):.1e} rad",
        ),
    ]


def rejected_rows(backend: Backend, manifest: dict[str, Signature], T: np.ndarray) -> list[Row]:
    """Out of reach: no branch valid; NaN/inf entries: every status -9 (C, numpy)."""
    bad_T = ik_checks.unreachable_poses(T)
    far = len(bad_T) - 4
    _, status, _, count = call_ik(backend, manifest, bad_T, np.zeros(len(bad_T)))
    missed = ik_checks._bad_pose_missed(backend, status[far:]) | (count[far:] != 0)
    return [
        Row(
            "ik",
            backend.name,
            "beyond reach: none valid, count 0",
            float(((status[:far] >= 0).any(axis=1) | (count[:far] != 0)).sum()),
            0.0,
            f"{far} poses 3 m out",
        ),
        Row(
            "ik",
            backend.name,
            "NaN/inf poses: rejected, count 0",
            float(missed.sum()),
            0.0,
            f"{len(bad_T) - far} poses",
        ),
    ]


def _singular(
    robot: NumericRobot, backend: Backend, manifest: dict[str, Signature], count: int = 200
) -> list[Row]:
    """q2 = 0 (axes 1 and 3 aligned) and q6 = 0 (axes 5 and 7 aligned): the original's
    branch is flagged 1 with FK(IK) = T, and ik_nearest keeps q_ref's q1 (q5) and returns q."""
    name, precision = backend.name, backend.precision
    rows = []
    for joint, free in ((1, 0), (5, 4)):
        rng = np.random.default_rng(31 + joint)
        q = robot.lower + (robot.upper - robot.lower) * rng.random((count, robot.n))
        q[:, joint] = ik_checks.aligned(robot, q, joint)  # the axes beside it aligned
        T = ref.fk(robot, q).reshape(count, 16)
        psi = backend.call("arm_angle", manifest["arm_angle"], {"q": q}).outputs["psi"][:, 0]
        Q, status, _, _ = call_ik(backend, manifest, T, psi)
        # the original's branches: q at the singularity is q with q_free moved and its
        # partner joint (two further on) taking the rest, so compare the other joints
        others = [j for j in range(robot.n) if j not in (free, free + 2)]
        same = np.abs(ik_checks._wrap(Q[:, :, others] - q[:, None, others])).max(axis=2)
        original = same < TOL_MATCH[precision]
        flagged = (np.where(original, (status == 1) | (status == -4), False)).any(axis=1)
        error = ik_checks.nearest_errors(backend, manifest, T, q)
        where = f"{count} poses with q{joint + 1} = 0"
        rows += [
            Row(
                "ik",
                name,
                f"q{joint + 1} = 0: its branch status 1",
                float((~flagged).sum()),
                0.0,
                where,
            ),
            Row(
                "ik",
                name,
                f"q{joint + 1} = 0: FK(IK(T)) = T, finite",
                pose_error(robot, Q, T, status != -3) if np.isfinite(Q).all() else np.inf,
                TOL_POSE[precision],
                where,
            ),
        ]
        if error is not None:
            rows.append(
                Row(
                    "ik_nearest",
                    name,
                    f"q{joint + 1} = 0: keeps q{free + 1}, = q",
                    float(error.max()),
                    TOL_MATCH[precision],
                    where,
                )
            )
    return rows


def solution_family(
    robot: NumericRobot, backend: Backend, manifest: dict[str, Signature], samples: int
) -> list[Row]:
    """Solutions of fk(q) = T found by damped Newton on the reference from many starts (points
    of the self-motion) all lie in the closed form's family: ik(T, arm_angle(q)) has them."""
    if not is_arm_angle(manifest) or backend.precision != "double":
        return []
    search_poses = max(1, round(ik_checks.SEARCH_PER_SAMPLE * samples))
    _, T = ik_checks.poses(robot, search_poses, seed=13)
    missed = total = 0
    for i in range(search_poses):
        numeric = ik_checks.numerical_solutions(robot, T[i], ik_checks.SEARCH_STARTS)
        if not numeric:
            continue
        q = np.array(numeric)
        psi = backend.call("arm_angle", manifest["arm_angle"], {"q": q}).outputs["psi"][:, 0]
        Q, status, _, _ = call_ik(backend, manifest, np.tile(T[i], (len(q), 1)), psi)
        distance = np.abs(ik_checks._wrap(Q - q[:, None, :])).max(axis=2)
        hit = ((distance < 1e-6) & (status != -3)).any(axis=1)
        missed += int((~hit).sum())
        total += len(q)
    return [
        Row(
            "ik",
            backend.name,
            "no solution outside the family",
            float(missed),
            0.0,
            f"{total} Newton solutions of {search_poses} poses",
        ),
    ]
