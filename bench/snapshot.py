"""A copy of the generated files taken at the start of a run, so that a regeneration by
someone else during the run cannot mix two versions (ops from one, code from another)."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

from bench.manifest import Function

C_COMPANIONS = ("_ik_solve.c", "_ik_solve.h", "_control.c", "_control.h")


def take(generated: Path, robots: list[str], destination: Path) -> Path:
    """Copy manifest.json and each robot's C files (its companions included) and Python
    files; returns the copy's root."""
    if destination.exists():
        shutil.rmtree(destination)
    (destination / "c").mkdir(parents=True)
    (destination / "python").mkdir(parents=True)
    shutil.copy2(generated / "manifest.json", destination / "manifest.json")
    for robot in robots:
        for suffix in (".c", ".h"):
            shutil.copy2(generated / "c" / f"{robot}{suffix}", destination / "c")
        # the numerical IK and the controller steps, which the ik_solve and control figures
        # build (a robot generated with --only may lack them)
        for suffix in C_COMPANIONS:
            source = generated / "c" / f"{robot}{suffix}"
            if source.exists():
                shutil.copy2(source, destination / "c")
        for kind in ("numpy", "casadi"):
            shutil.copy2(generated / "python" / f"{robot}_{kind}.py", destination / "python")
    return destination


def mismatches(generated: Path, functions: list[Function]) -> list[str]:
    """Functions whose op count in the C's comment differs from the manifest's."""
    # such a copy was taken while the generator was writing; no comment means not checked
    found = []
    texts: dict[str, str] = {}
    for f in functions:
        if f.robot not in texts:
            texts[f.robot] = (generated / "c" / f"{f.robot}.c").read_text(encoding="utf-8")
        pattern = rf"\((\d+) total\)[^\n]*\n(?:void|int) {f.robot}_{f.name}\("
        match = re.search(pattern, texts[f.robot])
        if match and int(match.group(1)) != f.ops.get("total"):
            found.append(f"{f.robot}.{f.name}")
    return found
