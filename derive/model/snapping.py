"""Exact numbers from approximate files: a number written within a tolerance of an exact
value (an angle of a multiple of 15 degrees, a length of zero, a product of inertia of zero
beside the moments) is taken as that value, so that a vendor's rounding noise (pi/2 printed
as 1.57079632679, 1e-17 written for 0) does not make a textbook arm a general one. Each snap
is recorded with the field, the number as written and the value taken; `change` measures
what all of them together do to fk, A and G over the joint limits, numerically, against the
model with the numbers as written (`--no-snap` keeps those)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from derive.model.robot import Placement, Robot

# An angle this close to a multiple of 15 degrees is taken as it: a datasheet's 1.5708 is
# 3.7e-6 rad off pi/2; 1e-5 rad moves a point 1 m away by 10 micrometres, below an arm's
# repeatability. A length below 1e-9 m is 0 (exporters write 1e-17 for a zero), and so is a
# product of inertia below 1e-9 of the link's largest moment. A moment or product below
# m GYRATION^2 is 0 too: a radius of gyration below a micrometre is a point mass (exporters
# write a point mass as ixx = -5.4e-20, iyy = 4.1e-18), and it moves A by that much at most.
ANGLE = 1e-5
LENGTH = 1e-9
INERTIA_PRODUCT = 1e-9
GYRATION = 1e-6
STEP_DEGREES = 15
STEP = math.pi * STEP_DEGREES / 180
SAMPLES = 256  # configurations over the joint limits where the change is measured
SEED = 20261221


@dataclass(frozen=True)
class Snap:
    """One number taken as an exact value: where, as written, as taken."""

    field: str
    written: str
    exact: str


@dataclass(frozen=True)
class SnapReport:
    """The snaps of one robot and the largest change they make together, against the model
    with the numbers as written: fk's position (m) and rotation (rad); A and G relative to
    the larger of 1 and their largest entry over the samples (as the harness compares)."""

    snaps: tuple[Snap, ...]
    fk_position: float
    fk_rotation: float
    mass_matrix: float
    gravity: float

    def record(self) -> dict[str, object]:
        """The manifest's entry (JSON): the tolerances (which the harness applies to the
        file's numbers itself), each snap and the change."""
        return {
            "tolerances": {
                "angle_rad": ANGLE,
                "length_m": LENGTH,
                "inertia_product": INERTIA_PRODUCT,
                "gyration_m": GYRATION,
            },
            "numbers": [
                {"field": s.field, "written": s.written, "exact": s.exact} for s in self.snaps
            ],
            "largest_change": {
                "fk_position_m": self.fk_position,
                "fk_rotation_rad": self.fk_rotation,
                "mass_matrix_relative": self.mass_matrix,
                "gravity_relative": self.gravity,
            },
        }


@dataclass
class SnapLog:
    """The snaps made while reading one file (none when not `enabled`)."""

    enabled: bool = True
    snaps: list[Snap] = field(default_factory=list)

    def angle_step(self, k: int, remainder: float, where: str, written: str) -> bool:
        """Whether an angle is taken as k * 15 degrees: its remainder from it (computed
        exactly by the caller, 0 for an angle written exactly) is nonzero and below ANGLE."""
        if not self.enabled or remainder == 0 or abs(remainder) >= ANGLE:
            return False
        self.snaps.append(Snap(where, written, "0" if k == 0 else f"{k * STEP_DEGREES}deg"))
        return True

    def zero(self, value: float, limit: float, where: str, written: str) -> bool:
        """Whether a nonzero `value` below `limit` in magnitude is taken as 0."""
        if not self.enabled or value == 0 or abs(value) >= limit:
            return False
        self.snaps.append(Snap(where, written, "0"))
        return True


def nearest_step(value: float) -> int:
    """The multiple of 15 degrees nearest an angle (rad); 0 for one too large to be near any
    (its remainder from 0 is then the angle itself, never snapped)."""
    if not abs(value) < 1e6:
        return 0
    return round(value / STEP)


def report(snapped: Robot, written: Robot | None, snaps: Sequence[Snap]) -> SnapReport:
    """The snaps and their change to fk, A and G (NaN when the model as written could not be
    built)."""
    if written is None or written.n != snapped.n:
        nan = float("nan")
        return SnapReport(tuple(snaps), nan, nan, nan, nan)
    rng = np.random.default_rng(SEED)
    lower = np.array([float(link.limits[0]) for link in snapped.links])
    upper = np.array([float(link.limits[1]) for link in snapped.links])
    q = rng.uniform(lower, upper, (SAMPLES, snapped.n))
    a, b = _Numeric(snapped), _Numeric(written)
    Ta, Tb = a.tool(q), b.tool(q)
    position = float(np.abs(Ta[:, :3, 3] - Tb[:, :3, 3]).max())
    # the angle of Ra^T Rb from its skew part and its trace (acos alone loses half the
    # digits near 0)
    relative = np.swapaxes(Ta[:, :3, :3], 1, 2) @ Tb[:, :3, :3]
    skew = relative - np.swapaxes(relative, 1, 2)
    sine = np.linalg.norm(np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], 1), axis=1) / 2
    cosine = (np.trace(relative, axis1=1, axis2=2) - 1) / 2
    rotation = float(np.arctan2(sine, cosine).max())
    (Aa, Ga), (Ab, Gb) = a.dynamics(q), b.dynamics(q)
    return SnapReport(
        tuple(snaps), position, rotation, _relative_change(Aa, Ab), _relative_change(Ga, Gb)
    )


def _relative_change(a: np.ndarray, b: np.ndarray) -> float:
    """max |a - b| over max(1, max |b|), both over every sample: relative to the largest
    entry anywhere, not each sample's own (which is near 0 where G is, an arm held upright,
    so that a sample's share of the change there is as noisy as its distance from it)."""
    return float(np.abs(a - b).max() / max(1.0, float(np.abs(b).max())))


def _rotations(axis: int, angles: np.ndarray) -> np.ndarray:
    """Rotations about a frame axis by each angle, (N, 3, 3)."""
    c, s = np.cos(angles), np.sin(angles)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    R = np.zeros((len(angles), 3, 3))
    R[:, axis, axis] = 1.0
    R[:, i, i], R[:, i, j], R[:, j, i], R[:, j, j] = c, -s, s, c
    return R


def _transforms(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    T = np.zeros((len(R), 4, 4))
    T[:, :3, :3], T[:, :3, 3], T[:, 3, 3] = R, p, 1.0
    return T


def _placement(placement: Placement) -> np.ndarray:
    roll, pitch, yaw = (np.array([float(v)]) for v in placement.rpy)
    R = _rotations(2, yaw) @ _rotations(1, pitch) @ _rotations(0, roll)
    return _transforms(R, np.array([[float(v) for v in placement.xyz]]))[0]


class _Numeric:
    """A robot's fk, mass matrix and gravity torque in floats, over N configurations at
    once (A = sum of m Jv^T Jv + Jw^T R I R^T Jw over the links, G = -sum of m Jv^T g):
    what the snaps change."""

    def __init__(self, robot: Robot) -> None:
        self.n = robot.n
        self.standard = robot.convention == "standard"
        self.base, self.tool_T = _placement(robot.base), _placement(robot.tool)
        self.g = np.array([float(v) for v in robot.gravity])
        links = robot.links
        self.revolute = [link.joint == "revolute" for link in links]
        self.dh = [tuple(float(v) for v in (k.a, k.alpha, k.d, k.theta)) for k in links]
        self.tree = [(float(k.gamma), float(k.b)) for k in links]
        self.parents = robot.parents
        self.paths = [robot.path(i) for i in range(robot.n)]  # the joints that move each link
        self.mass = [float(k.mass) for k in links]
        self.com = [np.array([float(c) for c in k.com]) for k in links]
        self.inertia = []
        for link in links:
            xx, yy, zz, xy, xz, yz = (float(v) for v in link.inertia)
            self.inertia.append(np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))

    def frames(self, q: np.ndarray) -> list[np.ndarray]:
        """The world frames 0..n, each (N, 4, 4)."""
        N = len(q)
        out = [np.broadcast_to(self.base, (N, 4, 4))]
        for j, (a, alpha, d, theta) in enumerate(self.dh):
            angle = theta + q[:, j] if self.revolute[j] else np.full(N, theta)
            offset = np.full(N, d) if self.revolute[j] else d + q[:, j]
            screw_z = _transforms(
                _rotations(2, angle), np.stack([0 * offset, 0 * offset, offset], 1)
            )
            screw_x = _transforms(_rotations(0, np.full(N, alpha)), np.tile([a, 0.0, 0.0], (N, 1)))
            step = screw_z @ screw_x if self.standard else screw_x @ screw_z
            gamma, b = self.tree[j]
            if gamma or b:  # a tree's Rz(gamma) Tz(b) first (Khalil-Kleinfinger)
                turn = _rotations(2, np.full(N, gamma))
                step = _transforms(turn, np.tile([0.0, 0.0, b], (N, 1))) @ step
            out.append(out[self.parents[j] + 1] @ step)
        return out

    def tool(self, q: np.ndarray) -> np.ndarray:
        return self.frames(q)[-1] @ self.tool_T

    def dynamics(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A (N, n, n) and G (N, n)."""
        F = self.frames(q)
        N, n = len(q), self.n
        axes = [F[j] if self.standard else F[j + 1] for j in range(n)]
        A, G = np.zeros((N, n, n)), np.zeros((N, n))
        for i in range(n):
            R = F[i + 1][:, :3, :3]
            com = R @ self.com[i] + F[i + 1][:, :3, 3]
            Jv, Jw = np.zeros((N, 3, n)), np.zeros((N, 3, n))
            for j in self.paths[i]:  # a tree's other branches do not move link i
                z, o = axes[j][:, :3, 2], axes[j][:, :3, 3]
                if self.revolute[j]:
                    Jv[:, :, j], Jw[:, :, j] = np.cross(z, com - o), z
                else:
                    Jv[:, :, j] = z
            inertia = R @ self.inertia[i] @ np.swapaxes(R, 1, 2)
            Jv_t = np.swapaxes(Jv, 1, 2)
            A += self.mass[i] * Jv_t @ Jv + np.swapaxes(Jw, 1, 2) @ inertia @ Jw
            G -= self.mass[i] * Jv_t @ self.g
        return A, G
