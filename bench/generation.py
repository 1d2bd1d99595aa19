"""Wall time and peak memory of generating one robot (`python -m derive ROBOT --out TMP`)."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Generation:
    """Wall seconds and peak resident memory (MiB) of the generator's process."""

    wall_s: float
    peak_rss_mib: float


def measure(
    robot_file: Path, repo: Path, extra: tuple[str, ...] = (), out: Path | None = None
) -> Generation:
    """Wall time and peak RSS of generating one robot file (with the `extra` arguments) into
    `out`, or into a temporary directory."""
    # os.wait4 gives this child's own rusage, so earlier children do not count
    with (
        tempfile.TemporaryDirectory(prefix="dhgen-bench-gen-") as tmp,
        tempfile.TemporaryFile() as errors,
    ):
        target = str(out) if out is not None else tmp
        command = [sys.executable, "-m", "derive", str(robot_file), "--out", target, *extra]
        start = time.perf_counter()
        child = subprocess.Popen(command, cwd=repo, stdout=subprocess.DEVNULL, stderr=errors)
        _, status, usage = os.wait4(child.pid, 0)
        wall = time.perf_counter() - start
        child.returncode = os.waitstatus_to_exitcode(status)
        if child.returncode != 0:
            errors.seek(0)
            text = errors.read().decode(errors="replace").strip()[-1000:]
            raise RuntimeError(f"generating {robot_file} failed: {text}")
    return Generation(wall, usage.ru_maxrss / 1024.0)
