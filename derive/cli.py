"""Command line: `python -m derive robots/puma560.yaml [...] --out generated` (also `dhgen`)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from derive import stack_usage
from derive.catalogue import all_functions, skipped
from derive.emit import Derived, OutputError, manifest_entry, render, write_outputs
from derive.errors import RobotFileError
from derive.ir import OP_KINDS
from derive.optimize import Stopwatch
from derive.robot import load_robot


def display_path(path: Path) -> str:
    """The source path as written in generated headers: relative to the working directory
    when inside it (so output does not depend on where the repository lives)."""
    try:
        return path.resolve().relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return path.name


def main(argv: list[str] | None = None) -> int:
    """`dhgen ROBOT.yaml ... --out DIR` generates; `dhgen view ROBOT` serves the HMI page."""
    args_in = sys.argv[1:] if argv is None else argv
    if args_in[:1] == ["view"]:
        # the HMI imports generated/python as the package `generated`, from the checkout
        # (the `dhgen` script does not put the working directory on sys.path as -m does)
        sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
        from hmi.cli import main as view

        return view(args_in[1:])
    return generate(args_in)


def generate(argv: list[str]) -> int:
    """Derive, optimise and emit every robot file given; exit status 2 on bad input."""
    parser = argparse.ArgumentParser(
        prog="dhgen",
        description="Generate C, CasADi and numpy models of serial DH robots "
        "(`dhgen view ROBOT` serves the HMI page instead).",
    )
    parser.add_argument("robots", nargs="+", type=Path, help="robot description files (YAML)")
    parser.add_argument("--out", type=Path, default=Path("generated"), help="output folder")
    parser.add_argument("--quiet", action="store_true", help="do not print the op-count table")
    args = parser.parse_args(argv)
    files: dict[str, str] = {}
    manifest = {}
    report = []
    try:
        robots = [(path, load_robot(path)) for path in args.robots]
    except RobotFileError as exc:
        print(f"dhgen: error: {exc}", file=sys.stderr)
        return 2
    names = [robot.name for _, robot in robots]
    for name in {n for n in names if names.count(n) > 1}:
        print(f"dhgen: error: two robot files define name {name!r}", file=sys.stderr)
        return 2
    for path, robot in robots:
        start = time.perf_counter()
        Stopwatch.reset()
        derived = Derived(robot, display_path(path), tuple(all_functions(robot)))
        derived_at = time.perf_counter()
        optimising = Stopwatch.reset()
        stack = stack_usage.measure(render(derived), robot.prefix)
        if stack is None:
            print(
                f"dhgen: warning: {stack_usage.COMPILER} could not compile {robot.name}'s C: "
                "stack use not measured, not stated in comments and manifest",
                file=sys.stderr,
            )
        files.update(render(derived, stack))
        manifest[robot.name] = manifest_entry(derived, robot.source_sha256, stack)
        end = time.perf_counter()
        split = (derived_at - start - optimising, optimising, end - derived_at)
        report.append((derived, end - start, split))
    try:
        write_outputs(args.out, files, manifest)
    except OutputError as exc:
        print(f"dhgen: error: {args.out}/{exc}", file=sys.stderr)
        return 2
    if not args.quiet:
        for derived, seconds, split in report:
            print(format_table(derived, seconds, split))
            for note in skipped(derived.robot):
                print(f"{derived.robot.name}: {note}\n")
    return 0


def format_table(derived: Derived, seconds: float, split: tuple[float, float, float]) -> str:
    """One row per function: op counts by kind, temporaries, and the baseline where known."""
    header = f"{'function':<22}" + "".join(f"{k:>6}" for k in (*OP_KINDS, "total")) + "  temps"
    lines = [
        f"{derived.robot.name} ({derived.source}): generated in {seconds:.2f} s (symbolic "
        f"derivation {split[0]:.2f} s, CSE and op counting {split[1]:.2f} s, rendering "
        f"{split[2]:.2f} s)",
        header,
    ]
    for f in derived.functions:
        row = f"{f.spec.name:<22}" + "".join(f"{f.ops[k]:>6}" for k in (*OP_KINDS, "total"))
        row += f"  {f.n_temps:>5}"
        if f.spec.baseline_ops is not None:
            row += f"  (plain chain product + CSE: {f.spec.baseline_ops['total']})"
        lines.append(row)
    return "\n".join(lines) + "\n"
