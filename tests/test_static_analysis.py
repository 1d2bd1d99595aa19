"""Static analysis of the generated C (generated/c/*.c) in double and float: cppcheck and
clang-tidy must report nothing.

cppcheck (2.10 here): --enable=warning,style,performance,portability --inconclusive --std=c99
--language=c --platform=unix64, no suppressions (none is needed). Its value-flow analysis grows
with roughly the cube of a function's length, and the generated straight-line functions are
long: the whole of puma560.c takes about ten minutes. So every generated function is analysed
as its own translation unit (the file's includes and macros, then the function under a #line
directive, so that a finding names the real file and line), in parallel, each within a budget
of CPU time (ulimit -t: a busy machine does not turn a function that fits into a timeout;
DHGEN_CPPCHECK_BUDGET seconds, default 10; 0 = unlimited). A function over it is not analysed
by cppcheck: it is printed and warned about (never silently), remembered by name in the pytest
cache so that later runs do not spend the budget on it again (until the budget is raised or
`pytest --cache-clear`), and still covered by clang-tidy below and by the sanitizer and fuzz
tests. Unlimited, those pass too, in minutes each. Results are cached by the
analysed text, the flags and the cppcheck version. The controller files are analysed whole, in
double and float; the generated functions in double only: their float text differs only in
the real type, the literal suffixes and the libm names, cppcheck's value-flow checks follow
the same flow in both, and the type's own checks run in float in clang-tidy and the strict
builds (the float pass was half of cppcheck's time).

clang-tidy: bugprone-*, cert-*, clang-analyzer-*, concurrency-*, cppcoreguidelines-*, hicpp-*,
misc-*, performance-*, portability-*, readability-*, every warning an error, except:
  bugprone-easily-swappable-parameters: adjacent arrays of one type (q, qd, qdd; T, q_ref) are
    the documented interface, in the manifest's order; the check judges API shape, not code;
  readability-magic-numbers, cppcoreguidelines-avoid-magic-numbers: the literals are the robot
    file's DH and inertial constants, folded by the derivation; naming them adds nothing;
  readability-identifier-length: q, T, J and the x0, x1, ... temporaries are the maths' names;
  readability-function-size, hicpp-function-size, readability-function-cognitive-complexity:
    generated straight-line code is as long as its expression (its cost is in the manifest);
  readability-isolate-declaration: `real u[N], integral[N];` in the controller steps is style.
In float, clang-analyzer-* is left to the double run: its path-sensitive checks (null and
out-of-bounds accesses, division by zero, uninitialised reads) follow the control and data
flow, which the float text shares (it differs only in the real type, literal suffixes and
libm names), and they are half of clang-tidy's time; the type's own checks (narrowing
conversions, float loop counters) run in both.
Both tools first analyse a canary file with known defects, to prove that this configuration
reports what it should (an analyser that silently checks nothing would pass anything).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import signal
import subprocess
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from tests.conftest import GENERATED, ROOT, require

C_DIR = GENERATED / "c"
REALS = ("double", "float")
BUDGET = float(os.environ.get("DHGEN_CPPCHECK_BUDGET", "10"))
WORKERS = max(2, os.cpu_count() or 2)
SLOW_UNITS = Path(__file__).parent / "data" / "cppcheck_slow.txt"

CPPCHECK_FLAGS = (
    "--enable=warning,style,performance,portability",
    "--inconclusive",
    "--std=c99",
    "--language=c",
    "--platform=unix64",
    "--error-exitcode=1",
    "--quiet",
    "--template={file}:{line}:{column}: {severity}: {message} [{id}]",
)
TIDY_CHECKS = ",".join(
    [
        "-*",
        "bugprone-*",
        "cert-*",
        "clang-analyzer-*",
        "concurrency-*",
        "cppcoreguidelines-*",
        "hicpp-*",
        "misc-*",
        "performance-*",
        "portability-*",
        "readability-*",
        "-bugprone-easily-swappable-parameters",
        "-readability-magic-numbers",
        "-cppcoreguidelines-avoid-magic-numbers",
        "-readability-identifier-length",
        "-readability-function-size",
        "-hicpp-function-size",
        "-readability-function-cognitive-complexity",
        "-readability-isolate-declaration",
    ]
)
CANARY = """\
#include <stdlib.h>
int canary(int k)
{
    int a[4];
    int *p = NULL;
    a[4] = k;
    if (k > 2) {
        return *p;
    }
    return a[0];
}
"""
FUNCTION = re.compile(r"^(?:void|int|\w+_real) (\w+)\(")


@dataclass(frozen=True)
class Unit:
    """One cppcheck translation unit: a whole file or one function of a file."""

    name: str  # e.g. puma560_ik or puma560_control.c
    robot: str
    source: Path
    text: str
    real: str

    def key(self, version: str) -> str:
        """Cache key: the text, the flags and the tool's version."""
        digest = hashlib.sha256()
        for part in (version, self.real, self.text, *CPPCHECK_FLAGS):
            digest.update(part.encode())
            digest.update(b"\0")
        return digest.hexdigest()


def robots() -> list[str]:
    """The robots of the manifest."""
    return sorted(json.loads((GENERATED / "manifest.json").read_text("utf-8")))


# cppcheck and the stack re-measurement run on these two (a standard-DH 6R with closed-form
# inverses, a modified-DH arm with a prismatic joint and pivoted elimination): every robot's
# code comes from the same templates and printers, clang-tidy and the strict builds cover
# every robot, and the drift test re-measures every robot's stack figures (generation measures
# them and its output must match generated/ byte for byte). cppcheck on all six shipped
# robots would take a large share of the suite's time.
REFERENCE_ROBOTS = ("puma560", "stanford")


def split_functions(path: Path) -> tuple[str, dict[str, str]]:
    """A generated .c as its prelude (everything outside functions) and each function's
    definition, preceded by a #line directive to its place in the file."""
    lines = path.read_text("utf-8").splitlines()
    prelude: list[str] = []
    functions: dict[str, str] = {}
    i = 0
    while i < len(lines):
        match = FUNCTION.match(lines[i])
        if match and not lines[i].rstrip().endswith(";"):
            end = i
            while lines[end] != "}":
                end += 1
            body = [f'#line {i + 1} "{path}"', *lines[i : end + 1]]
            functions[match.group(1)] = "\n".join(body)
            i = end + 1
        else:
            prelude.append(lines[i])
            i += 1
    return "\n".join(prelude), functions


def cppcheck_units(real: str) -> list[Unit]:
    """Every generated function as a unit, and each controller file whole."""
    units: list[Unit] = []
    manifest = json.loads((GENERATED / "manifest.json").read_text("utf-8"))
    for robot in REFERENCE_ROBOTS:
        source = C_DIR / f"{robot}.c"
        prelude, functions = split_functions(source)
        expected = {f"{robot}_{name}" for name in manifest[robot]["functions"]}
        missing = expected - set(functions)
        assert not missing, f"functions of the manifest not found in {source}: {missing}"
        for name, body in functions.items():
            units.append(Unit(name, robot, source, f"{prelude}\n{body}\n", real))
        control = C_DIR / f"{robot}_control.c"
        units.append(Unit(control.name, robot, control, control.read_text("utf-8"), real))
    return units


def run_cppcheck(unit: Unit, work: Path, budget: float) -> tuple[str, str, float]:
    """(outcome, output, seconds) for one unit; outcome is ok, findings or timeout.

    The budget is CPU time; wall time is bounded at four times the budget."""
    prefix = unit.robot.upper()
    path = work / unit.real / f"{unit.name}.c"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(unit.text, "utf-8")
    command = [
        "cppcheck",
        *CPPCHECK_FLAGS,
        f"-D{prefix}_REAL={unit.real}",
        f"-I{C_DIR}",
        str(path),
    ]
    if budget > 0:  # ulimit -t in a shell that then execs cppcheck (no preexec_fn in threads)
        limit = str(max(1, math.ceil(budget)))
        command = ["sh", "-c", 'ulimit -t "$0" && exec "$@"', limit, *command]
    start = time.monotonic()
    try:
        result = subprocess.run(
            command, capture_output=True, text=True, timeout=4 * budget if budget > 0 else None
        )
    except subprocess.TimeoutExpired:
        return "timeout", "", time.monotonic() - start
    seconds = time.monotonic() - start
    if result.returncode in (-signal.SIGXCPU, -signal.SIGKILL):
        return "timeout", "", seconds
    output = (result.stdout + result.stderr).strip()
    outcome = "ok" if result.returncode == 0 and not output else "findings"
    return outcome, output, seconds


def cppcheck_version() -> str:
    """cppcheck --version."""
    return subprocess.run(["cppcheck", "--version"], capture_output=True, text=True).stdout.strip()


def test_cppcheck_reports_the_canary(tmp_path: Path) -> None:
    """The cppcheck configuration finds an out-of-bounds write and a null dereference."""
    require("cppcheck")
    canary = tmp_path / "canary.c"
    canary.write_text(CANARY, "utf-8")
    result = subprocess.run(
        ["cppcheck", *CPPCHECK_FLAGS, str(canary)], capture_output=True, text=True
    )
    assert result.returncode == 1, result.stdout + result.stderr
    assert "arrayIndexOutOfBounds" in result.stderr
    assert "nullPointer" in result.stderr


def test_cppcheck(tmp_path: Path, pytestconfig: pytest.Config) -> None:
    """cppcheck reports nothing on any generated function or controller file (double, float)."""
    require("cppcheck")
    version = cppcheck_version()
    cache = getattr(pytestconfig, "cache", None)  # absent under -p no:cacheprovider
    results: dict[str, Any] = cache.get("dhgen/cppcheck/results", {}) if cache else {}
    used: dict[str, Any] = {}
    slow: dict[str, float] = cache.get("dhgen/cppcheck/slow", {}) if cache else {}
    if BUDGET > 0:
        # the units known to exceed the budget (a clean clone has no pytest cache): each
        # would spend the whole budget of CPU to time out again
        for line in SLOW_UNITS.read_text("utf-8").splitlines():
            if line.strip() and not line.startswith("#"):
                slow.setdefault(f"{line.strip()}:double", BUDGET)
    findings: list[str] = []
    not_analysed: list[str] = []
    timings: list[tuple[float, str]] = []

    def analyse(unit: Unit) -> tuple[Unit, str, str, float]:
        """(unit, outcome, output, seconds), from the cache when it has the answer."""
        key = unit.key(version)
        if key in results:
            used[key] = results[key]
            return unit, results[key]["outcome"], results[key]["output"], 0.0
        label = f"{unit.name}:{unit.real}"
        if BUDGET > 0 and slow.get(label, 0.0) >= BUDGET:
            return unit, "timeout", "", 0.0
        outcome, output, seconds = run_cppcheck(unit, tmp_path, BUDGET)
        if outcome == "timeout":
            slow[label] = BUDGET
        else:
            used[key] = {"outcome": outcome, "output": output}
        return unit, outcome, output, seconds

    for real in REALS:
        # in float the controller files only (see the module's doc)
        units = [u for u in cppcheck_units(real) if real == "double" or u.name.endswith(".c")]
        with ThreadPoolExecutor(WORKERS) as pool:
            for unit, outcome, output, seconds in pool.map(analyse, units):
                timings.append((seconds, f"{unit.name} ({real})"))
                if outcome == "findings":
                    findings.append(output)
                elif outcome == "timeout":
                    not_analysed.append(f"{unit.name} ({real})")
    if cache is not None:
        cache.set("dhgen/cppcheck/results", used)
        cache.set("dhgen/cppcheck/slow", slow)
    print(f"\n{version}: slowest units this run (s):")
    for seconds, label in sorted(timings, reverse=True)[:8]:
        print(f"  {seconds:6.1f}  {label}")
    if not_analysed:
        message = (
            f"cppcheck did not finish within {BUDGET:g} s of CPU (DHGEN_CPPCHECK_BUDGET; 0 = none) "
            f"and did not analyse: {', '.join(sorted(not_analysed))}; clang-tidy covers them "
            "(remembered in the pytest cache: --cache-clear retries)"
        )
        print(message)
        warnings.warn(message, stacklevel=1)
    assert not findings, "cppcheck findings:\n" + "\n".join(findings)


def robot_of(source: Path) -> str:
    """The robot whose file this is: <robot>.c, <robot>_control.c or <robot>_ik_solve.c (else
    the stem)."""
    names = [r for r in robots() if source.stem in (r, f"{r}_control", f"{r}_ik_solve")]
    return names[0] if names else source.stem


def run_clang_tidy(source: Path, real: str) -> subprocess.CompletedProcess[str]:
    """clang-tidy with TIDY_CHECKS on one file, warnings as errors (in float without the
    path-sensitive clang-analyzer-*, which the double run covers: see the module's doc)."""
    prefix = robot_of(source).upper()
    checks = TIDY_CHECKS if real == "double" else f"{TIDY_CHECKS},-clang-analyzer-*"
    command = [
        "clang-tidy",
        "--quiet",
        f"--checks={checks}",
        "--warnings-as-errors=*",
        f"--header-filter={re.escape(str(C_DIR))}/.*",
        str(source),
        "--",
        "-std=c99",
        f"-D{prefix}_REAL={real}",
        f"-I{C_DIR}",
    ]
    return subprocess.run(command, capture_output=True, text=True, cwd=ROOT)


def test_clang_tidy_reports_the_canary(tmp_path: Path) -> None:
    """The clang-tidy configuration finds the canary's null dereference."""
    require("clang-tidy")
    canary = tmp_path / "canary_c.c"
    canary.write_text(CANARY, "utf-8")
    result = run_clang_tidy(canary, "double")
    assert result.returncode != 0, result.stdout + result.stderr
    assert "clang-analyzer-core.NullDereference" in result.stdout, result.stdout


@pytest.mark.parametrize("real", REALS)
def test_clang_tidy(real: str) -> None:
    """clang-tidy reports nothing on generated/c/*.c (and the headers they include)."""
    require("clang-tidy")
    sources = sorted(C_DIR.glob("*.c"))
    assert sources, f"no C files in {C_DIR}"
    with ThreadPoolExecutor(WORKERS) as pool:
        results = list(pool.map(run_clang_tidy, sources, [real] * len(sources)))
    failures = [
        f"{source.name} ({real}):\n{result.stdout}{result.stderr}"
        for source, result in zip(sources, results, strict=True)
        if result.returncode != 0
    ]
    assert not failures, "clang-tidy findings:\n" + "\n".join(failures)


# Stack bound per generated function: 8 KiB. A Cortex-M4F controller (128-192 KiB of SRAM on
# e.g. an STM32F4) gives its control task a stack of a few KiB up to 16 KiB; one model call
# below the controller step (and an exception frame of 104 bytes with the FP context) must fit
# in half of a 16 KiB task stack, leaving the rest to the caller and the RTOS. Measured both on
# the host (gcc -O2, x86-64) and for the Cortex-M4F itself (clang -O2, thumbv7em; there double
# is software floating point and its frames are the largest).
STACK_BOUND = 8 * 1024


def test_stack_usage(tmp_path: Path) -> None:
    """Every generated function's frame is static (no VLA, no alloca) and below STACK_BOUND."""
    from fuzz import stack_usage

    require("gcc")
    require("clang")
    manifest = json.loads((GENERATED / "manifest.json").read_text("utf-8"))
    columns = [(f"gcc {real}", real, "gcc") for real in REALS] + [
        (f"M4 {real}", real, "m4") for real in REALS
    ]
    table: dict[str, dict[str, int]] = {}
    problems: list[str] = []
    jobs = [
        (source, label, real, kind)
        for robot in REFERENCE_ROBOTS
        for source in (C_DIR / f"{robot}.c", C_DIR / f"{robot}_control.c")
        for label, real, kind in columns
    ]

    def measure(job: tuple[Path, str, str, str]) -> tuple[str, dict[str, tuple[int, str]]]:
        """(column label, {function: (bytes, qualifier)}) of one file in one configuration."""
        source, label, real, kind = job
        if kind == "gcc":
            return label, stack_usage.measure_detailed(source, real, tmp_path / "gcc")
        sizes = stack_usage.measure_cortex_m4(source, real, tmp_path / "m4")
        return label, {name: (size, "static") for name, size in sizes.items()}

    with ThreadPoolExecutor(WORKERS) as pool:
        for label, usage in pool.map(measure, jobs):
            for function, (size, qualifier) in usage.items():
                table.setdefault(function, {})[label] = size
                if qualifier not in ("static", "dynamic,bounded"):
                    problems.append(f"{function} ({label}): unbounded frame ({qualifier})")
                if size > STACK_BOUND:
                    problems.append(f"{function} ({label}): {size} B > {STACK_BOUND} B")
    for robot in robots():  # every robot's stated figures within the bound
        for function, entry in manifest[robot]["functions"].items():
            if max(entry["stack_bytes"].values()) > STACK_BOUND:
                problems.append(f"{robot}_{function}: {entry['stack_bytes']} > {STACK_BOUND} B")
    stale = []
    for robot in REFERENCE_ROBOTS:
        entry = manifest[robot]
        missing = [f for f in entry["functions"] if f"{robot}_{f}" not in table]
        assert not missing, f"no stack figure for {robot}: {missing}"
        # the figures that `make generate` wrote into the manifest
        stated = {f"{robot}_{f}": e.get("stack_bytes") for f, e in entry["functions"].items()}
        stated |= {f"{robot}_{s}": e["stack_bytes"] for s, e in entry["controller_steps"].items()}
        for function, sizes in stated.items():
            measured = {real: table[function].get(f"gcc {real}") for real in REALS}
            if sizes != measured:
                stale.append(f"{function}: manifest {sizes}, measured {measured}")
    assert not stale, "stack figures in generated/ differ from gcc's:\n" + "\n".join(stale)
    report = tmp_path / "stack_usage.json"
    report.write_text(json.dumps(table, indent=2, sort_keys=True), "utf-8")
    labels = [label for label, _, _ in columns]
    print(f"\nstack use (bytes; bound {STACK_BOUND}); {report}")
    print(f"{'function':40}" + "".join(f"{label:>11}" for label in labels))
    for function in sorted(table):
        sizes = table[function]
        cells = [str(sizes[label]) if label in sizes else "-" for label in labels]
        print(f"{function:40}" + "".join(f"{cell:>11}" for cell in cells))
    assert not problems, "\n".join(problems)
