"""The robot a simulation runs on: its generated numpy module, found by name, and its limits.

Any robot with a generated/python/<name>_numpy.py and a robots/<name>.yaml can be simulated; the
PUMA 560 of the thesis' chapter 5 is the default. Joint and torque limits are the generated
module's (LOWER, UPPER, TORQUE_LIMIT, copied there from the robot file); the joint types and the
link geometry come from the robot file.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from types import ModuleType

import numpy as np

from verify.robot_data import read_robot

ROOT = Path(__file__).resolve().parent.parent
PYTHON_DIR = ROOT / "generated" / "python"
ROBOT_DIR = ROOT / "robots"
DEFAULT_ROBOT = "puma560"  # the thesis' robot


@dataclass(frozen=True, eq=False)
class SimRobot:
    """One robot's generated model and the data the simulation needs (hashable by identity)."""

    name: str
    description: str  # the robot file's description line
    module: ModuleType  # generated.python.<name>_numpy
    nq: int
    lower: np.ndarray  # rad or m
    upper: np.ndarray  # rad or m
    tau_max: np.ndarray | None  # N m or N; None when the robot file gives no torque limits
    prismatic: np.ndarray  # bool per joint

    def status_name(self, code: int) -> str:
        """The generated STATUS name of a status code, '?' for an unknown one."""
        names = {int(value): str(key) for key, value in self.module.STATUS.items()}
        return names.get(int(code), "?")

    def tool_position(self, q: np.ndarray) -> np.ndarray:
        """Tool position (m) in the world frame for joint vectors q of shape batch + (n,)."""
        return np.asarray(self.module.fk(q))[..., :3, 3]


def available_robots() -> tuple[str, ...]:
    """Names with both a generated numpy module and a robot file, sorted."""
    modules = {path.stem.removesuffix("_numpy") for path in PYTHON_DIR.glob("*_numpy.py")}
    files = {path.stem for path in ROBOT_DIR.glob("*.yaml")}
    return tuple(sorted(modules & files))


@cache
def load_robot(name: str = DEFAULT_ROBOT) -> SimRobot:
    """The robot of that name (cached); ValueError for a name that is not a generated robot.

    The name is checked against the listing first, so that it never imports anything else."""
    robots = available_robots()
    if name not in robots:
        raise ValueError(f"unknown robot {name!r}; available: {', '.join(robots)}")
    module = importlib.import_module(f"generated.python.{name}_numpy")
    robot_file = ROBOT_DIR / f"{name}.yaml"
    limit = module.TORQUE_LIMIT
    return SimRobot(
        name=name,
        description=_description(robot_file),
        module=module,
        nq=int(module.NQ),
        lower=np.asarray(module.LOWER, dtype=float).copy(),
        upper=np.asarray(module.UPPER, dtype=float).copy(),
        tau_max=None if limit is None else np.asarray(limit, dtype=float).copy(),
        prismatic=np.asarray(read_robot(robot_file).prismatic, dtype=bool),
    )


def resolve(robot: SimRobot | None) -> SimRobot:
    """The given robot, or the default one (the PUMA 560) for None."""
    return load_robot() if robot is None else robot


def max_reach(robot: SimRobot | None = None) -> float:
    """Largest distance (m) of the wrist centre from the shoulder of a PUMA-type arm, stretched:
    upper arm a2, forearm hypot(a3, d4), shoulder offset d3 (DH of the robot file).

    Only meaningful for that layout (the thesis' Cartesian references of the PUMA use it)."""
    numeric = read_robot(ROBOT_DIR / f"{resolve(robot).name}.yaml")
    upper_arm = numeric.a[1]
    forearm = float(np.hypot(numeric.a[2], numeric.d[3]))
    return float(np.hypot(numeric.d[2], upper_arm + forearm))


def _description(robot_file: Path) -> str:
    """The robot file's top-level `description:` line, or the file's stem."""
    for line in robot_file.read_text(encoding="utf-8").splitlines():
        if line.startswith("description:"):
            return line.partition(":")[2].strip()
    return robot_file.stem
