"""Stack use of the generated C functions, measured at generation time (gcc -fstack-usage), so
that every function's comment and the manifest state it (issue 8: a firmware engineer sizes
task stacks from it).

The rendered C of one robot is compiled in a temporary folder, in double and in float, at -O2.
A .su line is `file.c:LINE:COL:function<TAB>bytes<TAB>qualifier`, qualifier `static` (a fixed
frame), `dynamic` or `dynamic,bounded` (alloca or a variable-length array; the generated code
has neither). The figure is the function's own frame: the generated functions call only libm
and, in <robot>_control.c, one model function.
"""

from __future__ import annotations

import functools
import hashlib
import shutil
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

COMPILER = "gcc"
OPTIMISATION = "-O2"
FLAGS = ("-std=c99", OPTIMISATION, "-fstack-usage")
REALS = ("double", "float")


@dataclass(frozen=True)
class StackUsage:
    """Bytes of stack per C function name and real type, and how they were measured."""

    measured_with: str  # e.g. "gcc 12.2.0 -O2, x86_64-linux-gnu"
    bytes: dict[str, dict[str, int]]  # {"puma560_fk": {"double": 16, "float": 16}, ...}
    source_sha256: str = ""  # of the compiler, its flags and the C compiled (see source_key)


def parse_su(text: str) -> dict[str, tuple[int, str]]:
    """{function: (bytes, qualifier)} from the text of a .su file."""
    usage: dict[str, tuple[int, str]] = {}
    for line in text.splitlines():
        if not line.strip():
            continue
        location, size, qualifier = line.rsplit("\t", 2)
        function = location.rsplit(":", 1)[1]
        usage[function] = (int(size), qualifier.strip())
    return usage


@functools.cache
def _tool_version() -> str | None:
    """The compiler's version and target triple, or None when it cannot be run."""
    if shutil.which(COMPILER) is None:
        return None
    try:
        version = subprocess.run(
            [COMPILER, "-dumpfullversion"], capture_output=True, text=True, check=True
        ).stdout.strip()
        target = subprocess.run(
            [COMPILER, "-dumpmachine"], capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    return f"{COMPILER} {version} {OPTIMISATION}, {target}"


def _compile(folder: Path, source: str, prefix: str, real: str) -> dict[str, tuple[int, str]]:
    obj = folder / f"{Path(source).stem}_{real}.o"
    command = [COMPILER, *FLAGS, f"-D{prefix}_REAL={real}", "-c", source, "-o", str(obj)]
    subprocess.run(command, cwd=folder, capture_output=True, text=True, check=True)
    return parse_su(obj.with_suffix(".su").read_text("utf-8"))


def source_key(files: dict[str, str], tool: str) -> str:
    """What the figures depend on: the compiler and its flags, and every C file compiled."""
    digest = hashlib.sha256("\0".join((tool, *FLAGS, *REALS)).encode())
    for path in sorted(p for p in files if _compiled(p)):
        digest.update(f"\0{path}\0".encode() + files[path].encode())
    return digest.hexdigest()


def _compiled(path: str) -> bool:
    return path.startswith("c/") and path.endswith((".c", ".h"))


def recorded(entry: object, files: dict[str, str], robot: str) -> StackUsage | None:
    """The figures of a robot's previous manifest entry when they were measured, with the
    compiler here, on exactly these C files (a regeneration that changed nothing need not
    compile again); None otherwise."""
    tool = _tool_version()
    if tool is None or not isinstance(entry, dict):
        return None
    key = source_key(files, tool)
    if entry.get("stack_measured_with") != tool or entry.get("stack_source_sha256") != key:
        return None
    usage: dict[str, dict[str, int]] = {}
    sections = [
        *entry.get("functions", {}).items(),
        *entry.get("controller_steps", {}).items(),
        *entry.get("solvers", {}).items(),
    ]
    for function, record in sections:
        sizes = record.get("stack_bytes") if isinstance(record, dict) else None
        if not isinstance(sizes, dict) or set(sizes) != set(REALS):
            return None
        usage[f"{robot}_{function}"] = {real: int(sizes[real]) for real in REALS}
    return StackUsage(tool, usage, key)


def measure(files: dict[str, str], prefix: str) -> StackUsage | None:
    """Compile the C sources among `files` ({relative path: text}) in double and float and
    read each function's frame size; None when the compiler is missing or fails."""
    tool = _tool_version()
    if tool is None:
        return None
    key = source_key(files, tool)
    with tempfile.TemporaryDirectory(prefix="dhgen-stack-") as tmp:
        folder = Path(tmp)
        sources = []
        for path, text in files.items():
            if _compiled(path):
                (folder / Path(path).name).write_text(text, "utf-8")
                if path.endswith(".c"):
                    sources.append(Path(path).name)
        jobs = [(source, real) for source in sorted(sources) for real in REALS]
        try:
            with ThreadPoolExecutor(max_workers=len(jobs) or 1) as pool:
                results = list(pool.map(lambda job: _compile(folder, job[0], prefix, job[1]), jobs))
        except (OSError, subprocess.CalledProcessError):
            return None
    usage: dict[str, dict[str, int]] = {}
    for (_, real), found in zip(jobs, results, strict=True):
        for function, (size, _) in found.items():
            usage.setdefault(function, {})[real] = size
    sizes = {f: usage[f] for f in sorted(usage) if len(usage[f]) == len(REALS)}
    return StackUsage(tool, sizes, key)
