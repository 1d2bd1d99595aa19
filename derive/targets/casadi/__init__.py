"""The CasADi target: generated/python/<robot>_casadi.py, SX functions with exact derivatives."""

from __future__ import annotations

from pathlib import Path

from derive.targets.casadi.printer import CasadiPrinter
from derive.targets.config import Rendered, TargetConfig

CONFIG = TargetConfig(
    "casadi",
    lambda robot: CasadiPrinter(),
    Path(__file__).resolve().parent / "templates",
    (Rendered("robot_casadi.py.jinja", "python/{name}_casadi.py"),),
)
