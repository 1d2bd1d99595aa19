"""Checks of the closed-form IK of a 7-joint arm with q7 given (ik(T, q_free), ik_nearest):
FK(IK(T, q7)) = T on every reachable branch, the original q among the branches at its own
q7, ik_nearest returning it, the shoulder singularity, poses out of reach and NaN, and a
multi-start Newton search over joints 1-6 (q7 held) on the reference that finds no solution
the closed form misses."""

from __future__ import annotations

import numpy as np

from verify import ik_checks
from verify import reference as ref
from verify.arm_angle_checks import call_ik, pose_errors, rejected_rows, share_row
from verify.backends import Backend, Signature
from verify.checks import Row
from verify.robot_data import NumericRobot

TOL_POSE = ik_checks.TOL_POSE
TOL_MATCH = ik_checks.TOL_MATCH
LEAST_BRANCHES = 4  # both elbow roots, each with at least one root of the shoulder's turn
# The share of poses allowed to miss q: none in double. In float, where the shoulder's turn
# has a double root (the twist equation touches its value) the square-root argument's
# rounding decides whether the root exists, and near q2 = 0 the split between q1 and q3
# loses digits as 1 / sin q2: measured 2 of 2,000 random poses and 1 of 200 at q2 = 0;
# 7 of 10,000 missed q and some over the 1e-3 pose tolerance (worst 1.02e-3).
MISS_SHARE = {"double": 0.0, "float": 0.01}


def free_joint(manifest: dict[str, Signature]) -> int | None:
    """The joint ik takes as a given parameter (q_free), from the manifest, or None."""
    if "ik" not in manifest or manifest["ik"].get("free_parameter") is None:
        return None
    return int(manifest["ik"]["free_parameter"])


def check_free_joint_ik(
    robot: NumericRobot, backend: Backend, manifest: dict[str, Signature], samples: int
) -> list[Row]:
    free = free_joint(manifest)
    if free is None:
        return []
    name, precision = backend.name, backend.precision
    count_poses = ik_checks.POSES_PER_SAMPLE * samples
    q, T = ik_checks.poses(robot, count_poses)
    where = f"{count_poses} poses"
    Q, status, _, count = call_ik(backend, manifest, T, q[:, free])
    reachable, valid = status != -3, status >= 0
    distance = np.abs(ik_checks._wrap(Q - q[:, None, :])).max(axis=2)
    found = (distance < TOL_MATCH[precision]).any(axis=1)
    nearest_error = ik_checks.nearest_errors(backend, manifest, T, q)
    few = float(np.mean(reachable.sum(axis=1) < LEAST_BRANCHES))
    return [
        share_row(
            "ik",
            name,
            f"FK(IK(T, q{free + 1})) = T, reachable",
            pose_errors(robot, Q, T, reachable),
            TOL_POSE[precision],
            MISS_SHARE[precision],
            where,
        ),
        Row(
            "ik",
            name,
            f"{LEAST_BRANCHES} reachable branches in 99% of poses",
            float(few > 0.01),
            0.0,
            f"{1 - few:.1%} of {count_poses}",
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
            "ik",
            name,
            "original q among the branches (share missed)",
            float(np.mean(~found)),
            MISS_SHARE[precision],
            f"{int((~found).sum())} of {where}",
        ),
        *(
            []
            if nearest_error is None
            else [
                _share_row(
                    "ik_nearest", name, "returns the original q", nearest_error, precision, where
                )
            ]
        ),
        Row("ik", name, "no NaN or inf in any output", float((~np.isfinite(Q)).sum()), 0.0, where),
        *rejected_rows(backend, manifest, T[:500]),
        *_shoulder_singular(robot, backend, manifest, free),
    ]


def _shoulder_singular(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    free: int,
    count: int = 200,
) -> list[Row]:
    """q2 = 0 (axes 1 and 3 aligned): the original's branch flagged 1 with FK(IK) = T, and
    ik_nearest keeps q_ref's q1 and so returns q."""
    name, precision = backend.name, backend.precision
    rng = np.random.default_rng(41)
    q = robot.lower + (robot.upper - robot.lower) * rng.random((count, robot.n))
    q[:, 1] = ik_checks.aligned(robot, q, 1)  # axes 1 and 3 aligned
    T = ref.fk(robot, q).reshape(count, 16)
    Q, status, _, _ = call_ik(backend, manifest, T, q[:, free])
    others = [j for j in range(robot.n) if j not in (0, 2)]  # q1 given, q3 takes the rest
    original = np.abs(ik_checks._wrap(Q[:, :, others] - q[:, None, others])).max(axis=2)
    near = original < TOL_MATCH[precision]
    flagged = np.where(near, (status == 1) | (status == -4), False).any(axis=1)
    error = ik_checks.nearest_errors(backend, manifest, T, q)
    where = f"{count} poses with q2 = 0"
    pose = np.zeros(count)
    for k in range(Q.shape[1]):
        mismatch = np.abs(ref.fk(robot, Q[:, k]).reshape(count, 16) - T).max(axis=1)
        pose = np.maximum(pose, np.where(status[:, k] != -3, mismatch, 0.0))
    pose[~np.isfinite(Q).all(axis=(1, 2))] = np.inf
    return [
        Row(
            "ik",
            name,
            "q2 = 0: its branch status 1 (share missed)",
            float(np.mean(~flagged)),
            MISS_SHARE[precision],
            f"{int((~flagged).sum())} of {where}",
        ),
        _share_row("ik", name, "q2 = 0: FK(IK(T)) = T, finite", pose, precision, where, TOL_POSE),
        *(
            []
            if error is None
            else [_share_row("ik_nearest", name, "q2 = 0: keeps q1, = q", error, precision, where)]
        ),
    ]


def _share_row(
    function: str,
    backend: str,
    check: str,
    errors: np.ndarray,
    precision: str,
    where: str,
    tolerance: dict[str, float] = TOL_MATCH,
) -> Row:
    """share_row with this module's tolerances for the precision."""
    return share_row(
        function, backend, check, errors, tolerance[precision], MISS_SHARE[precision], where
    )


def solution_count(
    robot: NumericRobot, backend: Backend, manifest: dict[str, Signature], samples: int
) -> list[Row]:
    """The closed form's reachable branches against the numerical search with q7 held."""
    free = free_joint(manifest)
    if free is None or backend.precision != "double":
        return []
    search_poses = max(1, round(ik_checks.SEARCH_PER_SAMPLE * samples))
    q_true, T = ik_checks.poses(robot, search_poses, seed=13)
    Q, status, _, _ = call_ik(backend, manifest, T, q_true[:, free])
    mismatches = total = 0
    for i in range(search_poses):
        closed = Q[i][status[i] != -3]
        numeric = ik_checks.numerical_solutions(
            robot, T[i], ik_checks.SEARCH_STARTS, held=(free, q_true[i, free]), damping=1e-9
        )
        total += len(numeric)
        missing = [
            d for d in numeric if all(np.abs(ik_checks._wrap(d - b)).max() > 1e-5 for b in closed)
        ]
        mismatches += int(len(missing) > 0)
    return [
        Row(
            "ik",
            backend.name,
            "no solution beyond the closed form's",
            float(mismatches),
            0.0,
            f"{search_poses} poses x {ik_checks.SEARCH_STARTS} Newton starts ({total} found)",
        ),
    ]
