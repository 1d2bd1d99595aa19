"""The numerical inverse kinematics (<robot>_ik_solve.c, and ik_solve of the numpy module)
against the reference fk: the solve rate over reachable poses (the fk of random in-limit q)
from a seed 0.5 rad away on every joint (and, for the benchmark, from the home pose), each
solution's pose and limits checked by the reference, and its statuses on poses out of reach
and on invalid targets."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from verify import reference as ref
from verify.backends import Backend, Signature
from verify.checks import Row
from verify.robot_data import NumericRobot
from verify.samples import random_configurations

OK, E_INVALID_ARGUMENT = 0, -9
FAILURES = {-1: "E_SINGULAR", -4: "E_JOINT_LIMIT", -11: "E_NOT_CONVERGED"}
SEED_OFFSET = 0.5  # rad, on every revolute joint, with a random sign
STROKE_OFFSET = 0.25  # of the stroke, on every prismatic joint
REQUIRED_RATE = 0.999
# The rate is measured on 5 poses per harness sample, 10,000 at the default 2,000 samples
# (99.9% is a statement about 10,000 poses; the tests' shorter runs check it on fewer). The
# rate from the home pose is the benchmark's (bench/ik_solve.py): a failed solve spends the
# whole budget, which made it the harness's slowest check.
POSES_PER_SAMPLE = 5
# The numpy module runs the same algorithm batched, in double: its rates on 10,000 poses equal
# C double's pose for pose (puma560, scara, panda), at 2 to 10 s a robot, so it gets fewer.
NUMPY_POSES_PER_SAMPLE = 1
# A solution counts when the reference fk of q matches T to this, position (m) and rotation
# angle (rad). ik_solve stops at 1e-10 (double) and 2e-5 (float) by its own fk; the generated
# fk agrees with the reference to about 1e-13 in double, and within 1e-6 m in float
# (24-bit arithmetic over ~100 operations on metre-sized numbers), hence the margins.
POSE_TOL = {"double": 1e-9, "float": 1e-4}
# The joint limits as the C holds them: double within an ulp of the reference's (both round
# "170deg"), float rounded by up to 2.4e-7 rad (|limit| < 2 pi)
LIMIT_SLACK = {"double": 1e-12, "float": 1e-6}


@dataclass(frozen=True)
class SolveRate:
    """Of `count` reachable poses: how many were solved, and the statuses of the rest."""

    count: int
    solved: int
    statuses: dict[str, int]

    @property
    def rate(self) -> float:
        return self.solved / self.count


def pose_errors(robot: NumericRobot, q: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per sample: the position error (m) and rotation angle (rad) of fk(q) against T."""
    F = ref.fk(robot, q)
    position = np.linalg.norm(F[:, :3, 3] - T[:, :3, 3], axis=1)
    Re = T[:, :3, :3] @ np.swapaxes(F[:, :3, :3], 1, 2)
    cosine = np.clip((np.trace(Re, axis1=1, axis2=2) - 1) / 2, -1.0, 1.0)
    skew = [Re[:, 2, 1] - Re[:, 1, 2], Re[:, 0, 2] - Re[:, 2, 0], Re[:, 1, 0] - Re[:, 0, 1]]
    sine = np.linalg.norm(np.stack(skew, axis=1), axis=1) / 2
    return position, np.arctan2(sine, cosine)


def _within_limits(robot: NumericRobot, q: np.ndarray, precision: str) -> np.ndarray:
    slack = LIMIT_SLACK[precision]
    return ((q >= robot.lower - slack) & (q <= robot.upper + slack)).all(axis=1)


def offset_seeds(robot: NumericRobot, q: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """q moved by SEED_OFFSET rad on every revolute joint and STROKE_OFFSET of the stroke on
    every prismatic one, each with a random sign (not clipped: ik_solve clamps its seed)."""
    step = np.where(robot.prismatic, STROKE_OFFSET * (robot.upper - robot.lower), SEED_OFFSET)
    return q + step * rng.choice([-1.0, 1.0], size=q.shape)


def home_seeds(robot: NumericRobot, count: int) -> np.ndarray:
    """The home pose, q = 0 clipped into the limits, for every sample."""
    return np.broadcast_to(np.clip(np.zeros(robot.n), robot.lower, robot.upper), (count, robot.n))


def solve_rate(
    backend: Backend,
    signature: Signature,
    robot: NumericRobot,
    q_true: np.ndarray,
    seeds: np.ndarray,
) -> SolveRate:
    """Solve fk(q_true) from `seeds`: solved when the status is OK, q is within the limits
    and the reference fk of q is the target to POSE_TOL."""
    T = ref.fk(robot, q_true)
    result = backend.call("ik_solve", signature, {"T": T, "q_seed": np.array(seeds)})
    q = result.outputs["q"]
    position, angle = pose_errors(robot, q, T)
    tol = POSE_TOL[backend.precision]
    inside = _within_limits(robot, q, backend.precision)
    good = (result.status == OK) & inside & (position <= tol) & (angle <= tol)
    statuses: dict[str, int] = {}
    for status in result.status[~good]:
        key = "OK, but off" if status == OK else FAILURES.get(int(status), str(int(status)))
        statuses[key] = statuses.get(key, 0) + 1
    return SolveRate(len(q), int(good.sum()), statuses)


def check_ik_solve(
    backend: Backend, signature: Signature, robot: NumericRobot, count: int, seed: int = 11
) -> list[Row]:
    """Rows for the harness: the solve rate from an offset seed (required REQUIRED_RATE),
    poses out of reach (a failure status, q finite and within the
    limits) and invalid targets (E_INVALID_ARGUMENT, q zero)."""
    rng = np.random.default_rng(seed)
    per_sample = NUMPY_POSES_PER_SAMPLE if backend.name == "numpy" else POSES_PER_SAMPLE
    q_true = random_configurations(robot, per_sample * count, seed=seed)
    rate = solve_rate(backend, signature, robot, q_true, offset_seeds(robot, q_true, rng))
    # below 1,000 poses a share of 0.1% is less than one pose: one miss is allowed there
    # (1.5 poses' share, so that the rounding of 1 - 599/600 does not exceed it)
    allowed = max(1.0 - REQUIRED_RATE, 1.5 / len(q_true))
    rows = [
        Row(
            "ik_solve",
            backend.name,
            "solve rate, seed 0.5 rad away (unsolved share)",
            1.0 - rate.rate,
            allowed,
            f"{rate.solved}/{rate.count}; the rest {rate.statuses or 'none'}",
        )
    ]
    rows.append(_out_of_reach(backend, signature, robot, q_true[: min(count, 100)]))
    rows.append(_invalid_targets(backend, signature, robot))
    return rows


def _out_of_reach(
    backend: Backend, signature: Signature, robot: NumericRobot, q_true: np.ndarray
) -> Row:
    """Targets moved 10 m beyond the arm: no OK, q finite and within the limits."""
    T = ref.fk(robot, q_true)
    T[:, :3, 3] += np.array([10.0, 10.0, 10.0])
    result = backend.call("ik_solve", signature, {"T": T, "q_seed": q_true})
    q = result.outputs["q"]
    inside = np.isfinite(q).all(axis=1) & _within_limits(robot, q, backend.precision)
    wrong = (result.status == OK) | ~np.isin(result.status, list(FAILURES)) | ~inside
    return Row(
        "ik_solve",
        backend.name,
        "out of reach: a failure status, q within the limits",
        float(wrong.sum()),
        0.0,
        f"{len(q)} poses",
    )


def _invalid_targets(backend: Backend, signature: Signature, robot: NumericRobot) -> Row:
    """NaN and infinite entries of T and q_seed, a scaled rotation and a wrong last row:
    E_INVALID_ARGUMENT with q zero."""
    cases = []
    for value in (np.nan, np.inf, -np.inf):
        for entry in (0, 11):
            T = np.eye(4)
            T.reshape(-1)[entry] = value
            cases.append((T, np.zeros(robot.n)))
        seed = np.zeros(robot.n)
        seed[-1] = value
        cases.append((np.eye(4), seed))
    scaled = np.eye(4)
    scaled[:3, :3] *= 1.01
    last_row = np.eye(4)
    last_row[3, 0] = 0.5
    cases += [(scaled, np.zeros(robot.n)), (last_row, np.zeros(robot.n))]
    T = np.stack([c[0] for c in cases])
    seeds = np.stack([c[1] for c in cases])
    result = backend.call("ik_solve", signature, {"T": T, "q_seed": seeds})
    wrong = (result.status != E_INVALID_ARGUMENT) | (result.outputs["q"] != 0).any(axis=1)
    return Row(
        "ik_solve",
        backend.name,
        "invalid target or seed: E_INVALID_ARGUMENT, q zero",
        float(wrong.sum()),
        0.0,
        f"{len(cases)} arguments",
    )
