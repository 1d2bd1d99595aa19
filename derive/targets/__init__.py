"""The target languages, each a folder with its printer, config and templates (see
targets/config.py): C99, CasADi and numpy, rendered in this order."""

from __future__ import annotations

from derive.targets import c, casadi, numpy
from derive.targets.config import TargetConfig

TARGETS: tuple[TargetConfig, ...] = (c.CONFIG, casadi.CONFIG, numpy.CONFIG)
TARGET_NAMES = tuple(t.name for t in TARGETS)
