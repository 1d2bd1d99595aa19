"""The side-by-side comparisons on one robot: CasADi's own C code generation of the same
CasADi functions, and Pinocchio C++ on the same model; both checked against our C first."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

import numpy as np

from bench import callgrind, casadi_glue, driver, pinocchio_model, samples
from bench.build import DRIVER_C, O2, Target
from bench.config import FLAG_SETS, Settings
from bench.manifest import Function, load_module
from bench.ours import RobotWork
from bench.pinocchio_bench import ALGORITHMS, ALL_OUTPUTS, Agreement, Installation, agreement
from bench.pinocchio_bench import target as pinocchio_target
from verify.robot_data import read_robot


@dataclass
class CasadiWork:
    """CasADi-generated C for a robot: the module, its code, pools and driver."""

    module: ModuleType
    directory: Path
    binary: Path | None = None

    @property
    def pool_dir(self) -> Path:
        """Pools in CasADi's column-major layout."""
        return self.directory / "pool"


def prepare_casadi(work: RobotWork, generated: Path) -> tuple[CasadiWork, Target]:
    """Generate CasADi's C for every function, its glue and pools; return the build target."""
    module = load_module(generated / "python" / f"{work.robot}_casadi.py")
    cw = CasadiWork(module, work.work_dir / "casadi")
    code = casadi_glue.generate(module, work.functions, cw.directory, work.robot)
    glue, _ = casadi_glue.write_glue(
        cw.directory / "glue_casadi.c", code.with_suffix(".h").name, module, work.functions
    )
    for function in work.functions:
        fn = getattr(module, function.name)
        shapes = [(int(fn.size1_in(i)), int(fn.size2_in(i))) for i in range(fn.n_in())]
        matrix = samples.pool_matrix(function, work.named, shapes)
        samples.write_pool(cw.pool_dir / f"{function.name}.bin", matrix)
    sources = (glue, code, DRIVER_C)
    target = Target(
        f"casadi-{work.robot}-O2", sources, O2, include_dirs=(cw.directory,), extra=("-w",)
    )
    return cw, target


def check_casadi(work: RobotWork, cw: CasadiWork, settings: Settings) -> dict[str, Agreement]:
    """CasADi-generated C against our -O2 C, every output, on the first pool samples."""
    assert cw.binary is not None
    ours = driver.check_outputs(
        work.binaries[FLAG_SETS[0][0]], "-", work.pool_dir, work.names, settings.check_samples
    )
    theirs = driver.check_outputs(cw.binary, "-", cw.pool_dir, work.names, settings.check_samples)
    result = {}
    for function in work.functions:
        rows = theirs[function.name]
        dense = np.array([casadi_glue.densify(cw.module, function, row) for row in rows])
        result[function.name] = agreement(ours[function.name], dense)
    return result


def time_casadi(cw: CasadiWork, names: list[str], settings: Settings) -> dict[str, driver.Timing]:
    """ns per call of CasADi's generated C (-O2)."""
    assert cw.binary is not None
    return driver.time_functions(
        cw.binary, "-", cw.pool_dir, names, settings.target_ns, settings.reps
    )


def count_casadi(cw: CasadiWork, names: list[str], settings: Settings) -> dict[str, float]:
    """Instructions per call of CasADi's generated C (-O2)."""
    assert cw.binary is not None
    return callgrind.instructions_per_call(cw.binary, "-", cw.pool_dir, names, settings.callgrind)


@dataclass
class PinocchioWork:
    """Pinocchio for a robot: the model file, the compared functions and the binaries."""

    installation: Installation
    model_file: Path
    names: list[str]
    binaries: dict[str, Path] = field(default_factory=dict)


def prepare_pinocchio(
    work: RobotWork, robot_file: Path, installation: Installation
) -> tuple[PinocchioWork, list[tuple[str, Target]]]:
    """Write the model file (from the robot file) and return the build targets per flags."""
    robot = read_robot(robot_file)
    model_file = pinocchio_model.write_model(work.work_dir / "pinocchio_model.txt", robot)
    names = [name for name in ALGORITHMS if name in work.names]
    pw = PinocchioWork(installation, model_file, names)
    slug_targets = [
        (slug, pinocchio_target(installation, flags, robot.n, f"{slug}-nq{robot.n}"))
        for slug, flags in FLAG_SETS
    ]
    return pw, slug_targets


def check_pinocchio(work: RobotWork, pw: PinocchioWork, settings: Settings) -> dict[str, Agreement]:
    """Pinocchio's result against our -O2 C's main output at the first pool samples."""
    setup = str(pw.model_file)
    binary = pw.binaries[FLAG_SETS[0][0]]
    theirs = driver.check_outputs(binary, setup, work.pool_dir, pw.names, settings.check_samples)
    ours = driver.check_outputs(
        work.binaries[FLAG_SETS[0][0]], "-", work.pool_dir, pw.names, settings.check_samples
    )
    by_name = {f.name: f for f in work.functions}
    return {
        name: agreement(ours[name], theirs[name], _compared_size(by_name[name]))
        for name in pw.names
    }


def _compared_size(function: Function) -> int:
    """Entries compared: every output of the functions of ALL_OUTPUTS, the main output of the
    others."""
    outputs = function.outputs if function.name in ALL_OUTPUTS else function.outputs[:1]
    return sum(output.size for output in outputs)


def time_pinocchio(
    work: RobotWork, pw: PinocchioWork, names: list[str], settings: Settings
) -> dict[str, dict[str, driver.Timing]]:
    """flag slug -> function -> Pinocchio timing, for the functions that agreed."""
    setup = str(pw.model_file)
    return {
        slug: driver.time_functions(
            binary, setup, work.pool_dir, names, settings.target_ns, settings.reps
        )
        for slug, binary in pw.binaries.items()
    }


def count_pinocchio(
    work: RobotWork, pw: PinocchioWork, names: list[str], settings: Settings
) -> dict[str, float]:
    """Instructions per call of the -O2 Pinocchio bench."""
    binary = pw.binaries[FLAG_SETS[0][0]]
    return callgrind.instructions_per_call(
        binary, str(pw.model_file), work.pool_dir, names, settings.callgrind
    )
