"""`dhgen generate ROBOT.yaml ...`: derive, optimise and emit C, CasADi and numpy code."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import functools
import gc
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from derive import parallel, stack_usage
from derive.catalogue import FUNCTION_NAMES, STAGES, Stage, skipped
from derive.dynamics_catalogue import EXPLICIT_JOINTS
from derive.emit import (
    Derived,
    OutputError,
    Printed,
    check_manifest,
    manifest_entry,
    render,
    write_outputs,
)
from derive.errors import RobotFileError
from derive.ir import OP_KINDS
from derive.optimize import OptimizedFunction, Stopwatch
from derive.pruning import PruningRequest
from derive.robot import Robot
from derive.urdf import load_robot_file

# the controller steps (<robot>_control.c) call these model functions
CONTROL_NEEDS = ("gravity", "inverse_dynamics")

DESCRIPTION = """\
Derive the kinematic and dynamic models of each robot file symbolically, optimise them and
write dependency-free C99 (DIR/c/), CasADi and numpy modules (DIR/python/) and merge their
entries into DIR/manifest.json (other robots' entries and files are kept). Nothing is
written when any robot file is invalid. The PUMA 560 takes 8 to 11 s on 2 cores (12 to 15 s
into an empty folder, where gcc measures the stack use).
"""

EPILOG = """\
examples:
  dhgen generate robots/puma560.yaml                 write generated/ (the default --out)
  dhgen generate robots/*.yaml --out build/gen -v    every robot, with progress and timings
  dhgen generate my_arm.yaml --only fk,jacobian0     just two functions (fast)
  dhgen generate my_arm.yaml --precision float       C header defaults to single precision

The old form without the word `generate` (dhgen robots/puma560.yaml --out generated) is
the same command.
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of `dhgen generate` (and of the old form without the command word)."""
    parser.add_argument(
        "robots", nargs="+", type=Path, metavar="ROBOT.yaml", help="robot description files"
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("generated"),
        metavar="DIR",
        help="output folder (default: generated)",
    )
    parser.add_argument(
        "--only",
        metavar="NAMES",
        help="comma-separated functions to generate, e.g. fk,jacobian0 (default: all); only "
        "the groups (kinematics, inverse models) that hold them are derived, and of the "
        "dynamics only these (model also derives fk, jacobian0, mass_matrix, gravity). The "
        "manifest entry lists exactly these; the controller steps (<robot>_control.c/h) are "
        "written only when gravity and inverse_dynamics are among them. Names: "
        + ", ".join(FUNCTION_NAMES),
    )
    parser.add_argument(
        "--precision",
        choices=("double", "float"),
        default="double",
        help="the real type of the C header when <ROBOT>_REAL is not defined (default: "
        "double); either can still be chosen at compile time with -D<ROBOT>_REAL=float|double",
    )
    parser.add_argument(
        "--prune",
        metavar="FRACTION",
        type=float,
        help="also generate inverse_dynamics_pruned: the explicit model with the smallest terms "
        "dropped while, per joint, their bounds over the workspace add up to at most FRACTION "
        "of the torque limit (e.g. 0.01; needs torque_limit on every link, at most 6 joints)",
    )
    parser.add_argument(
        "--prune-velocity",
        metavar="V",
        type=float,
        default=2.0,
        help="the workspace's |qd| bound for --prune, rad/s or m/s (default: 2)",
    )
    parser.add_argument(
        "--prune-acceleration",
        metavar="W",
        type=float,
        default=5.0,
        help="the workspace's |qdd| bound for --prune, rad/s^2 or m/s^2 (default: 5)",
    )
    loudness = parser.add_mutually_exclusive_group()
    loudness.add_argument(
        "-q", "--quiet", action="store_true", help="print only errors and warnings"
    )
    loudness.add_argument(
        "-v",
        "--verbose",
        action="store_true",
        help="print progress to stderr: each stage and each optimised function with its op "
        "count and time",
    )


class Progress:
    """Progress lines on stderr: every stage and function with --verbose; stage starts only,
    by default, when stderr is a terminal; nothing with --quiet."""

    def __init__(self, quiet: bool, verbose: bool) -> None:
        self.verbose = verbose
        self.live = verbose or (not quiet and sys.stderr.isatty())
        self.robot = ""

    def stage(self, text: str) -> None:
        if self.live:
            print(f"{self.robot}: {text}", file=sys.stderr, flush=True)

    def detail(self, text: str) -> None:
        if self.verbose:
            print(f"{self.robot}: {text}", file=sys.stderr, flush=True)

    def optimised(self, function: OptimizedFunction, seconds: float) -> None:
        form = function.spec.form or ("baseline" if not function.spec.summary else "")
        shown = function.spec.name + (f" [{form}]" if form else "")
        self.detail(f"  {shown:<34} {function.ops['total']:>6} ops  {seconds:6.2f} s")


def _fail(message: str) -> int:
    print(f"dhgen: error: {message}", file=sys.stderr)
    return 2


def parse_only(text: str | None) -> frozenset[str] | None:
    """The names given to --only, or None for all; ValueError with the message on a bad one."""
    if text is None:
        return None
    names = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in FUNCTION_NAMES]
    if unknown or not names:
        what = f"unknown function {unknown[0]!r}" if unknown else "no function names"
        raise ValueError(f"--only: {what}; valid names: {', '.join(FUNCTION_NAMES)}")
    return frozenset(names)


def _derive(
    robot: Robot, only: frozenset[str] | None, progress: Progress
) -> tuple[list[OptimizedFunction], float]:
    """The robot's functions and the seconds their CSE and op counting took (summed over the
    worker processes); with `only`, just the stages that hold them (and the functions the
    control-cycle model builds on). The stages, and the parts of the dynamics, are
    independent and run side by side (derive.parallel); the model is built on them."""
    names = (
        None
        if only is None
        else only | {u for s in STAGES if only & set(s.functions) for u in s.uses}
    )
    jobs: list[tuple[int, parallel.Job]] = []  # (start rank, job) in stage order
    job_parts: dict[str, tuple[str, ...]] = {}  # the functions each job can make
    for stage in (s for s in STAGES if not s.uses):
        for part in stage.parts or (stage.functions,):
            wanted = frozenset(part) if names is None else names & set(part)
            if wanted:
                label = stage.name if not stage.parts else f"{stage.name} ({part[0]}, ...)"
                build = functools.partial(stage.build, robot, (), wanted)
                rank = _LONGEST_FIRST.index(part[0]) if part[0] in _LONGEST_FIRST else 0
                jobs.append((rank, parallel.Job(label, build)))
                job_parts[label] = part
    processes = parallel.workers()
    progress.stage(
        f"deriving {', '.join(job.name for _, job in jobs)} on {processes} process"
        + ("es" if processes != 1 else "")
    )
    # the stages built on others (the control-cycle model) start as soon as those are done
    followers = [
        parallel.Follower(
            frozenset(job.name for _, job in jobs if set(job_parts[job.name]) & set(stage.uses)),
            functools.partial(_follower_job, stage, robot, names),
        )
        for stage in STAGES
        if stage.uses and (names is None or names & set(stage.functions))
    ]
    # the jobs the followers need start first, then the others longest first
    needed = set().union(*(f.needs for f in followers))
    order = sorted(range(len(jobs)), key=lambda k: (jobs[k][1].name not in needed, jobs[k][0]))
    results = parallel.run([jobs[k][1] for k in order], followers)
    done = dict(zip(order, results[: len(jobs)], strict=True))
    functions: list[OptimizedFunction] = []
    optimising = 0.0
    for index in range(len(jobs)):
        result = done[index]
        progress.detail(
            f"{result.name}: {_count(len(result.functions))} in {result.seconds:.2f} s "
            f"(CSE and op counting {result.optimising:.2f} s)"
        )
        functions += result.functions
        optimising += result.optimising
    # a split stage's functions in its catalogue order, whichever part derived them (the C
    # lists them in this order); the other stages' in the order they were made
    functions.sort(key=functools.partial(_made_order, {f: s for s in STAGES for f in s.functions}))
    for result in results[len(jobs) :]:
        progress.detail(f"{result.name}: {_count(len(result.functions))} in {result.seconds:.2f} s")
        functions += result.functions
        optimising += result.optimising
    if only is None:
        return functions, optimising
    made_names = {f.spec.name for f in functions}
    for name in sorted(only - made_names):
        notes = [note for note in skipped(robot) if name in note.split(" skipped")[0]]
        why = f" ({notes[0]})" if notes else ""
        raise ValueError(f"--only: {robot.name} has no function {name!r}{why}")
    return [f for f in functions if f.spec.name in only], optimising


# the jobs not needed by a follower, by the first function they make, longest first for the
# PUMA (3.4 s for the identification down to 0.4 s for centrifugal_c); the Panda's
# coriolis_b (5.8 s) is longer, but the others fill the second process meanwhile
_LONGEST_FIRST = (
    *("regressor", "mass_matrix_param", "ik"),
    *("coriolis_b", "coriolis_matrix", "centrifugal_c"),
)


def _follower_job(
    stage: Stage, robot: Robot, names: frozenset[str] | None, done: list[parallel.Done]
) -> parallel.Job:
    """The job of a stage built on others, given their results: only the functions it uses
    go to its worker process."""
    used = [f for d in done for f in d.functions if f.spec.name in stage.uses]
    return parallel.Job(stage.name, functools.partial(stage.build, robot, used, names))


def _made_order(stage_of: dict[str, Stage], function: OptimizedFunction) -> tuple[int, int]:
    stage = stage_of[function.spec.name]
    split = stage.functions.index(function.spec.name) if stage.parts else 0
    return STAGES.index(stage), split


def _count(functions: int) -> str:
    return f"{functions} function" + ("" if functions == 1 else "s")


def _c_files(files: dict[str, str], robot: Robot, control: bool) -> dict[str, str]:
    if control:
        return files
    dropped = {f"c/{robot.name}_control.h", f"c/{robot.name}_control.c"}
    return {path: text for path, text in files.items() if path not in dropped}


def _set_precision(files: dict[str, str], robot: Robot, precision: str) -> None:
    if precision == "double":
        return
    header = f"c/{robot.name}.h"
    line = f"#define {robot.prefix}_REAL double\n"
    assert files[header].count(line) == 1, "templates/c/robot.h.jinja: default real not found"
    files[header] = files[header].replace(line, f"#define {robot.prefix}_REAL {precision}\n")


@contextlib.contextmanager
def _rare_collections() -> Iterator[None]:
    """Python's cyclic garbage collector run every 50,000 net allocations instead of 700 (and
    its older generations less often) while deriving: sympy makes millions of short-lived
    objects and few cycles, and the default scans took a tenth of the PUMA's generation
    (8.7-9.0 -> 8.1-8.3 s here, 9 MB more at peak; the Panda 18.2 -> 15.9 s, 6 MB more)."""
    previous = gc.get_threshold()
    gc.set_threshold(50_000, 20, 100)
    try:
        yield
    finally:
        gc.set_threshold(*previous)


def run(args: argparse.Namespace) -> int:
    """Generate every robot given; exit status 2 on bad input, nothing written then."""
    try:
        only = parse_only(args.only)
    except ValueError as exc:
        return _fail(str(exc))
    progress = Progress(args.quiet, args.verbose)
    files: dict[str, str] = {}
    manifest = {}
    remove: list[str] = []
    report = []
    try:
        robots = [(path, load_robot_file(path)) for path in args.robots]
    except RobotFileError as exc:
        return _fail(str(exc))
    names = [robot.name for _, robot in robots]
    for name in {n for n in names if names.count(n) > 1}:
        return _fail(f"two robot files define name {name!r}")
    if args.prune is not None:
        try:
            robots = [(path, _with_pruning(path, robot, args)) for path, robot in robots]
        except ValueError as exc:
            return _fail(str(exc))
    try:
        previous = check_manifest(args.out)  # before the derivation, not after it
    except OutputError as exc:
        return _fail(f"{args.out}/{exc}")
    Stopwatch.listener = progress.optimised
    try:
        with _rare_collections():
            for path, robot in robots:
                progress.robot = robot.name
                start = time.perf_counter()
                try:
                    functions, optimising = _derive(robot, only, progress)
                except ValueError as exc:
                    return _fail(str(exc))
                derived = Derived(robot, display_path(path), tuple(functions))
                derived_at = time.perf_counter()
                made = {f.spec.name for f in functions}
                control = only is None or set(CONTROL_NEEDS) <= made
                if not control:
                    remove += [f"c/{robot.name}_control.h", f"c/{robot.name}_control.c"]
                printed: Printed = {}
                c_only = _c_files(render(derived, targets=("c",), printed=printed), robot, control)
                stack = stack_usage.recorded(previous.get(robot.name), c_only, robot.name)
                if stack is None:
                    progress.stage(f"measuring stack use with {stack_usage.COMPILER} ...")
                    stack = stack_usage.measure(c_only, robot.prefix)
                else:
                    progress.detail("stack use: the C is unchanged, the recorded figures kept")
                if stack is None:
                    print(
                        f"dhgen: warning: {stack_usage.COMPILER} could not compile {robot.name}'s "
                        "C: stack use not measured, not stated in comments and manifest",
                        file=sys.stderr,
                    )
                rendered = _c_files(render(derived, stack, printed=printed), robot, control)
                _set_precision(rendered, robot, args.precision)
                files.update(rendered)
                manifest[robot.name] = manifest_entry(derived, robot.source_sha256, stack)
                if only is not None:
                    manifest[robot.name]["only"] = sorted(made)
                end = time.perf_counter()
                progress.detail(f"stack use and rendering: {end - derived_at:.2f} s")
                split = (derived_at - start, optimising, end - derived_at)
                report.append((derived, end - start, split))
    finally:
        Stopwatch.listener = None
    try:
        write_outputs(args.out, files, manifest, tuple(remove))
    except OutputError as exc:
        return _fail(f"{args.out}/{exc}")
    if not args.quiet:
        for derived, seconds, split in report:
            print(format_table(derived, seconds, split))
            for note in skipped(derived.robot):
                print(f"{derived.robot.name}: {note}\n")
    return 0


def _with_pruning(path: Path, robot: Robot, args: argparse.Namespace) -> Robot:
    """The robot with the --prune request, or ValueError saying what is missing."""
    if not 0 < args.prune < 1:
        raise ValueError(f"--prune: expected a fraction between 0 and 1, got {args.prune}")
    for option, value in (
        ("velocity", args.prune_velocity),
        ("acceleration", args.prune_acceleration),
    ):
        if not value > 0:
            raise ValueError(f"--prune-{option}: expected a bound > 0, got {value}")
    if robot.n > EXPLICIT_JOINTS:
        raise ValueError(
            f"--prune: {path}: {robot.n} joints; the explicit model is built for at most "
            f"{EXPLICIT_JOINTS}"
        )
    for i, link in enumerate(robot.links):
        if link.torque_limit is None:
            raise ValueError(
                f"--prune: {path}: links[{i}].torque_limit: needed (the dropped terms are a "
                "fraction of it), got nothing"
            )
    request = PruningRequest(args.prune, args.prune_velocity, args.prune_acceleration)
    return dataclasses.replace(robot, pruning=request)


def display_path(path: Path) -> str:
    """The source path as written in generated headers and the manifest: relative to the
    working directory when inside it (so output does not depend on where the repository
    lives), else absolute (so that `python -m verify` finds the file)."""
    try:
        return path.resolve().relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return path.resolve().as_posix()


def format_table(derived: Derived, seconds: float, split: tuple[float, float, float]) -> str:
    """One row per function: op counts by kind, temporaries, and the baseline where known;
    `split`: wall seconds of the derivation, CPU seconds of its CSE, wall seconds after."""
    header = f"{'function':<22}" + "".join(f"{k:>6}" for k in (*OP_KINDS, "total")) + "  temps"
    lines = [
        f"{derived.robot.name} ({derived.source}): generated in {seconds:.2f} s (derivation "
        f"{split[0]:.2f} s on {parallel.workers()} processes, whose CSE and op counting took "
        f"{split[1]:.2f} s of CPU; stack use and rendering {split[2]:.2f} s)",
        header,
    ]
    for f in derived.functions:
        row = f"{f.spec.name:<22}" + "".join(f"{f.ops[k]:>6}" for k in (*OP_KINDS, "total"))
        row += f"  {f.n_temps:>5}"
        if f.spec.baseline_ops is not None:
            row += f"  (plain chain product + CSE: {f.spec.baseline_ops['total']})"
        lines.append(row)
    return "\n".join(lines) + "\n"
