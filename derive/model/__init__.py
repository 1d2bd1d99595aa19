"""The robot model: robot files (YAML, model/robot.py) and URDFs (model/urdf.py) loaded and
validated into a frozen Robot with exact numbers; errors name the file, field and what was
expected."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from derive.model.robot import Robot, load_robot
from derive.model.urdf import load_urdf


def load_robot_file(
    path: str | Path, tip: str | None = None, freeze: Mapping[str, float] | None = None
) -> Robot:
    """A robot from a YAML robot file or, by its .urdf suffix, a URDF (its chain to `tip`,
    the moving joints off it frozen at `freeze`'s values, default 0)."""
    if is_urdf(path):
        return load_urdf(path, tip, freeze)
    return load_robot(path)


def is_urdf(path: str | Path) -> bool:
    return Path(path).suffix.lower() == ".urdf"
