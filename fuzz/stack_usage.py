"""Stack use of the generated C functions, from -fstack-usage (one .su file per object).

    from fuzz import stack_usage
    stack_usage.measure(Path("generated/c/puma560.c"), "double", Path("/tmp/su"))
    -> {"puma560_fk": 16, ...}

A .su line is `file.c:LINE:COL:function<TAB>bytes<TAB>qualifier`, qualifier `static` (a fixed
frame), `dynamic` (alloca or a variable-length array) or `dynamic,bounded`. The figure is the
function's own frame, callees excluded: the generated functions call only libm (sin, cos,
atan2, sqrt, fabs) and, in <robot>_control.c, one model function.

measure() is gcc on the host (x86-64); measure_cortex_m4() is clang for a Cortex-M4F
(thumbv7em, hard float, single-precision FPU: double is software floating point there), with
a few libm declarations standing in for a target C library (CORTEX_M4_MATH_H).
"""

from __future__ import annotations

import subprocess
from pathlib import Path

from derive.targets.c.stack_usage import parse_su  # the generator's own reader of .su files
from verify.backends import STRICT_C_FLAGS  # the project's warning flags

CORTEX_M4_FLAGS = (
    "--target=thumbv7em-none-eabihf",
    "-mcpu=cortex-m4",
    "-mfloat-abi=hard",
    "-mfpu=fpv4-sp-d16",
    "-ffreestanding",
)
# Declarations only (no target C library is installed): enough to compile, not to link.
CORTEX_M4_MATH_H = """\
#ifndef DHGEN_STACK_MATH_H
#define DHGEN_STACK_MATH_H
double sin(double); double cos(double); double atan2(double, double);
double sqrt(double); double fabs(double);
float sinf(float); float cosf(float); float atan2f(float, float);
float sqrtf(float); float fabsf(float);
#define isfinite(x) __builtin_isfinite(x)
#endif
"""


def measure_detailed(
    source: Path,
    real: str,
    build_dir: Path,
    cc: str = "gcc",
    opt: str = "-O2",
    extra: tuple[str, ...] = (),
    tag: str = "",
) -> dict[str, tuple[int, str]]:
    """Compile one generated file with -fstack-usage; {function: (bytes, qualifier)}."""
    robot = source.stem.removesuffix("_control")
    build_dir.mkdir(parents=True, exist_ok=True)
    obj = build_dir / f"{source.stem}_{real}_{cc}{tag}.o"
    command = [
        cc,
        *STRICT_C_FLAGS,
        *extra,
        opt,
        "-fstack-usage",
        f"-D{robot.upper()}_REAL={real}",
        f"-I{source.parent}",
        "-c",
        str(source),
        "-o",
        str(obj),
    ]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)}\n{result.stderr}")
    return parse_su(obj.with_suffix(".su").read_text("utf-8"))


def measure(source: Path, real: str, build_dir: Path, cc: str = "gcc") -> dict[str, int]:
    """{function: stack bytes} of one generated file at -O2 in double or float."""
    return {f: size for f, (size, _) in measure_detailed(source, real, build_dir, cc).items()}


def measure_cortex_m4(source: Path, real: str, build_dir: Path) -> dict[str, int]:
    """{function: stack bytes} of one generated file for a Cortex-M4F (clang -O2)."""
    shim = build_dir / "cortex_m4_include"
    shim.mkdir(parents=True, exist_ok=True)
    (shim / "math.h").write_text(CORTEX_M4_MATH_H, "utf-8")
    extra = (*CORTEX_M4_FLAGS, f"-isystem{shim}")
    detailed = measure_detailed(source, real, build_dir, "clang", "-O2", extra, "_cortex_m4")
    return {f: size for f, (size, _) in detailed.items()}
