"""The float C on a Cortex-M4F (issue 6): flash and stack bytes per function with Debian's
arm-none-eabi-gcc (-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard, at -O2 and -Os), and a
check program run under QEMU (mps2-an386, semihosting) whose results are compared with the
generated numpy functions in double on the host.

The check program is written from the manifest: fixed inputs (rounded to float), each chosen
function called on them, its outputs printed with 9 significant digits (every float exactly).
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bench.config import POLY_SINCOS
from bench.manifest import load_module
from derive.targets.c.stack_usage import parse_su

ROOT = Path(__file__).resolve().parent.parent
FIRMWARE = ROOT / "firmware" / "cortex-m4"
GCC = "arm-none-eabi-gcc"
NM = "arm-none-eabi-nm"
QEMU = "qemu-system-arm"
TARGET = ("-mcpu=cortex-m4", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard", "-mthumb")
STRICT = ("-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-Wconversion")
# what the check program runs: the model functions a controller calls (inputs from their names)
CHECKED = (
    *("fk", "jacobian0", "fk_pose", "mass_matrix", "gravity", "coriolis_matrix"),
    *("inverse_dynamics", "forward_dynamics", "regressor", "base_regressor", "model"),
)
# float against the double host values, relative to max(1, max |expected|) per output: 24-bit
# rounding through a few hundred operations (the harness's float tolerance is 1e-5; the
# regressors sum 13 n products, forward dynamics divides by A's pivots)
TOLERANCE = {"forward_dynamics": 1e-4, "regressor": 1e-4, "base_regressor": 1e-4}
DEFAULT_TOLERANCE = 1e-5
CHECK_SAMPLES, CHECK_SEED = 20, 5  # the input rows of the check and timing programs
QEMU_SECONDS = 60
QEMU_MACHINE = ("-M", "mps2-an386", "-nographic", "-monitor", "none", "-serial", "none")
QEMU_MACHINE += ("-semihosting-config", "enable=on,target=native")


def available() -> bool:
    """Whether the cross compiler and QEMU are installed (scripts/install-system-deps.sh)."""
    return all(shutil.which(tool) for tool in (GCC, NM, QEMU))


@dataclass(frozen=True)
class Footprint:
    """Flash (.text + .rodata of the function's sections) and stack bytes per function."""

    flags: str
    flash: dict[str, int]
    stack: dict[str, int]
    total_flash: int


def footprint(c_dir: Path, robot: str, optimisation: str) -> Footprint:
    """The float library <robot>.c compiled for the M4F, one section per function."""
    with tempfile.TemporaryDirectory(prefix="dhgen-m4-") as tmp:
        obj = Path(tmp) / f"{robot}.o"
        flags = [*TARGET, *STRICT, optimisation, "-ffunction-sections", "-fdata-sections"]
        command = [GCC, *flags, "-fstack-usage", f"-D{robot.upper()}_REAL=float", "-c"]
        subprocess.run(
            [*command, str(c_dir / f"{robot}.c"), "-I", str(c_dir), "-o", str(obj)],
            check=True,
            capture_output=True,
            text=True,
        )
        sizes = _symbol_sizes(obj)
        flash: dict[str, int] = {}
        for kind, name, size in sizes:
            if kind in "tTrR" and name.startswith(f"{robot}_"):
                flash[name] = flash.get(name, 0) + size
        total = sum(size for _, _, size in sizes)
        stack = {
            name: size for name, (size, _) in parse_su(obj.with_suffix(".su").read_text()).items()
        }
    described = f"arm-none-eabi-gcc {' '.join(TARGET[:3])} {optimisation}"
    return Footprint(described, flash, stack, total)


def _symbol_sizes(obj: Path) -> list[tuple[str, str, int]]:
    """(nm type, name, bytes) of every sized symbol of an object file."""
    listing = subprocess.run(
        [NM, "--size-sort", "-S", str(obj)], check=True, capture_output=True, text=True
    ).stdout
    rows = [line.split() for line in listing.splitlines()]
    return [(r[2], r[3], int(r[1], 16)) for r in rows if len(r) == 4]


def check_inputs(module: Any, count: int, seed: int) -> dict[str, np.ndarray]:
    """In-limit q, moderate qd, qdd; tau from the model (so forward dynamics is regular)."""
    rng = np.random.default_rng(seed)
    n = module.NQ
    q = rng.uniform(module.LOWER, module.UPPER, (count, n)).astype(np.float32)
    qd = rng.uniform(-1.0, 1.0, (count, n)).astype(np.float32)
    qdd = rng.uniform(-1.0, 1.0, (count, n)).astype(np.float32)
    tau = module.inverse_dynamics(q.astype(float), qd.astype(float), qdd.astype(float))
    return {"q": q, "qd": qd, "qdd": qdd, "tau": tau.astype(np.float32)}


def c_array(name: str, values: np.ndarray) -> str:
    rows = ",\n".join("    {" + ", ".join(f"{float(v):.9g}f" for v in row) + "}" for row in values)
    return f"static const float {name}[{values.shape[0]}][{values.shape[1]}] = {{\n{rows}\n}};"


def call(
    robot: str, function: str, signature: dict[str, Any], row: str
) -> tuple[list[tuple[str, int]], str]:
    """The output arrays (name, size) of one call of `function` on input row `row` of the
    arrays c_array wrote, and the call statement (a returned status is discarded)."""
    outputs = [(f"{function}_{o['name']}", int(np.prod(o["shape"]))) for o in signature["outputs"]]
    args = [f"{arg['name'].upper()}[{row}]" for arg in signature["inputs"]]
    text = f"{robot}_{function}({', '.join([*args, *(name for name, _ in outputs)])})"
    return outputs, f"(void){text};" if signature["returns_status"] else f"{text};"


def check_program(robot: str, manifest: dict[str, Any], inputs: dict[str, np.ndarray]) -> str:
    """C source that calls each CHECKED function on every input row and prints its outputs."""
    count = len(inputs["q"])
    lines = [
        "/* written by bench/cortex_m4.py: the generated functions on fixed inputs */",
        "#include <stdio.h>",
        f'#include "{robot}.h"',
        *(c_array(name.upper(), values) for name, values in inputs.items()),
        "static void print(const char *name, int k, const float *x, int n)",
        "{",
        '    printf("%s %d", name, k);',
        '    for (int i = 0; i < n; ++i) printf(" %.9g", (double)x[i]);',
        '    printf("\\n");',
        "}",
        "int main(void)",
        "{",
        f"    for (int k = 0; k < {count}; ++k) {{",
    ]
    for function in CHECKED:
        outputs, statement = call(robot, function, manifest[function], "k")
        lines += [f"        float {name}[{size}];" for name, size in outputs]
        lines.append(f"        {statement}")
        lines += [f'        print("{name}", k, {name}, {size});' for name, size in outputs]
    lines += ["    }", '    printf("done\\n");', "    return 0;", "}", ""]
    return "\n".join(lines)


@dataclass(frozen=True)
class Comparison:
    """Per checked output: the worst error (relative to max(1, max |expected|)), tolerance."""

    errors: dict[str, float]
    tolerances: dict[str, float]
    samples: int

    @property
    def passed(self) -> bool:
        return all(self.errors[k] <= self.tolerances[k] for k in self.errors)


def run_program(
    source: str,
    generated: Path,
    robot: str,
    poly_sincos: bool = False,
    qemu_options: tuple[str, ...] = (),
) -> str:
    """Build a program with the float library for the M4F (-O2; with `poly_sincos`, every
    sine and cosine from examples/c/poly_sincos.c on the SINCOS hook), run it in QEMU and
    return what it printed, which must end with a line "done"."""
    with tempfile.TemporaryDirectory(prefix="dhgen-m4-run-") as tmp:
        folder = Path(tmp)
        (folder / "program.c").write_text(source)
        elf = folder / "program.elf"
        c_dir = generated / "c"
        hook = (
            (f"-D{robot.upper()}_SINCOS=poly_sincosf", "-I", str(POLY_SINCOS.parent))
            if poly_sincos
            else ()
        )
        subprocess.run(
            [
                *(GCC, *TARGET, *STRICT, "-O2", f"-D{robot.upper()}_REAL=float", *hook),
                *("-I", str(c_dir), "-T", str(FIRMWARE / "an386.ld"), "--specs=rdimon.specs"),
                *(str(FIRMWARE / "startup.c"), str(folder / "program.c")),
                str(c_dir / f"{robot}.c"),
                *((str(POLY_SINCOS),) if poly_sincos else ()),
                *("-lm", "-o", str(elf)),
            ],
            check=True,
            capture_output=True,
            text=True,
        )
        run = subprocess.run(
            [QEMU, *QEMU_MACHINE, *qemu_options, "-kernel", str(elf)],
            capture_output=True,
            text=True,
            timeout=QEMU_SECONDS,
        )
    if "done" not in run.stdout.splitlines():
        raise RuntimeError(f"the M4F program did not finish:\n{run.stdout[-2000:]}{run.stderr}")
    return run.stdout


def run_check(
    generated: Path,
    robot: str,
    manifest: dict[str, Any],
    count: int = CHECK_SAMPLES,
    seed: int = CHECK_SEED,
    poly_sincos: bool = False,
) -> Comparison:
    """Build the check program for the M4F (-O2, float), run it in QEMU, compare; with
    `poly_sincos`, every sine and cosine from examples/c/poly_sincos.c on the SINCOS hook."""
    module = load_module(generated / "python" / f"{robot}_numpy.py")
    inputs = check_inputs(module, count, seed)
    stdout = run_program(check_program(robot, manifest, inputs), generated, robot, poly_sincos)
    printed: dict[str, list[np.ndarray]] = {}
    for line in stdout.splitlines():
        parts = line.split()
        if len(parts) > 2:
            printed.setdefault(parts[0], []).append(np.array(parts[2:], dtype=float))
    host = {name: values.astype(float) for name, values in inputs.items()}
    errors, tolerances = {}, {}
    for function in CHECKED:
        signature = manifest[function]
        result = getattr(module, function)(*(host[a["name"]] for a in signature["inputs"]))
        outputs = result if isinstance(result, tuple) else (result,)
        for out, expected in zip(signature["outputs"], outputs, strict=False):
            name = f"{function}_{out['name']}"
            actual = np.array(printed[name])
            flat = np.asarray(expected).reshape(count, -1)
            scale = np.maximum(1.0, np.abs(flat).max(axis=1, keepdims=True))
            errors[name] = float((np.abs(actual - flat) / scale).max())
            tolerances[name] = TOLERANCE.get(function, DEFAULT_TOLERANCE)
    return Comparison(errors, tolerances, count)


def results(generated: Path, robot: str, functions: dict[str, Any]) -> dict[str, Any]:
    """bench.json's cortex_m4 entry: flash and stack per function at -O2 and -Os, the whole
    library's flash, and the QEMU check's worst error per output."""
    builds = {opt: footprint(generated / "c", robot, opt) for opt in ("-O2", "-Os")}
    check = run_check(generated, robot, functions)
    hooked = run_check(generated, robot, functions, poly_sincos=True)
    return {
        "robot": robot,
        "compiler": builds["-O2"].flags.rsplit(" ", 1)[0],
        "functions": {
            name: {
                opt: {
                    "flash": b.flash.get(f"{robot}_{name}"),
                    "stack": b.stack.get(f"{robot}_{name}"),
                }
                for opt, b in builds.items()
            }
            for name in functions
        },
        "total_flash": {opt: b.total_flash for opt, b in builds.items()},
        "qemu": {"passed": check.passed, "samples": check.samples, "errors": check.errors},
        "qemu_poly_sincos": {"passed": hooked.passed, "errors": hooked.errors},
        "poly_sincosf_flash": routine_flash(),
    }


def routine_flash() -> int:
    """Flash bytes of poly_sincosf (-O2), which the hooked build adds and libm's sinf and
    cosf may then leave out."""
    with tempfile.TemporaryDirectory(prefix="dhgen-m4-poly-") as tmp:
        obj = Path(tmp) / "poly_sincos.o"
        flags = [*TARGET, *STRICT, "-O2", "-ffunction-sections"]
        subprocess.run(
            [GCC, *flags, "-c", str(POLY_SINCOS), "-o", str(obj)], check=True, capture_output=True
        )
        return sum(size for _, name, size in _symbol_sizes(obj) if name == "poly_sincosf")
