"""Inverse geometric model checks: FK(IK(T)) = T on every valid branch of 10,000 reachable
poses, the original q among the branches, ik_nearest returning it, unreachable and NaN/inf
poses rejected without NaN, and the solution count against an independent numerical search."""

from __future__ import annotations

import numpy as np

from verify import reference as ref
from verify.backends import Backend, Signature
from verify.checks import Row
from verify.robot_data import NumericRobot

# Valid branches reproduce T to rounding: double 1e-10 (the bound), float 1e-3
# (atan2 and sqrt near their branch points lose about half of the 24-bit mantissa).
TOL_POSE = {"double": 1e-10, "float": 1e-3}
# The original q is found when some branch matches it (mod 2 pi) to this, in rad or m.
TOL_MATCH = {"double": 1e-7, "float": 5e-3}
# The generated ik calls the wrist singular where sin^2 of its middle angle (theta5) is below
# IK_WRIST_TOL, 1e-12 in double and 1e-8 in float (|sin| 1e-4: a random pose lands there about
# once in 10,000): there the original q is one of a continuum of solutions and its branch,
# flagged 1, takes another. This band, 4x the tolerance for the pose's rounding, is left out
# of "original q among the branches" on the poses flagged so; wrist_singular checks them.
WRIST_BAND = {"double": 4e-12, "float": 4e-8}
POSES_PER_SAMPLE = 5  # ik poses per harness sample: 10,000 at the default 2000 samples
SEARCH_PER_SAMPLE = 0.03  # poses of the numerical solution search per sample: 60 at 2000
SEARCH_STARTS = 48
E_INVALID_ARGUMENT = -9


def _wrap(d: np.ndarray) -> np.ndarray:
    return (d + np.pi) % (2 * np.pi) - np.pi


def poses(robot: NumericRobot, count: int, seed: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """In-limit configurations and their reference tool poses (N, 16)."""
    rng = np.random.default_rng(seed)
    q = robot.lower + (robot.upper - robot.lower) * rng.random((count, robot.n))
    return q, ref.fk(robot, q).reshape(count, 16)


def unreachable_poses(T: np.ndarray) -> np.ndarray:
    """Poses beyond the arm's reach (positions pushed 3 m further from the base), and poses
    with NaN and infinite entries."""
    far = T.copy().reshape(-1, 4, 4)
    direction = far[:, :3, 3] / np.linalg.norm(far[:, :3, 3], axis=1, keepdims=True)
    far[:, :3, 3] += 3.0 * direction
    bad = np.tile(T[:1], (4, 1))
    bad[0, 3], bad[1, 0], bad[2, 7], bad[3, :] = np.nan, np.inf, -np.inf, np.nan
    return np.vstack([far.reshape(-1, 16), bad])


def takes_parameter(manifest: dict[str, Signature]) -> bool:
    """Whether ik takes a parameter besides T (a 7-joint arm's arm angle or q_free)."""
    return len(manifest["ik"]["inputs"]) > 1


def free_joint(manifest: dict[str, Signature]) -> int | None:
    """The joint ik takes as given at the wrist singularity (q4 of a spherical wrist, q6 of
    the UR class, None for a SCARA, which has none), from the manifest."""
    free = manifest["ik"].get("wrist_free_joint", 3)
    return None if free is None else int(free)


def nearest_errors(
    backend: Backend, manifest: dict[str, Signature], T: np.ndarray, q: np.ndarray
) -> np.ndarray | None:
    """Per pose, how far ik_nearest(T, q_ref = q) lands from q (inf when it fails); None when
    ik_nearest is not generated (`generate --only ik`)."""
    if "ik_nearest" not in manifest:
        return None
    nearest = backend.call("ik_nearest", manifest["ik_nearest"], {"T": T, "q_ref": q})
    found = nearest.outputs["status"] == 0
    return np.where(found, np.abs(nearest.outputs["q"] - q).max(axis=1), np.inf)


def check_ik(
    robot: NumericRobot, backend: Backend, manifest: dict[str, Signature], samples: int
) -> list[Row]:
    if "ik" not in manifest or takes_parameter(manifest):
        return []  # a 7-joint arm's: verify/arm_angle_checks.py, free_joint_checks.py
    count_poses = POSES_PER_SAMPLE * samples
    precision = backend.precision
    q, T = poses(robot, count_poses)
    result = backend.call("ik", manifest["ik"], {"T": T})
    Q, status, count = result.outputs["q"], result.outputs["status"], result.outputs["count"]
    valid = status >= 0
    reachable = status != -3  # out-of-limit branches (-4) are solutions too
    worst = np.zeros(len(q))
    for k in range(Q.shape[1]):
        Tk = ref.fk(robot, Q[:, k]).reshape(len(q), 16)
        error = np.abs(Tk - T).max(axis=1)
        worst = np.maximum(worst, np.where(reachable[:, k], error, 0.0))
    distance = np.abs(_wrap(Q - q[:, None, :])).max(axis=2)
    found = (distance < TOL_MATCH[precision]).any(axis=1)
    wrist = np.zeros(len(q), dtype=bool)
    if free_joint(manifest) is not None:
        middle = np.sin(q[:, 4] + robot.theta[4]) ** 2 < WRIST_BAND[precision]
        wrist = middle & ~found & (status == 1).any(axis=1)
    nearest_error = nearest_errors(backend, manifest, T, q)
    bad_T = unreachable_poses(T[:500])
    rejected = backend.call("ik", manifest["ik"], {"T": bad_T})
    # beyond reach an arm is either out of its square roots' domain (-3) or, with a
    # prismatic joint that could extend, outside the joint limits (-4): never valid
    far = len(bad_T) - 4
    rejected_status, rejected_count = rejected.outputs["status"], rejected.outputs["count"]
    nan_out = (~np.isfinite(rejected.outputs["q"])).sum() + (~np.isfinite(Q)).sum()
    where = f"{count_poses} poses"
    # a spherical-wrist arm reaches all 8 branches of almost every pose; a UR-class arm the
    # original's shoulder and wrist with both elbows, the other wrist and shoulder only
    # where their wrist points are within the elbow's reach
    least = 8 if free_joint(manifest) == 3 else 2  # a SCARA has 2 (the elbow's)
    return [
        Row(
            "ik",
            backend.name,
            "FK(IK(T)) = T, reachable branches",
            float(worst.max()),
            TOL_POSE[precision],
            where,
        ),
        Row(
            "ik",
            backend.name,
            f"{least} reachable branches in 99% of poses",
            float(np.mean(reachable.sum(axis=1) < least) > 0.01),
            0.0,
            f"{np.mean(reachable.sum(axis=1) >= least):.1%} of {count_poses}",
        ),
        Row(
            "ik",
            backend.name,
            "count = number of status >= 0",
            float(np.abs(count - valid.sum(axis=1)).max()),
            0.0,
            where,
        ),
        Row(
            "ik",
            backend.name,
            "original q among the branches",
            float((~(found | wrist)).sum()),
            0.0,
            where + (f" ({int(wrist.sum())} flagged wrist-singular)" if wrist.any() else ""),
        ),
        *(
            []
            if nearest_error is None
            else [
                Row(
                    "ik_nearest",
                    backend.name,
                    "returns the original q",
                    float(nearest_error.max()),
                    TOL_MATCH[precision],
                    where,
                )
            ]
        ),
        Row(
            "ik",
            backend.name,
            "beyond reach: none valid, count 0",
            float(((rejected_status[:far] >= 0).any(axis=1) | (rejected_count[:far] != 0)).sum()),
            0.0,
            f"{far} poses 3 m out",
        ),
        Row(
            "ik",
            backend.name,
            # CasADi graphs carry no argument checks (verify/contract_checks.py): no branch valid
            "NaN/inf poses: none valid, count 0"
            if backend.name == "CasADi"
            else "NaN/inf poses: all -9, count 0",
            float(
                (
                    _bad_pose_missed(backend, rejected_status[far:]) | (rejected_count[far:] != 0)
                ).sum()
            ),
            0.0,
            f"{len(bad_T) - far} poses",
        ),
        Row(
            "ik",
            backend.name,
            "no NaN or inf in any output",
            float(nan_out),
            0.0,
            f"{len(bad_T) + count_poses} poses",
        ),
    ]


def _bad_pose_missed(backend: Backend, status: np.ndarray) -> np.ndarray:
    """Per pose with a NaN or infinite entry: a branch status breaks the contract."""
    if backend.name == "CasADi":
        return np.asarray((status >= 0).any(axis=1))
    return np.asarray((status != E_INVALID_ARGUMENT).any(axis=1))


def wrist_singular(
    robot: NumericRobot, backend: Backend, manifest: dict[str, Signature], count: int = 200
) -> list[Row]:
    """Poses with the wrist exactly singular (theta5 = 0, axes 4 and 6 aligned): the
    original arm's branches flagged 1 (or -4 beyond the limits), FK(IK(T)) = T with no NaN, and
    ik_nearest keeps q_ref's value of the free joint (q4, or q6 for the UR class) and so
    returns the original q."""
    free = free_joint(manifest) if "ik" in manifest else None
    if free is None or takes_parameter(manifest):
        return []
    rng = np.random.default_rng(21)
    q = robot.lower + (robot.upper - robot.lower) * rng.random((count, robot.n))
    q[:, 4] = -robot.theta[4] if robot.joints is None else _aligned_wrist(robot, q)
    T = ref.fk(robot, q).reshape(count, 16)
    result = backend.call("ik", manifest["ik"], {"T": T})
    Q, status = result.outputs["q"], result.outputs["status"]
    # the branches of the original arm configuration (q1..q3) have the singular wrist (the
    # other arm branches see another R03, so their q5 is not 0): status 1, or -4 when q6's
    # share lands outside its limits. UR class: q6 = 0 moves q2..q4 along the self-motion,
    # so the original's branches are those of its shoulder (q1), and all four are -3 (q
    # zero) when that self-motion leaves the elbow's reach (ik_nearest, given q_ref's q6,
    # finds q: checked below)
    joints = 3 if free == 3 else 1
    tol = TOL_MATCH[backend.precision]
    arm = np.abs(_wrap(Q[:, :, :joints] - q[:, None, :joints])).max(axis=2) < tol
    allowed = (status == 1) | (status == -4) | ((status == -3) & (free == 5))
    flagged = np.where(arm, allowed, True).all(axis=1)
    if free == 3:
        flagged &= arm.any(axis=1)
    worst = 0.0
    for k in range(Q.shape[1]):
        error = np.abs(ref.fk(robot, Q[:, k]).reshape(count, 16) - T).max(axis=1)
        worst = max(worst, float(np.where(status[:, k] != -3, error, 0.0).max()))
    error = nearest_errors(backend, manifest, T, q)
    precision = backend.precision
    where = f"{count} poses with theta5 = 0"
    rows = [
        Row(
            "ik",
            backend.name,
            "wrist singular: its branches status 1",
            float((~flagged).sum()),
            0.0,
            where,
        ),
        Row(
            "ik",
            backend.name,
            "wrist singular: FK(IK(T)) = T, finite",
            worst if np.isfinite(Q).all() else np.inf,
            TOL_POSE[precision],
            where,
        ),
    ]
    if error is not None:
        rows.append(
            Row(
                "ik_nearest",
                backend.name,
                f"wrist singular: keeps q_ref's q{free + 1}, = q",
                float(error.max()),
                TOL_MATCH[precision],
                where,
            )
        )
    return rows


def numerical_solutions(
    robot: NumericRobot,
    T: np.ndarray,
    starts: int,
    seed: int = 9,
    held: tuple[int, float] | None = None,
    damping: float = 1e-6,
) -> list[np.ndarray]:
    """Distinct joint solutions (mod 2 pi, limits ignored) of fk(q) = T by damped Newton on the
    reference kinematics from many random starts: an independent count of the IK branches.
    held = (joint, value) keeps that joint at value and moves the others."""
    rng = np.random.default_rng(seed)
    target = T.reshape(4, 4)
    q = rng.uniform(-np.pi, np.pi, (starts, robot.n))
    moving = list(range(robot.n))
    if held is not None:
        q[:, held[0]] = held[1]
        moving.remove(held[0])
    for _ in range(60):
        F = ref.fk(robot, q)
        e_p = target[:3, 3] - F[:, :3, 3]
        e_r = 0.5 * sum(ref.cross(F[:, :3, i], target[:3, i]) for i in range(3))
        e = np.concatenate([e_p, e_r], axis=1)
        J = ref.jacobian0(robot, q)[:, :, moving]
        JT = np.swapaxes(J, 1, 2)
        rhs = np.einsum("nij,nj->ni", JT, e)[..., None]
        step = np.linalg.solve(JT @ J + damping * np.eye(len(moving)), rhs)[..., 0]
        q[:, moving] += step
    F = ref.fk(robot, q)
    converged = np.abs(F.reshape(starts, 16) - T).max(axis=1) < 1e-9
    distinct: list[np.ndarray] = []
    for candidate in q[converged]:
        if all(np.abs(_wrap(candidate - d)).max() > 1e-5 for d in distinct):
            distinct.append(candidate)
    return distinct


def solution_count(
    robot: NumericRobot, backend: Backend, manifest: dict[str, Signature], samples: int
) -> list[Row]:
    """The closed form's reachable branches (status != -3) against the numerical search."""
    if "ik" not in manifest or takes_parameter(manifest) or backend.precision != "double":
        return []
    search_poses = max(1, round(SEARCH_PER_SAMPLE * samples))
    _, T = poses(robot, search_poses, seed=13)
    result = backend.call("ik", manifest["ik"], {"T": T})
    mismatches = 0
    for i in range(search_poses):
        branches = result.outputs["q"][i][result.outputs["status"][i] != -3]
        closed: list[np.ndarray] = []
        for b in branches:
            if all(np.abs(_wrap(b - d)).max() > 1e-5 for d in closed):
                closed.append(b)
        numeric = numerical_solutions(robot, T[i], SEARCH_STARTS)
        missing = [d for d in numeric if all(np.abs(_wrap(d - b)).max() > 1e-5 for b in closed)]
        mismatches += int(len(missing) > 0 or len(numeric) > len(closed))
    return [
        Row(
            "ik",
            backend.name,
            "no solution beyond the closed form's",
            float(mismatches),
            0.0,
            f"{search_poses} poses x {SEARCH_STARTS} Newton starts",
        )
    ]


def _aligned_wrist(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    """q5 that aligns axes 4 and 6 of a spherical wrist given as a URDF (no DH theta5)."""
    return aligned(robot, q, 4)


def aligned(robot: NumericRobot, q: np.ndarray, joint: int) -> np.ndarray:
    """The value of `joint` that aligns the axes on either side of it (joint - 1 and
    joint + 1): their dot product is cos(q + phi), phi read off at q = 0 and q = pi/2. For a
    DH robot this is -theta; a URDF's chain has no DH offsets to read it from."""
    dots = []
    for value in (0.0, np.pi / 2):
        trial = q.copy()
        trial[:, joint] = value
        axes, _ = ref.joint_axes(robot, ref.frames(robot, trial))
        dots.append(np.einsum("ni,ni->n", axes[:, joint - 1], axes[:, joint + 1]))
    return -np.arctan2(-dots[1], dots[0])
