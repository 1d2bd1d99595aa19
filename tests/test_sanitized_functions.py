"""Every generated function of every robot, and the controller steps, under AddressSanitizer
and UndefinedBehaviorSanitizer (-fno-sanitize-recover=all: the first report aborts), built
with gcc and clang, in double and float.

A C driver is written at test time from generated/manifest.json: per function, every input
and output is its own malloc'ed buffer of exactly the manifest's size (an access one element
out of bounds is an ASan report), outputs are prefilled with a sentinel byte pattern, and the
function is called on inputs read from a file: SANE random in-limit samples, then HOSTILE
ones (0, -0.0, +-huge, NaN, +-inf, the smallest subnormal; in every input at once, in one
input, in one element of one input). The driver checks, and reports each failure as
VIOLATION (exit 1):
  every output element written (no sentinel left);
  an int output holds a status code of the manifest;
  a status return is one the function's header comment documents, and any status other than
  OK comes with every real output zero (the generated numpy module's stated contract);
  a count return (ik) lies in [0, rows] and equals the number of rows with status >= 0;
  on a SANE sample, outputs are finite (for ik, the rows with status >= 0);
  a status function returning OK has finite outputs on every sample, HOSTILE ones included
  (NaN or infinite arguments give E_INVALID_ARGUMENT, overflowing results E_OVERFLOW).
Controller steps (<robot>_control.h; not in the manifest, their signatures are fixed): valid
inputs give OK, a finite torque within +-tau_max and an integral within its clamp; invalid ones
(NaN or infinite entries, negative gains or limits, dt <= 0, NaN or infinite dt) give
E_INVALID_ARGUMENT, tau zero and the state unchanged; huge but finite inputs give OK with a
finite |tau| <= tau_max, or E_OVERFLOW with tau zero and the state unchanged.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fuzz import fuzzlib
from tests.conftest import GENERATED, SANITIZE, STRICT_C_FLAGS, compilers, require

C_DIR = GENERATED / "c"
REALS = ("double", "float")
SANE_SAMPLES = 300
CONTROL_SANE = 200
# -O0: compiles the 6000-line files several times faster than -O1, with every check in place;
# -g1: the line tables that the reports' stack traces need, without the variables' debug
# information (a tenth of gcc's build time).
OPT = ("-O0", "-g1", "-fno-omit-frame-pointer")
SANITIZER_ENV = {
    "ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0:detect_stack_use_after_return=1",
    "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1",
}
SANE, HOSTILE = 0.0, 1.0
# Sample kinds, as in fuzz/sanitized_driver.h. Controller flags: INVALID_CT, a bad qdd_des,
# which only computed_torque_step reads.
VALID, INVALID, VALID_HUGE, INVALID_CT = 0.0, 1.0, 2.0, 3.0


def manifest() -> dict[str, Any]:
    """generated/manifest.json."""
    data: dict[str, Any] = json.loads((GENERATED / "manifest.json").read_text("utf-8"))
    return data


def size(shape: list[int]) -> int:
    """Number of elements of a manifest shape."""
    return int(np.prod(shape)) if shape else 1


def hostile_values(real: str) -> list[float]:
    """0, -0.0, +-huge, NaN, +-inf and the smallest subnormal of the real type."""
    huge = 1e38 if real == "float" else 1e300
    tiny = 1e-45 if real == "float" else 5e-324
    return [0.0, -0.0, huge, -huge, math.nan, math.inf, -math.inf, tiny]


class Inputs:
    """Sane random inputs of one robot by argument name."""

    def __init__(self, robot: str, seed: int) -> None:
        """Limits, torque scale, nominal parameters and reach of the robot; a seeded rng."""
        self.module = fuzzlib.numpy_module(robot)
        self.rng = np.random.default_rng(seed)
        self.lower = np.asarray(self.module.LOWER, dtype=float)
        self.upper = np.asarray(self.module.UPPER, dtype=float)
        self.torque = fuzzlib.torque_scale(self.module)
        self.nominal = np.asarray(self.module.nominal_parameters(), dtype=float)
        self.reach = fuzzlib.reach(robot)

    def joints(self) -> np.ndarray:
        """q in the joint limits widened by 5% of the range."""
        span = self.upper - self.lower
        return self.rng.uniform(self.lower - 0.05 * span, self.upper + 0.05 * span)

    def pose(self) -> np.ndarray:
        """Mostly fk of random joints; else a random rigid transform in the reach."""
        if self.rng.random() < 0.7:
            return np.asarray(self.module.fk(self.joints()), dtype=float).reshape(16)
        w, x, y, z = self.rng.normal(size=4) / 1.0
        n = math.sqrt(w * w + x * x + y * y + z * z)
        w, x, y, z = w / n, x / n, y / n, z / n
        R = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = self.rng.uniform(-self.reach, self.reach, size=3)
        return T.reshape(16)

    def value(self, name: str, n: int) -> np.ndarray:
        """A sane value of the argument called name, of n elements."""
        if name in ("q", "q_ref", "q_des") and n == len(self.lower):
            return self.joints()
        if name in ("qd", "qd_des"):
            return self.rng.uniform(-3.0, 3.0, size=n)
        if name in ("qdd", "qdd_des"):
            return self.rng.uniform(-10.0, 10.0, size=n)
        if name == "tau" and n == len(self.torque):
            return self.rng.uniform(-1.0, 1.0, size=n) * self.torque
        if name == "params" and n == len(self.nominal):
            return self.nominal * self.rng.uniform(0.8, 1.2, size=n)
        if name == "T" and n == 16:
            return self.pose()
        return self.rng.uniform(-1.0, 1.0, size=n)


def function_samples(
    robot: str, spec: dict[str, Any], real: str, inputs: Inputs
) -> list[tuple[float, list[np.ndarray]]]:
    """(kind, inputs) samples of one function: SANE_SAMPLES sane, then the hostile ones."""
    args = [(a["name"], size(a["shape"])) for a in spec["inputs"]]
    out: list[tuple[float, list[np.ndarray]]] = []
    for _ in range(SANE_SAMPLES):
        out.append((SANE, [inputs.value(name, n) for name, n in args]))
    if not args:
        return out
    for h in hostile_values(real):
        out.append((HOSTILE, [np.full(n, h) for _, n in args]))
        for j, (_, n) in enumerate(args):
            one = [inputs.value(name, m) for name, m in args]
            one[j] = np.full(n, h)
            out.append((HOSTILE, one))
            element = [inputs.value(name, m) for name, m in args]
            element[j][inputs.rng.integers(n)] = h
            out.append((HOSTILE, element))
    return out


def control_samples(robot: str, real: str, inputs: Inputs) -> list[np.ndarray]:
    """Controller samples: flag, gains (5 x n), integral, q, qd, q_des, qd_des, qdd_des, dt."""
    n = len(inputs.lower)
    rng = inputs.rng
    huge = hostile_values(real)[2]

    def valid() -> list[np.ndarray]:
        """One valid sample: non-negative gains, the integral within its clamp, dt > 0."""
        limit = rng.uniform(0.0, 2.0, size=n)
        return [
            rng.uniform(0.0, 500.0, size=n),  # kp
            rng.uniform(0.0, 50.0, size=n),  # kd
            rng.uniform(0.0, 100.0, size=n),  # ki
            limit,  # integral_limit
            inputs.torque * rng.uniform(0.0, 1.0, size=n),  # tau_max
            rng.uniform(-1.0, 1.0, size=n) * limit,  # integral
            inputs.value("q", n),
            inputs.value("qd", n),
            inputs.value("q", n),
            inputs.value("qd", n),
            inputs.value("qdd", n),
            np.array([rng.choice([1e-4, 1e-3, 1e-2])]),  # dt
        ]

    samples: list[tuple[float, list[np.ndarray]]] = [(VALID, valid()) for _ in range(CONTROL_SANE)]
    zero = valid()
    for k in (0, 1, 2, 3, 4):
        zero[k] = np.zeros(n)  # zero gains, limits and saturation are valid
    zero[5] = np.zeros(n)
    samples.append((VALID, zero))
    for field in range(12):
        bad_values = [math.nan, math.inf, -math.inf]
        if field <= 4 or field == 11:
            bad_values += [-1.0, -1e-3]  # a negative gain, limit or dt
        if field == 11:
            bad_values += [0.0, -0.0]  # dt must be > 0
        for bad in bad_values:
            sample = valid()
            sample[field] = sample[field].copy()
            sample[field][rng.integers(len(sample[field]))] = bad
            samples.append((INVALID_CT if field == 10 else INVALID, sample))
    for field in range(6, 11):
        sample = valid()
        sample[field] = np.full(n, huge) * rng.choice([-1.0, 1.0], size=n)
        samples.append((VALID_HUGE, sample))
    return [np.concatenate([[flag], *parts]) for flag, parts in samples]


def driver_source(robot: str, spec: dict[str, Any], samples: dict[str, int], n_control: int) -> str:
    """The C driver of one robot: fuzz/sanitized_driver.h, one run_<function>() per function."""
    codes = ", ".join(str(v) for v in sorted(set(spec["status_codes"].values())))
    lines = [
        f"/* Sanitizer driver of {robot}: written by tests/test_sanitized_functions.py. */",
        f'#include "{robot}.h"',
        f'#include "{robot}_control.h"',
        f"#define SD_ROBOT {robot}",
        f"#define SD_ROBOT_UPPER {robot.upper()}",
        f"#define SD_ALL_CODES {{ {codes} }}",
        '#include "sanitized_driver.h"',
        "",
    ]
    for name, fn in sorted(spec["functions"].items()):
        lines += function_runner(robot, name, fn, samples[name], spec["status_codes"])
    lines += ["int main(int argc, char **argv)", "{", "    if (!sd_open(argc, argv)) {"]
    lines += ["        return 2;", "    }"]
    lines += [f"    run_{name}();" for name in sorted(spec["functions"])]
    lines += [f"    run_control({n_control});", "    return sd_finish();", "}", ""]
    return "\n".join(lines)


def function_runner(
    robot: str, name: str, fn: dict[str, Any], count: int, codes: dict[str, int]
) -> list[str]:
    """C of run_<name>(): read, call and check `count` samples of one generated function."""
    documented = fuzzlib.documented_statuses(robot, name, codes)
    ins = [(a["name"], size(a["shape"])) for a in fn["inputs"]]
    outs = [(o["name"], size(o["shape"]), o.get("dtype", "real")) for o in fn["outputs"]]
    returns = fn.get("returns")
    status_return = bool(fn.get("returns_status")) or returns == "status"
    args = ", ".join([f"in_{n}" for n, _ in ins] + [f"out_{n}" for n, _, _ in outs])
    statuses = ", ".join(map(str, documented)) or "0"
    c = [
        f"static void run_{name}(void)",
        "{",
        f"    static const int documented[] = {{ {statuses} }};",
        f"    const size_t n_documented = {len(documented)};",
        "    size_t s;",
        f"    for (s = 0; s < {count}; ++s) {{",
        "        real *kind = take(1);",
        "        int finite_in = 1;",
        "        int rc = 0;",
    ]
    for n, k in ins:
        c.append(f"        real *in_{n} = take({k});")
    for n, k, dtype in outs:
        ctype = "int" if dtype == "int" else "real"
        c.append(f"        {ctype} *out_{n} = ({ctype} *)sentinel({k} * sizeof({ctype}));")
    for n, k in ins:
        c.append(f"        finite_in = finite_in && all_finite(in_{n}, {k});")
    if status_return or returns is not None:
        c.append(f"        rc = {robot}_{name}({args});")
    else:
        c.append(f"        {robot}_{name}({args});")
    c += [
        "        calls++;",
        "        (void)rc;",
        "        (void)documented;",
        "        (void)n_documented;",
    ]
    c += ["        (void)finite_in;"]
    for n, k, dtype in outs:
        width = "sizeof(int)" if dtype == "int" else "sizeof(real)"
        what = f"output {n} not fully written"
        c.append(f'        check_written("{name}", "{what}", out_{n}, {k}, {width}, s);')
        if dtype == "int":
            c.append(f'        check_codes("{name}", out_{n}, {k}, s);')
    real_outs = [(n, k) for n, k, dtype in outs if dtype != "int"]
    if status_return:
        c.append(f'        check_status("{name}", rc, documented, n_documented, s);')
        for n, k in real_outs:
            c.append(f'        check_failure_zero("{name}", rc, out_{n}, {k}, s);')
            c.append(f'        check_ok_finite("{name}", rc, out_{n}, {k}, kind[0], finite_in, s);')
    elif returns == "count":
        status_name = next(n for n, _, dtype in outs if dtype == "int")
        rows_name, rows_size = real_outs[0]
        rows = fn["outputs"][0]["shape"][0]
        c.append(
            f'        check_count("{name}", rc, out_{status_name}, {rows}, out_{rows_name}, '
            f"{rows_size // rows}, kind[0], s);"
        )
    else:
        for n, k in real_outs:
            c.append(f'        check_sane_finite("{name}", out_{n}, {k}, kind[0], s);')
    c.append("        free(kind);")
    c += [f"        free(in_{n});" for n, _ in ins]
    c += [f"        free(out_{n});" for n, _, _ in outs]
    c += ["    }", "}", ""]
    return c


def write_driver(robot: str, real: str, directory: Path) -> tuple[Path, Path]:
    """The driver source and its input file for one robot and precision."""
    spec = manifest()[robot]
    inputs = Inputs(robot, seed=11)
    dtype = np.float32 if real == "float" else np.float64
    blobs: list[bytes] = []
    counts: dict[str, int] = {}
    for name, fn in sorted(spec["functions"].items()):
        samples = function_samples(robot, fn, real, inputs)
        counts[name] = len(samples)
        for kind, values in samples:
            blobs.append(np.concatenate([[kind], *values]).astype(dtype).tobytes())
    control = control_samples(robot, real, inputs)
    blobs += [sample.astype(dtype).tobytes() for sample in control]
    directory.mkdir(parents=True, exist_ok=True)
    source = directory / f"driver_{robot}.c"
    source.write_text(driver_source(robot, spec, counts, len(control)), "utf-8")
    data = directory / f"inputs_{robot}_{real}.bin"
    data.write_bytes(b"".join(blobs))
    return source, data


# Both compilers for the two reference robots (a closed-form and a pivoted-elimination arm),
# gcc for the others: their code comes from the same templates, and clang's -O0 sanitizer
# builds of the 7-joint arms' large sources are slow.
CLANG_ROBOTS = ("puma560", "stanford")
CASES = [
    (robot, real, cc)
    for robot in sorted(manifest())
    for real in REALS
    for cc in compilers()
    if cc == "gcc" or robot in CLANG_ROBOTS
]


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, str, str], Any]:
    """Build and run every (robot, real, compiler) driver, two at a time."""
    for cc in compilers():
        require(cc)
    base = Path(tmp_path_factory.mktemp("sanitized"))

    def one(case: tuple[str, str, str]) -> tuple[tuple[str, str, str], Any]:
        """Write, build and run one driver: (case, ("build", log) or ("run", result))."""
        robot, real, cc = case
        directory = base / f"{robot}_{real}_{cc}"
        with np.errstate(over="ignore"):
            source, data = write_driver(robot, real, directory)
        binary = directory / "driver"
        command = [
            cc,
            *STRICT_C_FLAGS,
            *OPT,
            *SANITIZE,
            f"-D{robot.upper()}_REAL={real}",
            f"-I{C_DIR}",
            f"-I{fuzzlib.FUZZ_DIR}",
            str(source),
            str(C_DIR / f"{robot}.c"),
            str(C_DIR / f"{robot}_control.c"),
            "-lm",
            "-o",
            str(binary),
        ]
        build = subprocess.run(command, capture_output=True, text=True)
        if build.returncode != 0:
            return case, ("build", " ".join(command) + "\n" + build.stdout + build.stderr)
        env = {**os.environ, **SANITIZER_ENV}
        result = subprocess.run(
            [str(binary), str(data)], capture_output=True, text=True, env=env, timeout=300
        )
        return case, ("run", result)

    with ThreadPoolExecutor(2) as pool:
        return dict(pool.map(one, CASES))


@pytest.mark.parametrize(("robot", "real", "cc"), CASES)
def test_sanitized(runs: dict[tuple[str, str, str], Any], robot: str, real: str, cc: str) -> None:
    """Every generated function and controller step: no sanitizer report, no violation."""
    stage, result = runs[(robot, real, cc)]
    assert stage == "run", f"build failed:\n{result}"
    output = result.stdout + result.stderr
    done = [line for line in result.stdout.splitlines() if line.startswith("DONE")]
    print(f"\n{robot} {real} {cc}: {done[0] if done else 'no DONE line'}")
    assert "runtime error" not in output and "Sanitizer" not in output, output[-6000:]
    assert result.returncode == 0, output[-6000:]
    assert done, output[-6000:]


CANARY = """\
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
int main(int argc, char **argv)
{
    int *p = (int *)malloc(4 * sizeof(int));
    int k = INT_MAX - 2;
    (void)argv;
    if (p == NULL) {
        return 2;
    }
    p[0] = 0;
    if (argc == 1) {
        p[argc + 3] = 1; /* one past the end */
    } else {
        k += argc; /* signed overflow with two arguments */
    }
    printf("%d %d\\n", p[0], k);
    free(p);
    return 0;
}
"""


@pytest.mark.parametrize("cc", compilers())
def test_sanitizers_report_the_canary(cc: str, tmp_path: Path) -> None:
    """The build flags above do catch a heap overflow and a signed overflow (and abort)."""
    require(cc)
    source = tmp_path / "canary.c"
    source.write_text(CANARY, "utf-8")
    binary = tmp_path / "canary"
    command = [cc, *STRICT_C_FLAGS, *OPT, *SANITIZE, str(source), "-o", str(binary)]
    subprocess.run(command, check=True, capture_output=True, text=True)
    env = {**os.environ, **SANITIZER_ENV}
    heap = subprocess.run([str(binary)], capture_output=True, text=True, env=env)
    assert heap.returncode != 0 and "heap-buffer-overflow" in heap.stderr, heap.stderr
    signed = subprocess.run([str(binary), "a", "b"], capture_output=True, text=True, env=env)
    assert signed.returncode != 0 and "signed integer overflow" in signed.stderr, signed.stderr
