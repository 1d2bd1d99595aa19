"""The numpy target: generated/python/<robot>_numpy.py, vectorised over batches of states."""

from __future__ import annotations

from pathlib import Path

from derive.targets.config import Rendered, TargetConfig
from derive.targets.numpy.printer import NumpyPrinter

CONFIG = TargetConfig(
    "numpy",
    lambda robot: NumpyPrinter(),
    Path(__file__).resolve().parent / "templates",
    (Rendered("robot_numpy.py.jinja", "python/{name}_numpy.py"),),
)
