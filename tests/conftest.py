"""Shared fixtures: repository paths and the committed manifest."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import pytest

from verify import backends

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
ROBOT_FILES = sorted((ROOT / "robots").glob("*.yaml"))
STRICT_C_FLAGS = list(backends.STRICT_C_FLAGS)


@pytest.fixture(scope="session")
def manifest() -> dict[str, Any]:
    return json.loads((GENERATED / "manifest.json").read_text(encoding="utf-8"))


def compilers() -> list[str]:
    """gcc and clang; a missing one is a failure (scripts/install-system-deps.sh installs it)."""
    return ["gcc", "clang"]


def require(tool: str) -> str:
    path = shutil.which(tool)
    if path is None:
        pytest.fail(f"{tool} not found: run `make system-deps` (scripts/install-system-deps.sh)")
    return path
