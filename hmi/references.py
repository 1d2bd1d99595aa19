"""Joint references for the page's simulation, for any robot: the thesis step, the cubic and
the ellipse, sampled at the 1 kHz control instants over the run's duration.

The PUMA 560 gets the thesis' own (sim/references.py): the step of every joint by 2 rad clamped
5° inside the limits, the cubic to that target, and the thesis ellipse shifted into the
workspace with the tool's z along +x, tracked by ik_nearest. Home and the margins kept from the
limits are sim's (sim.references.home, limit_margins). Any other robot gets the same
constructions about a home configuration inside its limits: the step and the cubic from home
(2 rad, or half the travel of a prismatic joint, clamped inside the limits), and the thesis
ellipse's shape centred on the tool position of a well-conditioned in-limit configuration,
with that configuration's orientation, mapped to joints by ik_nearest branch tracking.

A run from the arm's current pose q0 (the page's): the step and the cubic start at q0 instead
of home and go to the same target; the ellipse, a Cartesian path that starts where it starts,
is preceded by an approach, a cubic from q0 at rest to the ellipse's first sample and velocity
(at least APPROACH_MIN long: the arm at rest must still reach the path's speed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from hmi import thesis
from hmi.robots import RobotModel

CONTROL_PERIOD = 1e-3  # s
KINDS = {"step": "thesis step", "cubic": "cubic trajectory", "ellipse": "ellipse"}
MAX_JUMP = 0.05  # rad (or m) between consecutive IK samples: more is a branch jump
ELLIPSE_CENTRE = np.array([0.2, 0.1, -0.07])  # centre of the thesis ellipse's shape (m)
CANDIDATES = 64  # random configurations tried as the centre of a generic ellipse
SEED = 9
APPROACH_SPEED = 1.0  # rad/s (or m/s), about the approach's peak joint speed
APPROACH_MIN, APPROACH_MAX = 0.5, 3.0  # s, bounds of the approach's duration


@dataclass(frozen=True)
class Reference:
    """q, qd, qdd (K, n) at t (K,), a title for the page and notes on what was adjusted."""

    title: str
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    notes: list[str] = field(default_factory=list)


def margins(model: RobotModel) -> np.ndarray:
    """Per joint, the distance kept from the limits: 5° or 5% of a prismatic joint's travel."""
    return thesis.margins(model)


def home(model: RobotModel) -> np.ndarray:
    """Zero clamped inside the limits (the PUMA's home is zero)."""
    return thesis.home(model)


def ready(model: RobotModel) -> np.ndarray:
    """The page's starting pose: elbow bent and q5 clear of the wrist singularity, in limits."""
    q = home(model) + np.array([0.0, 0.4, -0.8, 0.0, 0.7, 0.0] + [0.0] * (model.nq - 6))[: model.nq]
    mid = 0.5 * (model.lower + model.upper)
    m = margins(model)
    return np.clip(np.where(model.prismatic, mid, q), model.lower + m, model.upper - m)


def step_target(model: RobotModel) -> np.ndarray:
    """Home plus the thesis' 2 rad (half the travel for prismatic joints), inside the limits."""
    height = np.where(model.prismatic, 0.5 * (model.upper - model.lower), thesis.STEP_HEIGHT)
    m = margins(model)
    return np.clip(home(model) + height, model.lower + m, model.upper - m)


def samples(duration: float) -> np.ndarray:
    """The control instants 0, 1 ms, ..., duration."""
    return np.arange(round(duration / CONTROL_PERIOD) + 1) * CONTROL_PERIOD


def start_of(model: RobotModel, q0: tuple[float, ...] | None) -> np.ndarray:
    """Where a joint reference starts: the given pose, or home (the thesis' start) for None."""
    return home(model) if q0 is None else np.array(q0, dtype=float)


@lru_cache(maxsize=8)  # a page's run asks once per chunk with the same q0
def reference(
    model: RobotModel, kind: str, duration: float, q0: tuple[float, ...] | None = None
) -> Reference:
    """The reference of a kind ('step', 'cubic', 'ellipse') over [0, duration] (cached).

    q0 None: the thesis' runs, the step and the cubic from home, the ellipse from its first
    sample. q0 given (the arm's current pose): the step and the cubic start at q0; the ellipse
    begins with an approach from q0 to its first sample (approach()).
    """
    t = samples(duration)
    start, target = start_of(model, q0), step_target(model)
    origin = "" if q0 is None else " from the current pose"
    if kind == "step":
        step_time = thesis.STEP_TIME if duration >= 2 * thesis.STEP_TIME else duration / 4
        q = np.where((t >= step_time)[:, None], target, start)
        zero = np.zeros_like(q)
        title = f"step at t = {step_time:g} s{origin} to {_text(model, target)}"
        return Reference(title, t, q, zero, zero.copy(), _clamp_notes(model, target))
    if kind == "cubic":
        t0 = min(0.5, 0.1 * duration)
        q, qd, qdd = thesis.cubic(t, start, target, t0, 0.5 * duration)
        title = f"cubic over [{t0:g}, {t0 + 0.5 * duration:g}] s{origin} to {_text(model, target)}"
        return Reference(title, t, q, qd, qdd)
    if kind == "ellipse":
        path = _ellipse_path(model, duration)
        return path if q0 is None else approach(model, path, start)
    raise ValueError(f"unknown reference {kind!r}")


def approach_time(distance: float) -> float:
    """Length of the approach for the largest joint distance: about APPROACH_SPEED at peak,
    between APPROACH_MIN and APPROACH_MAX, rounded up to a multiple of 0.1 s."""
    seconds = min(max(1.5 * distance / APPROACH_SPEED, APPROACH_MIN), APPROACH_MAX)
    return math.ceil(round(seconds * 10, 6)) / 10


def approach(model: RobotModel, path: Reference, start: np.ndarray) -> Reference:
    """The path delayed by an approach: over [0, t_a] a cubic from `start` at rest to the path's
    first sample with the path's first velocity (Hermite), then the path from its start. The
    run keeps its duration, so the path's last t_a seconds are left out."""
    t = path.t
    goal, velocity = path.q[0], path.qd[0]
    t_a = approach_time(float(np.abs(goal - start).max()))
    k_a = min(round(t_a / CONTROL_PERIOD), len(t))
    s = (t[:k_a] / t_a)[:, None]
    delta = goal - start
    q = start + delta * (3.0 * s**2 - 2.0 * s**3) + t_a * velocity * (s**3 - s**2)
    qd = delta * (6.0 * s - 6.0 * s**2) / t_a + velocity * (3.0 * s**2 - 2.0 * s)
    qdd = delta * (6.0 - 12.0 * s) / t_a**2 + velocity * (6.0 * s - 2.0) / t_a
    rest = len(t) - k_a
    title = (
        f"approach from the current pose to the ellipse's start over [0, {t_a:g}] s, "
        f"then the {path.title} (from t = {t_a:g} s)"
    )
    note = (
        f"the arm first moves to the start of the ellipse: a cubic from the current pose, "
        f"{_text(model, start)}, to {_text(model, goal)} over {t_a:g} s"
    )
    return Reference(
        title,
        t,
        np.concatenate([q, path.q[:rest]]),
        np.concatenate([qd, path.qd[:rest]]),
        np.concatenate([qdd, path.qdd[:rest]]),
        [note, *path.notes],
    )


@lru_cache(maxsize=8)
def _ellipse_path(model: RobotModel, duration: float) -> Reference:
    """The ellipse as joints over [0, duration], starting on its first sample (cached)."""
    t = samples(duration)
    return _thesis_ellipse(model, t) if model.name == thesis.THESIS_ROBOT else _ellipse(model, t)


def _thesis_ellipse(model: RobotModel, t: np.ndarray) -> Reference:
    """The thesis ellipse shifted into the PUMA's workspace (sim/references.py)."""
    q, qd, qdd, notes = thesis.thesis_ellipse(model, t)
    offset = thesis.CARTESIAN_OFFSET.tolist()
    title = f"thesis ellipse shifted by {offset} m, tool z along +x, one turn per 10 s"
    return Reference(title, t, q, qd, qdd, notes)


def track(model: RobotModel, T: np.ndarray, q_start: np.ndarray) -> tuple[np.ndarray, bool]:
    """Branch tracking q_k = ik_nearest(T_k, q_k-1) by batched sweeps (sim's track_branch)."""
    mod = model.module
    q, status = mod.ik_nearest(T, mod.ik_nearest(T[0], q_start)[0])
    for _ in range(thesis.MAX_SWEEPS):
        new, status = mod.ik_nearest(T, np.vstack([q_start, q[:-1]]))
        if np.any(status != 0):
            return q, False
        differ = np.flatnonzero((new != q).any(-1))
        if len(differ) == 0:
            return q, True
        d = int(differ[0])
        q[d] = new[d]
        q[d + 1 :] = mod.ik_nearest(T[d + 1 :], new[d])[0]
    return q, False


def _ellipse(model: RobotModel, t: np.ndarray) -> Reference:
    """The thesis ellipse's shape about a reachable centre with a continuous tracked branch."""
    if not model.has_ik:
        raise ValueError(f"{model.name} has no closed-form ik: no Cartesian reference")
    mod = model.module
    rng = np.random.default_rng(SEED)
    m = margins(model)
    lo, hi = model.lower + 3 * m, model.upper - 3 * m
    candidates = rng.uniform(lo, hi, (CANDIDATES, model.nq))
    above = np.asarray(mod.fk(candidates))[:, 2, 3] > model.base[2, 3]
    if "manipulability" in model.functions:
        w = np.asarray(mod.manipulability(candidates)).reshape(-1)
    else:  # (a SCARA's is not generated) the product of J's singular values, the same measure
        J = np.asarray(mod.jacobian0(candidates))
        w = np.linalg.svd(J, compute_uv=False).prod(axis=-1)
    order = np.lexsort((-w, ~above))  # tool above the base first, then best conditioned
    for q_c in candidates[order]:
        centre = np.asarray(mod.fk(q_c))
        positions, _ = thesis.ellipse(t, centre[:3, 3] - ELLIPSE_CENTRE)
        T = np.tile(centre, (len(t), 1, 1))
        T[:, :3, 3] = positions
        q, ok = track(model, T.reshape(-1, 16), q_c)
        if ok and np.abs(np.diff(q, axis=0)).max(initial=0.0) < MAX_JUMP:
            qd = np.gradient(q, t, axis=0, edge_order=2)
            qdd = np.gradient(qd, t, axis=0, edge_order=2)
            where = np.array2string(centre[:3, 3], precision=3)
            title = f"thesis ellipse shape centred at {where} m, one turn per 10 s"
            return Reference(title, t, q, qd, qdd, ["qd, qdd by central differences of the IK q"])
    raise ValueError(f"no continuous in-limit ellipse found for {model.name}")


def _clamp_notes(model: RobotModel, target: np.ndarray) -> list[str]:
    """Which joints' step targets were clamped inside their limits."""
    raw = home(model) + np.where(model.prismatic, 0.5 * (model.upper - model.lower), 2.0)
    return [
        f"joint {j + 1}: step target clamped to {_value(model, j, target[j])}"
        for j in (int(i) for i in np.flatnonzero(np.abs(raw - target) > 1e-12))
    ]


def _value(model: RobotModel, j: int, value: float) -> str:
    """A joint value with its unit: metres for prismatic joints, degrees otherwise."""
    return f"{value:.3f} m" if model.prismatic[j] else f"{np.rad2deg(value):.1f}°"


def _text(model: RobotModel, q: np.ndarray) -> str:
    """A joint vector in the page's units."""
    return "[" + ", ".join(_value(model, j, float(v)) for j, v in enumerate(q)) + "]"
