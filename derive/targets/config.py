"""What a target language is: its printer, its templates and the files they render to (on
the model of SymForce's codegen backends). Adding a target is a folder with a config like
these, a printer and templates, listed in derive/targets/__init__.py."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from derive.model.robot import Robot
from derive.targets.printer import Printer


@dataclass(frozen=True)
class Rendered:
    """One output file: its template, its path pattern under the output folder ({name} is
    the robot's name) and the functions it needs (it is left out when any is missing)."""

    template: str
    output: str
    needs: tuple[str, ...] = ()


@dataclass(frozen=True)
class TargetConfig:
    """A target language: its name, printer, template folder and rendered files."""

    name: str
    printer: Callable[[Robot], Printer]
    templates: Path
    files: tuple[Rendered, ...]
