"""Test configurations: random in-limit samples plus named edge cases."""

from __future__ import annotations

import numpy as np

from verify import reference as ref
from verify.robot_data import NumericRobot


def random_configurations(robot: NumericRobot, count: int, seed: int = 0) -> np.ndarray:
    """Uniform samples within the joint limits (seeded: the same every run)."""
    rng = np.random.default_rng(seed)
    return robot.lower + (robot.upper - robot.lower) * rng.random((count, robot.n))


def edge_configurations(robot: NumericRobot) -> dict[str, np.ndarray]:
    """Named edge cases: zero (clipped into the limits), the limits, their midpoint."""
    zero = np.clip(np.zeros(robot.n), robot.lower, robot.upper)
    return {
        "zero": zero,
        "lower limits": robot.lower.copy(),
        "upper limits": robot.upper.copy(),
        "mid-range": (robot.lower + robot.upper) / 2,
    }


def rpy_singular_configurations(robot: NumericRobot, count: int, seed: int = 1) -> np.ndarray:
    """In-limit configurations where the tool x axis is vertical (pitch = +-pi/2), found by
    Gauss-Newton on the residual (R00, R10) of the reference fk from random starts."""
    rng = np.random.default_rng(seed)
    found = []
    for q in random_configurations(robot, 8 * count, seed=seed + int(rng.integers(1000))):
        for _ in range(30):
            r = _residual(robot, q)
            if np.abs(r).max() < 1e-15:
                break
            h = 1e-7
            J = np.stack(
                [
                    (_residual(robot, q + h * e) - _residual(robot, q - h * e)) / (2 * h)
                    for e in np.eye(robot.n)
                ],
                axis=1,
            )
            q = np.clip(q - np.linalg.lstsq(J, r, rcond=None)[0], robot.lower, robot.upper)
        if np.abs(_residual(robot, q)).max() < 1e-15:
            found.append(q)
        if len(found) == count:
            break
    return np.array(found).reshape(-1, robot.n)


def _residual(robot: NumericRobot, q: np.ndarray) -> np.ndarray:
    R = ref.fk(robot, q[None])[0]
    return np.array([R[0, 0], R[1, 0]])
