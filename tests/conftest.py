"""Shared fixtures: repository paths and the committed manifest."""

from __future__ import annotations

import json
import shutil
import sys
import sysconfig
from pathlib import Path
from typing import Any

import pytest

from verify import backends

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
ROBOT_FILES = sorted((ROOT / "robots").glob("*.yaml"))
STRICT_C_FLAGS = list(backends.STRICT_C_FLAGS)
# the harness as a subprocess; its C at -O0, which computes what -O2 does (see
# verify.backends.C_OPTIMISATION) and builds several times faster
VERIFY = (sys.executable, "-m", "verify", "--c-optimisation=-O0")
# AddressSanitizer and UndefinedBehaviorSanitizer, the first finding fatal
SANITIZE = ("-fsanitize=address,undefined,float-cast-overflow", "-fno-sanitize-recover=all")


@pytest.fixture(scope="session")
def manifest() -> dict[str, Any]:
    return json.loads((GENERATED / "manifest.json").read_text(encoding="utf-8"))


def example_robot_data(relative: str) -> Path:
    """A URDF as the example-robot-data package (PyPI, in the dev extra) installs it."""
    share = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data"
    path = share / "robots" / relative
    if not path.exists():
        pytest.fail(f"{path}: install the test extra (pip install -e '.[dev]')")
    return path


def generate_ur5_one_turn(
    tmp_path: Path, name: str, functions: str, continuous: bool = False
) -> Path:
    """robots/ur5.yaml with every joint limited to one turn [-pi, pi] (as a URDF's continuous
    joints were) or marked `continuous: true`, generated (`--only functions`) into
    tmp_path/name; returns that folder."""
    import subprocess

    import yaml

    data = yaml.safe_load((ROOT / "robots" / "ur5.yaml").read_text("utf-8"))
    data["name"] = name
    for link in data["links"]:
        del link["limits"]
        link.update({"continuous": True} if continuous else {"limits": ["-pi", "pi"]})
    robot_file = tmp_path / f"{name}.yaml"
    robot_file.write_text(yaml.safe_dump(data), "utf-8")
    out = tmp_path / name
    command = [sys.executable, "-m", "derive", "generate", str(robot_file), "--out", str(out)]
    done = subprocess.run(
        [*command, "-q", "--only", functions], cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    return out


def compilers() -> list[str]:
    """gcc and clang; a missing one is a failure (scripts/install-system-deps.sh installs it)."""
    return ["gcc", "clang"]


def require(tool: str) -> str:
    path = shutil.which(tool)
    if path is None:
        pytest.fail(f"{tool} not found: run `make system-deps` (scripts/install-system-deps.sh)")
    return path


# Modules whose tests share an expensive module-scoped fixture (fuzzers, sanitizer builds, a
# running server, ...): under pytest-xdist (`--dist loadgroup`, see pyproject.toml) each runs
# on one worker, so the fixture is built once; every other test is distributed on its own.
SHARED_FIXTURE_MODULES = {
    "test_bench_smoke",
    "test_cli_commands",
    "test_control_c",
    "test_fuzz",
    "test_hmi_api",
    "test_hmi_browser",
    "test_identification",
    "test_reference_dynamics",
    "test_sanitized_functions",
    "test_urdf",
}


# The longest tests (a minute or more each) start first, so that the two workers finish
# together instead of one running cppcheck alone at the end (longest-processing-time order).
SLOW_FIRST = (
    "tests/test_static_analysis.py::test_cppcheck",
    "tests/test_drift.py::test_regeneration_reproduces_generated[panda]",
    "tests/test_fuzz.py",
    "tests/test_sanitized_functions.py",
    "tests/test_harness.py::test_harness_passes_on_unusual_robots",
    "tests/test_urdf.py",
    "tests/test_drift.py",
    "tests/test_static_analysis.py::test_stack_usage",
)


def _rank(item: pytest.Item) -> int:
    return next((k for k, p in enumerate(SLOW_FIRST) if item.nodeid.startswith(p)), len(SLOW_FIRST))


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        module = item.module.__name__.rsplit(".", 1)[-1] if item.module else ""
        if module in SHARED_FIXTURE_MODULES:
            item.add_marker(pytest.mark.xdist_group(module))
    items.sort(key=_rank)  # stable: the collection order within each rank
