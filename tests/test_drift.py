"""Drift check: regenerating every robot must reproduce generated/ byte for byte."""

from __future__ import annotations

import difflib
import os
import subprocess
import sys
from pathlib import Path

from tests.conftest import GENERATED, ROBOT_FILES, ROOT


def _tree(root: Path) -> dict[str, bytes]:
    return {
        p.relative_to(root).as_posix(): p.read_bytes()
        for p in sorted(root.rglob("*"))
        if p.is_file() and "__pycache__" not in p.parts
    }


def test_regeneration_reproduces_generated(tmp_path: Path) -> None:
    out = tmp_path / "generated"
    command = [
        sys.executable,
        "-m",
        "derive",
        *(p.relative_to(ROOT).as_posix() for p in ROBOT_FILES),
        "--out",
        str(out),
        "--quiet",
    ]
    env = {**os.environ, "PYTHONHASHSEED": "12345"}  # a different seed must not matter
    subprocess.run(command, cwd=ROOT, check=True, env=env)
    committed, fresh = _tree(GENERATED), _tree(out)
    assert sorted(committed) == sorted(fresh), "files differ: run `make generate` and commit"
    diffs = []
    for name, data in committed.items():
        if data != fresh[name]:
            diffs += difflib.unified_diff(
                data.decode().splitlines(),
                fresh[name].decode().splitlines(),
                f"generated/{name}",
                f"regenerated/{name}",
                lineterm="",
                n=2,
            )
    assert not diffs, "generated/ is stale (run `make generate` and commit):\n" + "\n".join(
        diffs[:80]
    )
