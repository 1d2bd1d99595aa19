"""Joint references (q, qd, qdd sampled at the control instants) for the thesis experiments.

(a) the thesis joint step (every joint at home before 1.5 s, 2 rad after; home is zero, the
PUMA's, clamped inside the limits), with a report of the joints whose target leaves the limits
and a handled variant clamped into the limits (5 deg, or 5% of a prismatic joint's travel);
(b) a cubic joint trajectory with zero end velocities; (c) Cartesian paths mapped to joints by
the generated closed-form IK with branch tracking: the start solution is the one nearest to
the start configuration, each later sample's the one nearest to the previous sample's
(ik_nearest). Its qd is the exact J^-1 xdot (generated jacobian_inverse; the orientation is
fixed, so the angular velocity is 0) rather than a difference of IK samples; qdd is the central
difference of that qd (numpy.gradient, second order at the ends too): the generated model has
no Jacobian derivative, and differencing the smooth exact qd once has an O(h^2) error of about
1e-7 relative at h = 1 ms, far below any tracking error, whereas differencing q twice would
amplify rounding by 1/h^2. A cross-check that the central difference of the IK q agrees with
that qd catches a branch or 2 pi jump of the tracking.

The joint references suit any robot (sim.robot.SimRobot). The Cartesian paths, their offset and
tool orientation are the thesis' for the PUMA 560 (the default robot of the IK functions here),
whose workspace they were shifted into.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from sim.robot import SimRobot, resolve

STEP_TIME = 1.5  # s, thesis reference 1
STEP_HEIGHT = 2.0  # rad, thesis reference 1
LIMIT_MARGIN = np.deg2rad(5.0)  # rad kept from each limit by the handled step target
PRISMATIC_MARGIN = 0.05  # fraction of a prismatic joint's travel kept from each limit instead
EXP_TIME_SCALE = 0.02  # the reachable exponential runs the thesis curve 50 times slower
ELLIPSE_PERIOD = 10.0  # s for one turn of the thesis ellipse
R_TOOL = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # tool z along +x
# m, shift of both thesis Cartesian paths into the workspace. As printed, no sample of the
# ellipse has an in-limit solution with any orientation tried. Along a shift of [0.3, 0, 0.2]
# every sample has one, but the branch nearest the home pose meets the q2 = -45 deg limit at
# t = 3.54 s and the tracked solution jumps to the other elbow (q2 by 115 deg in one sample).
# Along this shift the tracked branch of both paths stays continuous and at least 24 deg
# inside every joint limit (grid search, 5 cm steps).
CARTESIAN_OFFSET = np.array([0.4, 0.0, -0.1])
ORIENTATION = R_TOOL  # fixed tool orientation of the Cartesian references
MAX_SWEEPS = 20  # batched branch-tracking sweeps before falling back to one call per sample
CONTINUITY_TOL = 1e-3  # rad/s, allowed gap between J^-1 xdot and the difference of the IK q

PathFunction = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
"""t (s) -> (position (K, 3) m, velocity (K, 3) m/s) in the base frame."""


@dataclass
class Reference:
    """A joint reference sampled at t, with the Cartesian path it came from if any."""

    name: str
    title: str
    t: np.ndarray  # (K,) s
    q: np.ndarray  # (K, n) rad
    qd: np.ndarray  # (K, n) rad/s
    qdd: np.ndarray  # (K, n) rad/s^2
    position: np.ndarray | None = None  # (K, 3) m, the desired tool position
    notes: list[str] = field(default_factory=list)


def limit_margins(robot: SimRobot | None = None) -> np.ndarray:
    """Per joint, the distance the handled targets keep from the limits (rad or m)."""
    model = resolve(robot)
    travel = model.upper - model.lower
    return np.where(model.prismatic, PRISMATIC_MARGIN * travel, LIMIT_MARGIN)


def home(robot: SimRobot | None = None) -> np.ndarray:
    """Zero clamped inside the limits by limit_margins: the thesis' start (zero for the PUMA)."""
    model = resolve(robot)
    margin = limit_margins(model)
    return np.clip(np.zeros(model.nq), model.lower + margin, model.upper - margin)


def limit_report(
    target: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    prismatic: np.ndarray | None = None,
) -> list[str]:
    """One line per joint whose target lies outside [lower, upper] (prismatic ones in m)."""
    lines = []
    linear = np.zeros(len(target), bool) if prismatic is None else np.asarray(prismatic, bool)
    for j, (value, lo, hi) in enumerate(zip(target, lower, upper, strict=True)):
        if lo <= value <= hi:
            continue
        if linear[j]:
            shown = f"target {value:.3f} m is outside its limits [{lo:.3f}, {hi:.3f}] m"
        else:
            shown = (
                f"target {np.rad2deg(value):.1f} deg is outside its limits "
                f"[{np.rad2deg(lo):.0f}, {np.rad2deg(hi):.0f}] deg"
            )
        lines.append(f"joint {j + 1}: {shown}")
    return lines


def clamp_target(
    target: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    margin: float | np.ndarray = LIMIT_MARGIN,
) -> np.ndarray:
    """The target clamped into [lower + margin, upper - margin] per joint."""
    return np.clip(target, lower + margin, upper - margin)


def step_reference(
    t: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    clamp: bool = True,
    step_time: float = STEP_TIME,
    height: float = STEP_HEIGHT,
    start: np.ndarray | None = None,
    margin: float | np.ndarray = LIMIT_MARGIN,
    prismatic: np.ndarray | None = None,
) -> Reference:
    """Thesis reference 1 from start (default zero) to height, clamped into the limits by margin
    unless not clamp (qd_des = qdd_des = 0: the step's derivative is not a signal)."""
    raw = np.full(len(lower), height)
    target = clamp_target(raw, lower, upper, margin) if clamp else raw
    before = np.zeros(len(lower)) if start is None else np.asarray(start, dtype=float)
    q = np.where((t >= step_time)[:, None], target, before)
    zero = np.zeros_like(q)
    if clamp:
        name, title = "step", f"joint step to {height:g} rad clamped into the limits"
        notes = [
            f"step: joint {j + 1} target clamped to " + _joint_value(target[j], prismatic, j)
            for j in np.flatnonzero(target != raw)
        ]
    else:
        name, title = "step_raw", f"joint step to {height:g} rad as printed (leaves the limits)"
        notes = [f"step_raw: {line}" for line in limit_report(raw, lower, upper, prismatic)]
    return Reference(name, title, t, q, zero, zero.copy(), notes=notes)


def _joint_value(value: float, prismatic: np.ndarray | None, j: int) -> str:
    """A joint value in m for a prismatic joint, in deg otherwise."""
    if prismatic is not None and prismatic[j]:
        return f"{value:.3f} m"
    return f"{np.rad2deg(value):.1f} deg"


def cubic(
    t: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray, t_start: float, duration: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, qd, qdd of q_start + (q_goal - q_start)(3 s^2 - 2 s^3), s = (t - t_start)/duration.

    Held at q_start before and at q_goal after; the velocity is zero at both ends.
    """
    s = np.clip((t - t_start) / duration, 0.0, 1.0)[:, None]
    moving = ((t >= t_start) & (t < t_start + duration))[:, None]
    delta = np.asarray(q_goal) - np.asarray(q_start)
    q = q_start + delta * (3.0 * s**2 - 2.0 * s**3)
    qd = delta * (6.0 * s - 6.0 * s**2) / duration
    qdd = np.where(moving, delta * (6.0 - 12.0 * s) / duration**2, 0.0)
    return q, qd, qdd


def cubic_reference(
    t: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray, t_start: float, duration: float
) -> Reference:
    """Thesis reference 2: a cubic from q_start to q_goal over [t_start, t_start + duration]."""
    q, qd, qdd = cubic(t, q_start, q_goal, t_start, duration)
    title = f"cubic joint trajectory over [{t_start:g}, {t_start + duration:g}] s"
    return Reference("cubic", title, t, q, qd, qdd)


def poses(positions: np.ndarray, rotation: np.ndarray = ORIENTATION) -> np.ndarray:
    """Row-major 4x4 poses (K, 16) with the fixed rotation at the given positions."""
    T = np.tile(np.eye(4), (len(positions), 1, 1))
    T[:, :3, :3] = rotation
    T[:, :3, 3] = positions
    return T.reshape(-1, 16)


def reachable(
    positions: np.ndarray, rotation: np.ndarray = ORIENTATION, robot: SimRobot | None = None
) -> np.ndarray:
    """Per sample: True when the robot's IK has at least one valid in-limit solution."""
    _, _, count = resolve(robot).module.ik(poses(positions, rotation))
    return np.asarray(count) > 0


def workspace_report(
    name: str,
    t: np.ndarray,
    positions: np.ndarray,
    robot: SimRobot | None = None,
    reach: float | None = None,
) -> list[str]:
    """Where a Cartesian path has no in-limit IK solution (fixed orientation) or, when a reach
    from the shoulder is given (the shoulder at the base origin, as the PUMA's), is too far."""
    ok = reachable(positions, robot=robot)
    distance = np.linalg.norm(positions, axis=-1)
    lines = [f"{name}: {100 * ok.mean():.1f}% of {len(t)} samples have an in-limit IK solution"]
    if not ok.all():
        first = int(np.argmin(ok))
        lines.append(
            f"{name}: first sample without one at t = {t[first]:.3f} s, p = "
            f"{np.array2string(positions[first], precision=3)} m"
        )
        if ok.any():
            inside = np.flatnonzero(ok)
            lines.append(
                f"{name}: reachable only between t = {t[inside[0]]:.3f} s and "
                f"t = {t[inside[-1]]:.3f} s"
            )
    if reach is None:
        return lines
    far = distance > reach
    if far.any():
        lines.append(
            f"{name}: beyond the {reach:.3f} m reach from the shoulder from "
            f"t = {t[int(np.argmax(far))]:.3f} s on (|p| = {distance[-1]:.2f} m at "
            f"t = {t[-1]:g} s)"
        )
    return lines


def ellipse(t: np.ndarray, offset: np.ndarray = CARTESIAN_OFFSET) -> tuple[np.ndarray, np.ndarray]:
    """Thesis 5.5 reference 1, X = 0.1 cos s + 0.2, Y = 0.12 sin s + 0.1, Z = 0.05 cos s - 0.07
    with s = 2 pi t / ELLIPSE_PERIOD, plus offset: positions and velocities (m, m/s)."""
    w = 2 * np.pi / ELLIPSE_PERIOD
    s = w * t
    p = np.stack([0.1 * np.cos(s) + 0.2, 0.12 * np.sin(s) + 0.1, 0.05 * np.cos(s) - 0.07], -1)
    v = w * np.stack([-0.1 * np.sin(s), 0.12 * np.cos(s), -0.05 * np.sin(s)], -1)
    return p + offset, v


def thesis_ellipse(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Thesis Cartesian reference 1 as printed, one turn per 10 s (examples/ reading)."""
    return ellipse(t, np.zeros(3))


def shifted_ellipse(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The thesis ellipse shifted by CARTESIAN_OFFSET into the reachable workspace."""
    return ellipse(t, CARTESIAN_OFFSET)


def thesis_exponential(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Thesis Cartesian reference 2 as printed: X = 0.2 e^0.002t, Y = 0.22 e^0.002t, Z = 1.5 t."""
    g = np.exp(0.002 * t)
    p = np.stack([0.2 * g, 0.22 * g, 1.5 * t], -1)
    v = np.stack([0.0004 * g, 0.00044 * g, np.full_like(t, 1.5)], -1)
    return p, v


def slow_exponential(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The thesis curve run EXP_TIME_SCALE times as fast and shifted: reachable for 10 s."""
    p, v = thesis_exponential(EXP_TIME_SCALE * t)
    return p + CARTESIAN_OFFSET, EXP_TIME_SCALE * v


def track_branch(
    name: str, t: np.ndarray, T: np.ndarray, q_home: np.ndarray, robot: SimRobot | None = None
) -> np.ndarray:
    """q_k = ik_nearest(T_k, q_k-1), q_-1 = q_home, for every sample (the robot's ik_nearest).

    Solved by batched sweeps rather than one call per sample: a sweep evaluates
    ik_nearest(T, [q_home, q_0..q_K-2]) for the current candidate q. Where it agrees with q up to
    sample d - 1, those samples satisfy the recursion exactly (by induction) and the sweep's value
    at d is exact too; the candidate after d is then re-seeded with the solutions nearest to it.
    A sweep that changes nothing proves q exact; each sweep fixes one branch hand-over, so few
    are needed. One call per sample is the fallback after MAX_SWEEPS sweeps.
    """
    ik_nearest = resolve(robot).module.ik_nearest
    q, status = ik_nearest(T, ik_nearest(T[0], q_home)[0])
    for _ in range(MAX_SWEEPS):
        new, status = ik_nearest(T, np.vstack([q_home, q[:-1]]))
        _check_status(name, t, status)
        differ = np.flatnonzero((new != q).any(-1))
        if len(differ) == 0:
            return q
        d = int(differ[0])
        q[d] = new[d]
        q[d + 1 :] = ik_nearest(T[d + 1 :], new[d])[0]
    previous = q_home
    for k in range(len(t)):
        q[k], code = ik_nearest(T[k], previous)
        _check_status(name, t[k : k + 1], np.atleast_1d(code))
        previous = q[k]
    return q


def _check_status(name: str, t: np.ndarray, status: np.ndarray) -> None:
    """Raise at the first sample for which ik_nearest found no valid solution."""
    if np.any(status != 0):
        k = int(np.argmax(status != 0))
        raise ValueError(f"{name}: ik_nearest status {status[k]} at t = {t[k]:.3f} s")


def cartesian_reference(
    name: str,
    title: str,
    t: np.ndarray,
    path: PathFunction,
    q_home: np.ndarray,
    robot: SimRobot | None = None,
) -> Reference:
    """Joint reference tracking a Cartesian path by ik_nearest branch tracking (module doc)."""
    model = resolve(robot)
    positions, velocities = path(t)
    if not reachable(positions, robot=model).all():
        raise ValueError("; ".join(workspace_report(name, t, positions, model)))
    q = track_branch(name, t, poses(positions), np.asarray(q_home, dtype=float), model)
    jinv, status = model.module.jacobian_inverse(q)
    if np.any(status != 0):
        raise ValueError(f"{name}: singular Jacobian at t = {t[int(np.argmax(status != 0))]} s")
    twist = np.concatenate([velocities, np.zeros_like(velocities)], -1)
    qd = np.einsum("kij,kj->ki", jinv, twist)
    qdd = np.gradient(qd, t, axis=0, edge_order=2)
    gap = float(np.abs(np.gradient(q, t, axis=0, edge_order=2) - qd).max())
    if gap > CONTINUITY_TOL:
        raise ValueError(f"{name}: IK samples jump (|dq/dt - J^-1 xdot| = {gap:.2e} rad/s)")
    fk_error = float(np.abs(model.tool_position(q) - positions).max())
    notes = [
        f"{name}: start branch nearest to q = {np.array2string(q_home, precision=2)}, "
        f"max |fk(q_des) - p_des| = {fk_error:.1e} m, max |dq/dt - J^-1 xdot| = "
        f"{gap:.1e} rad/s"
    ]
    return Reference(name, title, t, q, qd, qdd, positions, notes)
