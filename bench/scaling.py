"""Scaling with the number of joints as users meet it: fully general serial chains of
n = 2..12 joints (every twist and offset non-special, prismatic joints mixed in, random
inertias, fixed seed), each generated with the main functions; op counts and generation
time against n, the growth order of each fitted on a log-log scale, and how far the inverse
dynamics' op count is from a straight line in n (it must grow linearly). The chains are
nested (chain n is the first n links of chain 12), so that only n changes from row to row."""

from __future__ import annotations

import json
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from bench.generation import measure

SIZES = tuple(range(2, 13))
FUNCTIONS = (
    "fk",
    "jacobian0",
    "gravity",
    "mass_matrix",
    "inverse_dynamics",
    "forward_dynamics",
)
SEED = 20261215
PRISMATIC_SHARE = 0.25


@dataclass(frozen=True)
class Point:
    """One chain: its joints, the op count of each function and the generation figures."""

    n: int
    joints: str  # e.g. "RRPRR"
    ops: dict[str, int]
    wall_s: float
    peak_rss_mib: float


def random_links(n: int, rng: np.random.Generator) -> list[dict[str, Any]]:
    """n random links: every twist a random angle (radians, 3 decimals), every length and
    offset nonzero (0.02 to 0.4 m), the prismatic joints' theta random too, box-shaped
    bodies (so each inertia satisfies the triangle inequality), the first joint revolute."""
    links: list[dict[str, Any]] = []
    for i in range(n):
        prismatic = i > 0 and rng.random() < PRISMATIC_SHARE
        twist = round(float(rng.uniform(-3, 3)), 3)
        mass = round(float(rng.uniform(0.5, 5.0)), 3)
        sides = rng.uniform(0.05, 0.4, 3)
        xx, yy, zz = (
            mass * (sides[1] ** 2 + sides[2] ** 2) / 12,
            mass * (sides[0] ** 2 + sides[2] ** 2) / 12,
            mass * (sides[0] ** 2 + sides[1] ** 2) / 12,
        )
        links.append(
            {
                "joint": "prismatic" if prismatic else "revolute",
                "alpha": twist,
                "a": round(float(rng.uniform(0.02, 0.4)), 3),
                "d": 0 if prismatic else round(float(rng.uniform(0.02, 0.4)), 3),
                "theta": round(float(rng.uniform(-3, 3)), 3) if prismatic else 0,
                "limits": [0, 0.5] if prismatic else ["-170deg", "170deg"],
                "mass": mass,
                "com": [round(float(c), 3) for c in rng.uniform(-0.2, 0.2, 3)],
                "inertia": [round(float(v), 6) for v in (xx, yy, zz)] + [0, 0, 0],
                "motor_inertia": round(float(rng.uniform(0.0, 0.5)), 3),
            }
        )
    return links


def random_chain(links: list[dict[str, Any]]) -> dict[str, Any]:
    """A robot file (as data) of these links."""
    n = len(links)
    return {
        "name": f"chain{n}",
        "description": f"random {n}-joint serial chain (bench/scaling.py, seed {SEED})",
        "convention": "standard",
        "gravity": [0, 0, -9.81],
        "links": links,
    }


def run(repo: Path, sizes: tuple[int, ...] = SIZES) -> list[Point]:
    """Generate each chain with FUNCTIONS into a temporary folder; op counts and timing."""
    # nested chains: each is the longest one's first n links, so that n alone changes
    links = random_links(max(sizes), np.random.default_rng(SEED))
    points = []
    with tempfile.TemporaryDirectory(prefix="dhgen-bench-scaling-") as tmp:
        for n in sizes:
            chain = random_chain(links[:n])
            robot_file = Path(tmp) / f"chain{n}.yaml"
            robot_file.write_text(yaml.safe_dump(chain, sort_keys=False), encoding="utf-8")
            out = Path(tmp) / f"out{n}"
            generation = measure(robot_file, repo, ("--only", ",".join(FUNCTIONS)), out)
            entry = json.loads((out / "manifest.json").read_text(encoding="utf-8"))[f"chain{n}"]
            ops = {name: f["ops"]["total"] for name, f in entry["functions"].items()}
            joints = "".join(
                "P" if link["joint"] == "prismatic" else "R" for link in chain["links"]
            )
            points.append(Point(n, joints, ops, generation.wall_s, generation.peak_rss_mib))
    return points


def linearity(points: list[Point], function: str = "inverse_dynamics") -> dict[str, float]:
    """How the op count grows with n: the ops each added joint costs (bounded for a linear
    algorithm, growing for a quadratic one) and a least-squares line through all points."""
    n = np.array([p.n for p in points], dtype=float)
    ops = np.array([p.ops[function] for p in points], dtype=float)
    added = np.diff(ops)
    slope, intercept = np.polyfit(n, ops, 1)
    half = len(added) // 2
    return {
        "slope_ops_per_joint": float(slope),
        "intercept": float(intercept),
        "max_added": float(added.max()) if added.size else 0.0,
        "mean_added_first_half": float(added[:half].mean()) if half else 0.0,
        "mean_added_second_half": float(added[half:].mean()) if added.size else 0.0,
    }


def growth_orders(points: list[Point]) -> dict[str, float]:
    """The exponent k of ops ~ n^k for each function, and of the generation time, fitted by
    least squares on log-log over the chains of 4 joints and more (the smaller ones are
    dominated by the zeros of the first links)."""
    large = [p for p in points if p.n >= 4] or points
    n = np.log([p.n for p in large])
    orders = {
        function: float(np.polyfit(n, np.log([max(p.ops[function], 1) for p in large]), 1)[0])
        for function in FUNCTIONS
    }
    orders["generation time"] = float(np.polyfit(n, np.log([p.wall_s for p in large]), 1)[0])
    return orders


def results(repo: Path) -> dict[str, object]:
    """The scaling figures as a JSON-ready dict."""
    start = time.perf_counter()
    points = run(repo)
    return {
        "seed": SEED,
        "functions": list(FUNCTIONS),
        "points": [p.__dict__ for p in points],
        "inverse_dynamics_fit": linearity(points),
        "growth_orders": growth_orders(points),
        "wall_s": time.perf_counter() - start,
    }
