"""Compile-and-run tests of the generated C: gcc and clang, strict warnings, double and
float, the demo under AddressSanitizer and UndefinedBehaviorSanitizer, C++ header use, CMake."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import GENERATED, ROOT, STRICT_C_FLAGS, compilers, require

PARTS = ("", "_control", "_ik_solve")  # <robot>.c and the template-written files beside it
ROBOTS = sorted(
    p.stem for p in (GENERATED / "c").glob("*.h") if not p.stem.endswith(("_control", "_ik_solve"))
)
SOURCES = [(robot, f"{robot}{part}.c") for robot in ROBOTS for part in PARTS]
# gcc at -O2 in double, where its middle end adds warnings (maybe-uninitialized, array
# bounds): they follow the code's control and data flow, which float shares (its text differs
# only in the real type, literal suffixes and libm names), so float is built at -O0, where the
# type's own warnings (-Wconversion, -Wdouble-promotion) come from the front end, six times
# faster. clang's warnings all come from its front end, the same at every level, and -O0
# builds the 7-joint arms' sources four times faster (clang -O2 code: the M4 and stack-usage
# builds).
OPTIMISATION = {
    ("gcc", "double"): "-O2",
    ("gcc", "float"): "-O0",
    ("clang", "double"): "-O0",
    ("clang", "float"): "-O0",
}


@pytest.mark.parametrize("cc", compilers())
@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize(("robot", "source"), SOURCES)
def test_generated_c_compiles_without_warnings(
    cc: str, real: str, robot: str, source: str, tmp_path: Path
) -> None:
    require(cc)
    command = [
        cc,
        *STRICT_C_FLAGS,
        OPTIMISATION[cc, real],
        f"-D{robot.upper()}_REAL={real}",
        "-c",
        str(GENERATED / "c" / source),
        "-o",
        str(tmp_path / "out.o"),
    ]
    result = subprocess.run(command, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_constants_below_the_float_range_compile(tmp_path: Path) -> None:
    """A link of 1e-300 kg gives constants below FLT_MIN, which the f suffix would make a
    compile error in float ("floating constant truncated to zero"): they are cast instead,
    and the file compiles in both reals with both compilers."""
    text = (ROOT / "robots" / "puma560.yaml").read_text("utf-8")
    assert "    mass: 17.4\n" in text
    robot = tmp_path / "tiny.yaml"
    robot.write_text(text.replace("    mass: 17.4\n", "    mass: 1e-300\n"), "utf-8")
    out = tmp_path / "out"
    command = [sys.executable, "-m", "derive", str(robot), "--out", str(out), "--quiet"]
    subprocess.run([*command, "--only", "gravity"], cwd=ROOT, check=True)
    source = out / "c" / "puma560.c"
    assert "((puma560_real)" in source.read_text("utf-8")
    for cc in compilers():
        require(cc)
        for real in ("double", "float"):
            flags = [*STRICT_C_FLAGS, "-O0", f"-DPUMA560_REAL={real}", "-c", str(source)]
            result = subprocess.run(
                [cc, *flags, "-o", str(tmp_path / "out.o")], capture_output=True, text=True
            )
            assert result.returncode == 0, f"{cc} {real}: {result.stderr}"


def test_unsupported_real_type_is_a_compile_error(tmp_path: Path) -> None:
    command = [
        "gcc",
        "-std=c99",
        "-DPUMA560_REAL=int",
        "-c",
        str(GENERATED / "c" / "puma560.c"),
        "-o",
        str(tmp_path / "out.o"),
    ]
    result = subprocess.run(command, capture_output=True, text=True)
    assert result.returncode != 0
    assert "PUMA560_REAL must be float or double" in result.stderr


DEMOS = {
    "puma560_demo": (["puma560.c"], ["T =", "Ja ="]),
    "puma560_control_demo": (
        ["puma560.c", "puma560_control.c"],
        ["pid_gravity: max joint error", "computed_torque: max joint error"],
    ),
}


@pytest.mark.parametrize("cc", compilers())
@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("demo", sorted(DEMOS))
def test_demo_runs_clean_under_sanitizers(cc: str, real: str, demo: str, tmp_path: Path) -> None:
    require(cc)
    binary = tmp_path / "demo"
    command = [
        cc,
        *STRICT_C_FLAGS,
        "-g",
        "-O0",  # as tests/test_sanitized_functions.py: far faster to build, every check kept
        "-fsanitize=address,undefined",
        "-fno-sanitize-recover=all",
        "-fno-omit-frame-pointer",
        f"-DPUMA560_REAL={real}",
        f"-I{GENERATED / 'c'}",
        str(ROOT / "examples" / "c" / f"{demo}.c"),
        *(str(GENERATED / "c" / source) for source in DEMOS[demo][0]),
        "-o",
        str(binary),
        "-lm",
    ]
    build = subprocess.run(command, capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    run = subprocess.run([str(binary)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert all(text in run.stdout for text in DEMOS[demo][1]), run.stdout
    assert "runtime error" not in run.stderr and "ERROR: AddressSanitizer" not in run.stderr


def test_header_is_usable_from_cpp(tmp_path: Path) -> None:
    source = tmp_path / "use.cpp"
    source.write_text(
        '#include "puma560_control.h"\nint main() { double q[6] = {0}; double T[16];\n'
        "puma560_pid_state s; puma560_pid_reset(&s);\n"
        "puma560_fk(q, T); return T[15] == 1.0 ? 0 : 1; }\n"
    )
    command = [
        "g++",
        "-std=c++11",
        "-Wall",
        "-Wextra",
        "-Werror",
        f"-I{GENERATED / 'c'}",
        "-fsyntax-only",
        str(source),
    ]
    result = subprocess.run(command, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_cmake_builds_every_robot_library(tmp_path: Path) -> None:
    require("cmake")
    build = tmp_path / "build"
    configure = subprocess.run(
        ["cmake", "-S", str(GENERATED / "c"), "-B", str(build), "-DDHGEN_FLOAT=ON"],
        capture_output=True,
        text=True,
    )
    assert configure.returncode == 0, configure.stderr
    result = subprocess.run(["cmake", "--build", str(build)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    for robot in ROBOTS:
        assert (build / f"libdhgen_{robot}.a").exists()


def test_sincos_hook_replaces_the_sine_cosine_pairs(tmp_path: Path) -> None:
    """-DPUMA560_SINCOS=routine makes every sin/cos pair of one angle a call of the user's
    routine; the results equal the default build's to the last bit in double."""
    require("gcc")
    program = ROOT / "tests" / "data" / "sincos_hook.c"
    outputs = {}
    for hook in ([], ["-DPUMA560_SINCOS=counting_sincos"]):
        binary = tmp_path / ("hooked" if hook else "default")
        command = [
            "gcc",
            *STRICT_C_FLAGS,
            "-O0",  # the same values under ISO C; the 12,000 lines build several times faster
            "-fno-builtin",  # so gcc does not fuse sin and cos into sincos itself
            *hook,
            f"-I{GENERATED / 'c'}",
            str(program),
            str(GENERATED / "c" / "puma560.c"),
            "-o",
            str(binary),
            "-lm",
        ]
        subprocess.run(command, check=True, capture_output=True, text=True)
        outputs[bool(hook)] = subprocess.run([str(binary)], capture_output=True, text=True)
    assert outputs[True].stdout == outputs[False].stdout
    # the PUMA's model takes the sine and cosine of q1 .. q6 (and of q2 + q3) in pairs
    assert int(outputs[True].stderr.split()[1]) >= 6
