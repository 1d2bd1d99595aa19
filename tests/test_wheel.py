"""dhgen as a real package: the wheel built from pyproject.toml, installed into a fresh
virtualenv outside the repository, runs a user's first session in a temporary folder
(`dhgen new`, `dhgen generate` of that file, the C compiled with the strict flags and run).
Only an editable install worked before the templates shipped as package data."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT, STRICT_C_FLAGS, require

MAIN = """\
#include <stdio.h>
#include "my_arm.h"
int main(void) {
    const my_arm_real q[MY_ARM_NQ] = {(my_arm_real)0.3, (my_arm_real)-0.2};
    my_arm_real T[16];
    my_arm_fk(q, T);
    printf("%.17g %.17g %.17g\\n", (double)T[3], (double)T[7], (double)T[11]);
    return 0;
}
"""


def _run(command: list[str], cwd: Path, env: dict[str, str]) -> str:
    done = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True)
    assert done.returncode == 0, f"{command}: {done.returncode}\n{done.stdout}\n{done.stderr}"
    return done.stdout


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A fresh virtualenv with the wheel installed: its bin/ folder. The dependencies
    (sympy, casadi, ...) come from this interpreter's site-packages through a .pth line, so
    nothing is downloaded; dhgen itself only from the wheel."""
    work = tmp_path_factory.mktemp("wheel")
    wheels = work / "dist"
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check"]
    _run(
        [*pip, "wheel", str(ROOT), "--no-deps", "--no-build-isolation", "-q", "-w", str(wheels)],
        work,
        dict(os.environ),
    )
    (wheel,) = wheels.glob("dhgen-*.whl")
    env_dir = work / "venv"
    venv.EnvBuilder(with_pip=False).create(env_dir)
    python = env_dir / "bin" / "python"
    site = _run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        work,
        dict(os.environ),
    ).strip()
    # a plain path line: the editable install's finder (a .pth import line there) stays out
    (Path(site) / "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    _run(
        [*pip, "--python", str(python), "install", "--no-deps", "--no-index", "-q", str(wheel)],
        work,
        dict(os.environ),
    )
    return env_dir / "bin"


def test_wheel_generates_and_compiles_outside_the_repo(installed: Path, tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    where = _run(
        [str(installed / "python"), "-c", "import derive, jinja2; print(derive.__file__)"],
        tmp_path,
        env,
    )
    assert Path(where.strip()).is_relative_to(installed.parent), where
    _run([str(installed / "dhgen"), "new", "my_arm"], tmp_path, env)
    out = _run(
        [str(installed / "dhgen"), "generate", "robots/my_arm.yaml", "--out", "gen", "-q"],
        tmp_path,
        env,
    )
    assert out == ""
    c = tmp_path / "gen" / "c"
    assert {p.name for p in c.iterdir()} >= {"my_arm.h", "my_arm.c", "CMakeLists.txt"}
    assert (tmp_path / "gen" / "python" / "my_arm_casadi.py").exists()
    expected = _numpy_fk(tmp_path / "gen" / "python" / "my_arm_numpy.py", [0.3, -0.2])
    assert np.linalg.norm(expected) > 0.1
    (tmp_path / "main.c").write_text(MAIN)
    compiler = require("gcc")
    for real in ("double", "float"):
        program = tmp_path / f"fk_{real}"
        _run(
            [
                *(compiler, *STRICT_C_FLAGS, f"-DMY_ARM_REAL={real}", f"-I{c}", "-o"),
                *(str(program), str(tmp_path / "main.c"), str(c / "my_arm.c"), "-lm"),
            ],
            tmp_path,
            env,
        )
        position = np.array([float(v) for v in _run([str(program)], tmp_path, env).split()])
        # the float build rounds each of its few dozen operations to 6e-8 relative
        tolerance = 1e-12 if real == "double" else 1e-5
        assert np.allclose(position, expected, rtol=0, atol=tolerance), (real, position, expected)


def _numpy_fk(path: Path, q: list[float]) -> np.ndarray:
    """The tool position by the generated numpy module of the same generation."""
    spec = importlib.util.spec_from_file_location("my_arm_numpy", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return np.asarray(module.fk(np.array(q)))[:3, 3]
