"""The robot model: robot files (YAML, model/robot.py) and URDFs (model/urdf.py) loaded and
validated into a frozen Robot with exact numbers; errors name the file, field and what was
expected."""

from __future__ import annotations

from pathlib import Path

from derive.model.robot import Robot, load_robot
from derive.model.urdf import load_urdf


def load_robot_file(path: str | Path) -> Robot:
    """A robot from a YAML robot file or, by its .urdf suffix, a URDF."""
    return load_urdf(path) if Path(path).suffix.lower() == ".urdf" else load_robot(path)
