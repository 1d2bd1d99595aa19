"""Starts `python -m hmi` on a free port for the HMI tests and stops it afterwards."""

from __future__ import annotations

import re
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager

from tests.conftest import ROOT


@contextmanager
def running_server(robot: str = "puma560") -> Iterator[tuple[str, subprocess.Popen[str]]]:
    """The server's base URL and process; it is terminated when the block ends."""
    process = subprocess.Popen(
        [sys.executable, "-m", "hmi", robot, "--host", "127.0.0.1", "--port", "0"],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        assert process.stdout is not None
        deadline = time.monotonic() + 30
        line = ""
        while time.monotonic() < deadline:
            line = process.stdout.readline()
            match = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
            if match:
                yield f"http://127.0.0.1:{match.group(1)}", process
                break
            if not line and process.poll() is not None:
                raise AssertionError(f"hmi server exited with {process.returncode}")
        else:
            raise AssertionError(f"hmi server printed no address (last line {line!r})")
    finally:
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
