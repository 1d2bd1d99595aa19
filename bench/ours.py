"""dhgen's own generated code of one robot: input pools, the C driver targets, and the
measurements (ns per call at each optimisation setting, instructions, numpy)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

import numpy as np

from bench import c_glue, callgrind, driver, numpy_timing, samples
from bench.build import DRIVER_C, O2, Target
from bench.config import FLAG_SETS, POLY_SINCOS, Settings
from bench.manifest import Function, load_module


@dataclass
class RobotWork:
    """Everything prepared for one robot: its functions, inputs, pools and built binaries."""

    robot: str
    functions: list[Function]
    numpy_module: ModuleType
    named: dict[str, np.ndarray]
    work_dir: Path
    binaries: dict[str, Path] = field(default_factory=dict)  # flag slug -> driver
    hooked: Path | None = None  # the -O2 driver with POLY_SINCOS on the SINCOS hook

    @property
    def pool_dir(self) -> Path:
        """Where the pool files in our C's layout are."""
        return self.work_dir / "pool"

    @property
    def names(self) -> list[str]:
        """The benchmarked functions' names."""
        return [f.name for f in self.functions]


def prepare(
    robot: str, functions: list[Function], generated: Path, work_dir: Path, settings: Settings
) -> RobotWork:
    """Draw the inputs, write one pool file per function and the driver glue."""
    module = load_module(generated / "python" / f"{robot}_numpy.py")
    work = RobotWork(robot, functions, module, samples.draw(module, settings.pool), work_dir)
    for function in functions:
        matrix = samples.pool_matrix(function, work.named)
        samples.write_pool(work.pool_dir / f"{function.name}.bin", matrix)
    c_glue.write_glue(work_dir / "glue_ours.c", robot, functions)
    return work


def targets(work: RobotWork, generated: Path) -> list[tuple[str, Target]]:
    """(flag slug, target) for our C at every optimisation setting."""
    c_dir = generated / "c"
    sources = (work.work_dir / "glue_ours.c", c_dir / f"{work.robot}.c", DRIVER_C)
    return [
        (slug, Target(f"ours-{work.robot}-{slug}", sources, flags, include_dirs=(c_dir,)))
        for slug, flags in FLAG_SETS
    ]


def hooked_target(work: RobotWork, generated: Path) -> Target:
    """Our -O2 C with -D<ROBOT>_SINCOS=poly_sincos and examples/c/poly_sincos.c."""
    c_dir = generated / "c"
    sources = (work.work_dir / "glue_ours.c", c_dir / f"{work.robot}.c", DRIVER_C, POLY_SINCOS)
    return Target(
        f"ours-{work.robot}-O2-poly-sincos",
        sources,
        O2,
        include_dirs=(c_dir, POLY_SINCOS.parent),
        defines=(f"{work.robot.upper()}_SINCOS=poly_sincos",),
    )


def time_c(work: RobotWork, settings: Settings) -> dict[str, dict[str, driver.Timing]]:
    """flag slug -> function -> timing of our C."""
    return {
        slug: driver.time_functions(
            binary, "-", work.pool_dir, work.names, settings.target_ns, settings.reps
        )
        for slug, binary in work.binaries.items()
    }


def count_c(work: RobotWork, settings: Settings) -> dict[str, float]:
    """Instructions per call of our -O2 C under callgrind."""
    slug = FLAG_SETS[0][0]
    return callgrind.instructions_per_call(
        work.binaries[slug], "-", work.pool_dir, work.names, settings.callgrind
    )


def count_hooked(work: RobotWork, settings: Settings) -> dict[str, float]:
    """Instructions per call of the -O2 C with poly_sincos on the hook, when it was built."""
    if work.hooked is None:
        return {}
    return callgrind.instructions_per_call(
        work.hooked, "-", work.pool_dir, work.names, settings.callgrind
    )


def time_numpy(work: RobotWork, settings: Settings) -> dict[str, numpy_timing.NumpyTiming]:
    """Numpy time of every function, one sample and per sample of a batch."""
    return {
        f.name: numpy_timing.time_function(
            work.numpy_module,
            f,
            work.named,
            settings.numpy_batch,
            settings.numpy_target_s,
            settings.numpy_reps,
        )
        for f in work.functions
    }
