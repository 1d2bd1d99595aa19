"""The robots the HMI may serve and their generated numpy models, found by listing the project.

Robot names come only from generated/manifest.json and robots/*.yaml; a name from a request is
looked up in that list and never used to build a path.
"""

from __future__ import annotations

import importlib
import json
from dataclasses import dataclass
from functools import cache, lru_cache
from pathlib import Path
from types import ModuleType

import numpy as np

from hmi.branches import branch_names
from verify.robot_data import read_robot

ROOT = Path(__file__).resolve().parent.parent
MANIFEST = ROOT / "generated" / "manifest.json"
ROBOT_DIR = ROOT / "robots"
PYTHON_DIR = ROOT / "generated" / "python"


class UnknownRobotError(ValueError):
    """A robot name that is not one of the project's generated robots."""


@dataclass(frozen=True, eq=False)
class RobotModel:
    """One robot: its generated numpy module and what the page needs to know about it."""

    name: str
    description: str
    module: ModuleType
    functions: frozenset[str]
    nq: int
    lower: np.ndarray
    upper: np.ndarray
    prismatic: np.ndarray  # bool per joint
    modified: bool  # modified (Craig) DH rather than standard
    base: np.ndarray  # 4x4 world -> frame 0
    parents: np.ndarray  # the link each link hangs from, -1 the base (i - 1 in a chain)
    torque_limit: np.ndarray | None
    branches: tuple[str, ...]  # ik branch names, empty when the robot has no closed-form ik

    @property
    def has_ik(self) -> bool:
        """True when the generated module has the closed-form ik(T) and ik_nearest. A
        7-joint arm's ik takes an arm angle or q7 too, which the page has no control for:
        it is jogged joint by joint."""
        return {"ik", "ik_nearest"} <= self.functions and len(self.lower) <= 6

    def status_name(self, code: int) -> str:
        """The STATUS name of a generated status code, e.g. -3 -> 'E_UNREACHABLE'."""
        for name, value in self.module.STATUS.items():
            if value == code:
                return str(name)
        return f"status {code}"


@lru_cache(maxsize=1)
def available_robots() -> tuple[str, ...]:
    """Names generated in the manifest that also have a robot file and a numpy module."""
    manifest = json.loads(MANIFEST.read_text(encoding="utf-8"))
    files = {path.stem for path in ROBOT_DIR.glob("*.yaml")}
    modules = {path.stem.removesuffix("_numpy") for path in PYTHON_DIR.glob("*_numpy.py")}
    return tuple(sorted(set(manifest) & files & modules))


def check_name(name: object) -> str:
    """The name itself when it is an available robot; UnknownRobotError otherwise."""
    robots = available_robots()
    if not isinstance(name, str) or name not in robots:
        shown = repr(name)[:40] if isinstance(name, str) else type(name).__name__
        raise UnknownRobotError(f"unknown robot {shown}; available: {', '.join(robots)}")
    return name


@cache
def load(name: str) -> RobotModel:
    """The model of an available robot (cached); UnknownRobotError for any other name."""
    name = check_name(name)
    manifest = json.loads(MANIFEST.read_text(encoding="utf-8"))[name]
    module = importlib.import_module(f"generated.python.{name}_numpy")
    robot_file = next(path for path in ROBOT_DIR.glob("*.yaml") if path.stem == name)
    numeric = read_robot(robot_file)
    functions = frozenset(manifest["functions"])
    limit = module.TORQUE_LIMIT
    model = RobotModel(
        name=name,
        description=_description(robot_file),
        module=module,
        functions=functions,
        nq=int(module.NQ),
        lower=np.asarray(module.LOWER, dtype=float),
        upper=np.asarray(module.UPPER, dtype=float),
        prismatic=np.asarray(numeric.prismatic, dtype=bool),
        modified=bool(numeric.modified),
        base=np.asarray(numeric.base, dtype=float),
        parents=np.asarray(numeric.parents, dtype=int),
        torque_limit=None if limit is None else np.asarray(limit, dtype=float),
        branches=(),
    )
    if model.has_ik:
        model = _with_branches(model)
    return model


def _with_branches(model: RobotModel) -> RobotModel:
    """The model with its ik branch names (hmi.branches classifies them numerically)."""
    from dataclasses import replace

    return replace(
        model, branches=tuple(branch_names(model.module, model.prismatic, model.modified))
    )


def _description(robot_file: Path) -> str:
    """The robot file's `description` line, for the page's title."""
    for line in robot_file.read_text(encoding="utf-8").splitlines():
        if line.startswith("description:"):
            return line.partition(":")[2].strip()
    return robot_file.stem
