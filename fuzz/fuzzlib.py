"""Build and run the libFuzzer harnesses of fuzz/ on the generated C (used by tests/test_fuzz.py).

A harness is one fuzz_<function>.c built for one robot and one precision with clang's libFuzzer,
AddressSanitizer and UndefinedBehaviorSanitizer (-fno-sanitize-recover=all: the first report
ends the run). Per robot, robot_config() writes fuzz_robot.h from the generated numpy module
(joint and torque limits) and the generated header (the status codes each function documents).

By hand, from the repository root:
    .venv/bin/python -c "from fuzz import fuzzlib; print(fuzzlib.main())"
builds every target into build/fuzz and runs each for 20 s; a failing input is kept as
build/fuzz/<target>/crash-* and replays with `build/fuzz/<target>/fuzz_<function> crash-*`.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import re
import struct
import subprocess
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from verify.backends import STRICT_C_FLAGS  # the project's warning flags

ROOT = Path(__file__).resolve().parent.parent
FUZZ_DIR = ROOT / "fuzz"
GENERATED = ROOT / "generated"
C_DIR = GENERATED / "c"

SANITIZERS = ("-fsanitize=address,undefined", "-fno-sanitize-recover=all")
FUZZ_CFLAGS = ("-g", "-O1", "-fno-omit-frame-pointer")
# the generated <robot>.c at -O0: six times faster to build than at -O1 (its functions are
# long straight-line code), with the same coverage and sanitizer checks
ROBOT_CFLAGS = ("-g", "-O0", "-fno-omit-frame-pointer")
SANITIZER_ENV = {
    "ASAN_OPTIONS": "abort_on_error=0:detect_leaks=1:strict_string_checks=1",
    "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1",
}

# (robot, function): the harnesses; stanford's forward_dynamics is cheap to add but left out
# to keep the whole run under two minutes on two cores.
TARGETS = (
    ("puma560", "ik"),
    ("puma560", "jacobian_inverse"),
    ("puma560", "forward_dynamics"),
    ("stanford", "ik"),
    ("stanford", "jacobian_inverse"),
    ("panda", "ik_solve"),
)
# the harnesses of template-written files: their source beside <robot>.c, and macros: a
# smaller ik_solve budget, so that an unreachable target (all its attempts spent) does not
# slow the run to a few hundred inputs a second (the contract is the same for any budget)
EXTRA_SOURCES = {"ik_solve": "{robot}_ik_solve.c"}
EXTRA_MACROS = {"ik_solve": ("{P}_IK_SOLVE_ATTEMPTS=2", "{P}_IK_SOLVE_ITERATIONS=25")}
REALS = ("double", "float")
MAX_LEN = 256


@dataclass(frozen=True)
class Target:
    """One fuzz target: a harness built for one robot and precision."""

    robot: str
    function: str
    real: str

    @property
    def name(self) -> str:
        """Directory and report name, e.g. puma560_ik_double."""
        return f"{self.robot}_{self.function}_{self.real}"


@dataclass
class FuzzRun:
    """The outcome of one bounded libFuzzer run."""

    target: Target
    returncode: int
    executions: int
    seconds: float
    margins: dict[str, float] = field(default_factory=dict)
    violations: list[str] = field(default_factory=list)
    artifacts: list[str] = field(default_factory=list)
    log_tail: str = ""

    @property
    def ok(self) -> bool:
        """True when libFuzzer ran to its time limit with no crash, report or violation."""
        return self.returncode == 0 and not self.violations and not self.artifacts

    def as_json(self) -> dict[str, Any]:
        """The run as a JSON-ready dict."""
        return {
            "target": self.target.name,
            "returncode": self.returncode,
            "executions": self.executions,
            "seconds": round(self.seconds, 2),
            "execs_per_second": round(self.executions / max(self.seconds, 1e-9)),
            "margins": self.margins,
            "violations": self.violations,
            "artifacts": self.artifacts,
        }


def all_targets() -> list[Target]:
    """Every (robot, function) of TARGETS in double and float."""
    return [Target(robot, function, real) for robot, function in TARGETS for real in REALS]


def load_manifest() -> dict[str, Any]:
    """generated/manifest.json."""
    manifest: dict[str, Any] = json.loads((GENERATED / "manifest.json").read_text("utf-8"))
    return manifest


def numpy_module(robot: str) -> ModuleType:
    """Import generated/python/<robot>_numpy.py (standalone, numpy only)."""
    path = GENERATED / "python" / f"{robot}_numpy.py"
    spec = importlib.util.spec_from_file_location(f"_fuzz_{robot}_numpy", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def header_comment(robot: str, function: str) -> str:
    """The comment block above <robot>_<function> in generated/c/<robot>.h."""
    text = (C_DIR / f"{robot}.h").read_text("utf-8")
    match = re.search(rf"/\* {robot}_{function}: (.*?)\*/", text, re.DOTALL)
    if match is None:
        raise ValueError(f"no comment for {robot}_{function} in {robot}.h")
    return match.group(1)


def documented_statuses(robot: str, function: str, codes: dict[str, int]) -> list[int]:
    """Status codes named on the 'Returns' lines of the function's header comment."""
    prefix = robot.upper()
    token = re.compile(rf"(?<![A-Z0-9_])(?:{prefix}_)?((?:OK|E_[A-Z_]+|IK_[A-Z_]+))(?![A-Z0-9_])")
    found: list[int] = []
    for line in header_comment(robot, function).splitlines():
        if not line.strip().lstrip("*").strip().startswith("Returns"):
            continue
        for name in token.findall(line):
            if name in codes and codes[name] not in found:
                found.append(codes[name])
    return found


def reach(robot: str) -> float:
    """1.2 times the largest tool distance from the base over random in-limit configurations."""
    module = numpy_module(robot)
    rng = np.random.default_rng(1)
    q = rng.uniform(module.LOWER, module.UPPER, size=(4000, len(module.LOWER)))
    T = module.fk(q)
    return float(1.2 * np.linalg.norm(T[..., :3, 3], axis=-1).max())


def torque_scale(module: ModuleType) -> np.ndarray:
    """The actuator torque limits, or 100 N m (N) per joint when the robot file has none."""
    n = len(module.LOWER)
    limits = getattr(module, "TORQUE_LIMIT", None)
    return np.full(n, 100.0) if limits is None else np.asarray(limits, dtype=float)


def _c_array(values: Any) -> str:
    """A C initialiser of doubles, exact (repr)."""
    return "{ " + ", ".join(repr(float(v)) for v in values) + " }"


def robot_config(robot: str, manifest: dict[str, Any]) -> str:
    """The text of fuzz_robot.h: limits, reach and documented statuses of one robot."""
    module = numpy_module(robot)
    codes = manifest[robot]["status_codes"]
    lines = [
        f"/* fuzz_robot.h for {robot}: written by fuzz/fuzzlib.py from generated/python/"
        f"{robot}_numpy.py and generated/c/{robot}.h; do not edit. */",
        f"#define FUZZ_LOWER {_c_array(module.LOWER)}",
        f"#define FUZZ_UPPER {_c_array(module.UPPER)}",
        f"#define FUZZ_TORQUE_LIMIT {_c_array(torque_scale(module))}",
        f"#define FUZZ_REACH {reach(robot)!r}",
    ]
    for function in sorted(manifest[robot]["functions"]):
        statuses = documented_statuses(robot, function, codes)
        if statuses:
            values = ", ".join(str(s) for s in statuses)
            lines.append(f"#define FUZZ_STATUS_{function.upper()} {{ {values} }}")
    return "\n".join(lines) + "\n"


def _run(command: list[str], cwd: Path | None = None) -> None:
    """Run a build command; RuntimeError with its output when it fails."""
    result = subprocess.run(command, capture_output=True, text=True, cwd=cwd)
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)}\n{result.stdout}{result.stderr}")


def robot_flags(robot: str, real: str) -> list[str]:
    """Macros that select the robot and precision of a harness."""
    return [
        f"-DFUZZ_ROBOT={robot}",
        f"-DFUZZ_ROBOT_UPPER={robot.upper()}",
        f'-DFUZZ_HEADER="{robot}.h"',
        f'-DFUZZ_IK_SOLVE_HEADER="{robot}_ik_solve.h"',
        f"-D{robot.upper()}_REAL={real}",
    ]


def build(
    targets: list[Target], build_dir: Path, extra_flags: tuple[str, ...] = ()
) -> dict[Target, Path]:
    """Compile the generated C once per robot and precision, then link every harness."""
    manifest = load_manifest()
    build_dir.mkdir(parents=True, exist_ok=True)
    pairs = sorted({(t.robot, t.real) for t in targets})
    for robot in sorted({robot for robot, _ in pairs}):
        config = build_dir / robot / "fuzz_robot.h"
        config.parent.mkdir(parents=True, exist_ok=True)
        config.write_text(robot_config(robot, manifest), "utf-8")

    def compile_robot(pair: tuple[str, str]) -> None:
        """Compile <robot>.c for one precision with coverage and sanitizers."""
        robot, real = pair
        command = [
            "clang",
            *STRICT_C_FLAGS,
            *ROBOT_CFLAGS,
            "-fsanitize=fuzzer-no-link,address,undefined",
            "-fno-sanitize-recover=all",
            f"-D{robot.upper()}_REAL={real}",
            "-c",
            str(C_DIR / f"{robot}.c"),
            "-o",
            str(build_dir / f"{robot}_{real}.o"),
        ]
        _run(command)

    def link(target: Target) -> Path:
        """Compile and link one harness against its robot object."""
        out = build_dir / target.name / f"fuzz_{target.function}"
        out.parent.mkdir(parents=True, exist_ok=True)
        extra = EXTRA_SOURCES.get(target.function)
        sources = [] if extra is None else [str(C_DIR / extra.format(robot=target.robot))]
        macros = EXTRA_MACROS.get(target.function, ())
        sources = [*(f"-D{m.format(P=target.robot.upper())}" for m in macros), *sources]
        command = [
            "clang",
            *STRICT_C_FLAGS,
            *FUZZ_CFLAGS,
            "-fsanitize=fuzzer,address,undefined",
            "-fno-sanitize-recover=all",
            *robot_flags(target.robot, target.real),
            *extra_flags,
            f"-I{build_dir / target.robot}",
            f"-I{C_DIR}",
            str(FUZZ_DIR / f"fuzz_{target.function}.c"),
            *sources,
            str(build_dir / f"{target.robot}_{target.real}.o"),
            "-lm",
            "-o",
            str(out),
        ]
        _run(command)
        return out

    workers = max(2, os.cpu_count() or 2)
    with ThreadPoolExecutor(workers) as pool:
        list(pool.map(compile_robot, pairs))
        binaries = list(pool.map(link, targets))
    return dict(zip(targets, binaries, strict=True))


def _word(u: float) -> bytes:
    """The big-endian 16-bit word that fz_unit() maps to u in [-1, 1)."""
    w = min(max(round(u * 32768.0 + 32768.0), 0), 65535)
    return bytes(((w >> 8) & 0xFF, w & 0xFF))


def _joint_words(module: ModuleType, q: np.ndarray) -> bytes:
    """Words that fz_joint() maps to q (up to the 16-bit grid)."""
    lower, upper = np.asarray(module.LOWER), np.asarray(module.UPPER)
    u = (q - 0.5 * (lower + upper)) / (0.75 * (upper - lower))
    return b"".join(_word(float(x)) for x in u)


def _reals(values: Any, real: str) -> bytes:
    """Values packed as native reals of the build (what fz_raw() reads)."""
    fmt = "f" if real == "float" else "d"
    return struct.pack(f"={len(values)}{fmt}", *[float(v) for v in values])


def seeds(target: Target) -> list[bytes]:
    """A few meaningful and hostile starting inputs for one target."""
    module = numpy_module(target.robot)
    n = len(module.LOWER)
    rng = np.random.default_rng(7)
    huge = 1e30 if target.real == "float" else 1e300
    inside = rng.uniform(module.LOWER, module.UPPER, size=(3, n))
    singular = np.clip(np.zeros(n), module.LOWER, module.UPPER)
    hostile = [
        np.zeros(n),
        np.full(n, math.nan),
        np.full(n, math.inf),
        np.full(n, -math.inf),
        np.full(n, huge),
        np.full(n, -0.0),
        np.full(n, 5e-324 if target.real == "double" else 1e-45),
    ]
    out: list[bytes] = []
    if target.function == "ik":
        identity = np.eye(4)
        poses = [module.fk(q).reshape(16) for q in [*inside, singular]]
        for q in [*inside, singular]:
            out.append(b"\x01" + _joint_words(module, q))
        rotation = [_word(0.9999), _word(0.0), _word(0.0), _word(0.0)]
        out.append(b"\x00" + b"".join(rotation) + _word(0.4) + _word(0.1) + _word(0.2))
        for T in [*poses, identity.reshape(16)]:
            out.append(b"\x02" + _reals(T, target.real))
        for h in hostile:
            out.append(b"\x02" + _reals(np.resize(h, 16), target.real))
        nan_corner = poses[0].copy()
        nan_corner[15] = math.nan
        out.append(b"\x02" + _reals(nan_corner, target.real))
    elif target.function == "ik_solve":
        for q in inside:
            out.append(b"\x00" + _joint_words(module, q) + _joint_words(module, 0.9 * q))
            T = module.fk(q).reshape(16)
            out.append(b"\x01" + _reals(T, target.real) + _reals(q + 0.5, target.real))
        for h in hostile:
            out.append(
                b"\x01" + _reals(np.eye(4).reshape(16), target.real) + _reals(h, target.real)
            )
            out.append(
                b"\x01" + _reals(np.resize(h, 16), target.real) + _reals(inside[0], target.real)
            )
    elif target.function == "jacobian_inverse":
        for q in [*inside, singular]:
            out.append(b"\x00" + _joint_words(module, q))
            out.append(b"\x01" + _reals(q, target.real))
        for h in hostile:
            out.append(b"\x01" + _reals(h, target.real))
    else:
        for q in [*inside, singular]:
            words = b"".join(
                _joint_words(module, q)[2 * i : 2 * i + 2] + _word(0.1) + _word(-0.2)
                for i in range(n)
            )
            out.append(b"\x00" + words)
            out.append(
                b"\x01" + _reals(np.stack([q, 0.5 * q, 10 * q], axis=1).ravel(), target.real)
            )
        for h in hostile:
            out.append(b"\x01" + _reals(np.repeat(h, 3), target.real))
    return out


def write_seeds(target: Target, directory: Path) -> int:
    """Write the seeds of a target as seed_NNN files; returns how many."""
    directory.mkdir(parents=True, exist_ok=True)
    data = seeds(target)
    for k, blob in enumerate(data):
        (directory / f"seed_{k:03d}").write_bytes(blob)
    return len(data)


_EXECUTED = re.compile(r"stat::number_of_executed_units:\s*(\d+)")
_DONE = re.compile(r"Done (\d+) runs in (\d+) second")
_MARGIN = re.compile(r"^FUZZ MARGIN (\S+) (\S+)$", re.MULTILINE)
_VIOLATION = re.compile(
    r"^(FUZZ CONTRACT VIOLATION.*|.*runtime error:.*|.*ERROR: (?:AddressSanitizer|libFuzzer|"
    r"UndefinedBehaviorSanitizer|LeakSanitizer).*)$",
    re.MULTILINE,
)


def run(target: Target, binary: Path, work_dir: Path, seconds: int, seed: int = 1) -> FuzzRun:
    """Run one harness for a bounded time from its seeds; parse executions and findings.

    seed: libFuzzer's random seed (0: libFuzzer picks one); fixed by default, so that a run
    repeats the same mutations and a failure reproduces."""
    corpus = work_dir / "corpus"
    seed_dir = work_dir / "seeds"
    artifacts = work_dir / "artifacts"
    corpus.mkdir(parents=True, exist_ok=True)
    artifacts.mkdir(parents=True, exist_ok=True)
    write_seeds(target, seed_dir)
    command = [
        str(binary),
        f"-max_total_time={seconds}",
        f"-max_len={MAX_LEN}",
        "-timeout=10",
        "-rss_limit_mb=2048",
        "-print_final_stats=1",
        f"-seed={seed}",
        f"-artifact_prefix={artifacts}/",
        str(corpus),
        str(seed_dir),
    ]
    env = {**os.environ, **SANITIZER_ENV}
    result = subprocess.run(
        command, capture_output=True, text=True, env=env, timeout=seconds + 120, errors="replace"
    )
    log = result.stdout + result.stderr
    (work_dir / "fuzz.log").write_text(log, "utf-8")
    executed = _EXECUTED.search(log)
    done = _DONE.search(log)
    executions = int(executed.group(1)) if executed else int(done.group(1)) if done else 0
    elapsed = float(done.group(2)) if done else float(seconds)
    margins: dict[str, float] = {}
    for check, value in _MARGIN.findall(log):
        margins[check] = max(margins.get(check, 0.0), float(value))
    return FuzzRun(
        target=target,
        returncode=result.returncode,
        executions=executions,
        seconds=elapsed,
        margins=margins,
        violations=_VIOLATION.findall(log)[:20],
        artifacts=sorted(p.name for p in artifacts.iterdir()),
        log_tail="\n".join(log.splitlines()[-60:]),
    )


def run_all(
    targets: list[Target],
    binaries: dict[Target, Path],
    work_dir: Path,
    seconds: int,
    seed: int = 1,
) -> list[FuzzRun]:
    """Run the targets concurrently, one per core (at least two at a time)."""
    workers = max(2, os.cpu_count() or 2)
    with ThreadPoolExecutor(workers) as pool:
        futures = [
            pool.submit(run, t, binaries[t], work_dir / t.name, seconds, seed) for t in targets
        ]
        return [f.result() for f in futures]


def main(seconds: int = 20) -> str:
    """Build and run every target under build/fuzz; returns the JSON summary."""
    build_dir = ROOT / "build" / "fuzz"
    targets = all_targets()
    binaries = build(targets, build_dir)
    runs = run_all(targets, binaries, build_dir, seconds)
    return json.dumps([r.as_json() for r in runs], indent=2)
