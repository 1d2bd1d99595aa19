"""`dhgen generate ROBOT.yaml ...`: derive, optimise and emit C, CasADi and numpy code
through derive.pipeline.generate."""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from pathlib import Path

from derive import parallel, pipeline
from derive.dynamics.discrete_step import INTEGRATORS
from derive.dynamics.functions import EXPLICIT_JOINTS
from derive.errors import RobotFileError
from derive.functions import FUNCTION_NAMES, skipped
from derive.model import is_urdf, load_robot_file
from derive.model.robot import PruningRequest, Robot
from derive.model.snapping import SnapReport
from derive.optimise.cse import OptimizedFunction, Stopwatch
from derive.optimise.ir import OP_KINDS
from derive.output import OutputError
from derive.targets.render import Derived

DESCRIPTION = """\
Derive the kinematic and dynamic models of each robot file symbolically, optimise them and
write dependency-free C99 (DIR/c/), CasADi and numpy modules (DIR/python/) and merge their
entries into DIR/manifest.json (other robots' entries and files are kept). Nothing is
written when any robot file is invalid. With --stack-usage gcc also measures each C
function's stack use; a regeneration that leaves the C unchanged keeps those figures.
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
        "--integrator",
        choices=INTEGRATORS,
        default="euler",
        help="the method of step and step_derivatives: euler (semi-implicit Euler, one "
        "forward dynamics per step; the default) or rk4 (classical Runge-Kutta, four)",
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
    parser.add_argument(
        "--stack-usage",
        action="store_true",
        help="compile the C with gcc -O2 (-fstack-usage) in double and float and state each "
        "function's stack bytes in the manifest (make generate does); without it, figures "
        "recorded for the same C are kept and no others are measured",
    )
    add_urdf_arguments(parser)
    add_frames_argument(parser)
    add_snap_argument(parser)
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


def add_urdf_arguments(parser: argparse.ArgumentParser) -> None:
    """--tip and --freeze: which chain of a URDF tree to model (generate and import)."""
    parser.add_argument(
        "--tip",
        metavar="LINK",
        help="for a URDF: the link its chain ends at (fk's frame). Default: the end of the "
        "chain with the most moving joints; a tree with several (a gripper's fingers) needs it",
    )
    parser.add_argument(
        "--freeze",
        metavar="JOINT=VALUE,...",
        help="for a URDF: the values (rad or m) of moving joints off the chain, whose bodies "
        "are lumped into the link they hang from (default 0, or the limit nearest 0; a mimic "
        "joint follows its master)",
    )


def add_snap_argument(parser: argparse.ArgumentParser) -> None:
    """--no-snap: the file's numbers as written."""
    parser.add_argument(
        "--no-snap",
        action="store_true",
        help="keep the file's numbers as written; by default a number within a tolerance of "
        "an exact value (an angle of a multiple of 15 deg, a length of 0, a product of "
        "inertia of 0) is taken as it, and each is reported",
    )


def add_frames_argument(parser: argparse.ArgumentParser) -> None:
    """--frames: the named frames that get fk_<frame>, jacobian0_<frame>, jacobianN_<frame>."""
    parser.add_argument(
        "--frames",
        metavar="NAME,...",
        help="the named frames that get fk_<name>, jacobian0_<name> and jacobianN_<name>: "
        "a URDF's links (default: the fixed leaves of its chain's links, such as tool0 or a "
        "TCP), or frames of the robot file's `frames` (default: all); '' for none",
    )


def frame_option(args: argparse.Namespace) -> list[str] | None:
    """The --frames names, or None when not given."""
    if args.frames is None:
        return None
    return [name.strip() for name in args.frames.split(",") if name.strip()]


def urdf_options(args: argparse.Namespace) -> tuple[str | None, dict[str, float]]:
    """--tip and the --freeze values; ValueError naming the option on a bad one."""
    freeze: dict[str, float] = {}
    for item in (args.freeze or "").split(","):
        if not item.strip():
            continue
        name, sep, text = item.partition("=")
        try:
            value = float(text)
        except ValueError:
            value = float("nan")
        if not sep or not name.strip() or not math.isfinite(value):
            raise ValueError(f"--freeze: expected JOINT=VALUE with a finite number, got {item!r}")
        freeze[name.strip()] = value
    return args.tip, freeze


class Progress(pipeline.Progress):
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


def run(args: argparse.Namespace) -> int:
    """Generate every robot given; exit status 2 on bad input, nothing written then."""
    try:
        only = parse_only(args.only)
    except ValueError as exc:
        return _fail(str(exc))
    progress = Progress(args.quiet, args.verbose)
    try:
        tip, freeze = urdf_options(args)
    except ValueError as exc:
        return _fail(str(exc))
    if (tip is not None or freeze) and not any(is_urdf(path) for path in args.robots):
        return _fail("--tip, --freeze: they choose a URDF's chain, and no URDF is given")
    try:
        frames = frame_option(args)
        robots = [
            (path, load_robot_file(path, tip, freeze, frames, snap=not args.no_snap))
            for path in args.robots
        ]
    except RobotFileError as exc:
        return _fail(str(exc))
    robots = [(path, dataclasses.replace(r, integrator=args.integrator)) for path, r in robots]
    names = [robot.name for _, robot in robots]
    for name in {n for n in names if names.count(n) > 1}:
        return _fail(f"two robot files define name {name!r}")
    if args.prune is not None:
        try:
            robots = [(path, _with_pruning(path, robot, args)) for path, robot in robots]
        except ValueError as exc:
            return _fail(str(exc))
    try:
        previous = pipeline.previous_entries(args.out)  # before the derivation, not after it
    except OutputError as exc:
        return _fail(f"{args.out}/{exc}")
    result = pipeline.Generated({}, {})
    Stopwatch.listener = progress.optimised
    with pipeline.rare_collections():
        try:
            for path, robot in robots:
                progress.robot = robot.name
                try:
                    result += pipeline.generate(
                        robot,
                        only,
                        precision=args.precision,
                        source=display_path(path),
                        previous=previous.get(robot.name),
                        progress=progress,
                        measure_stack=args.stack_usage,
                    )
                except ValueError as exc:
                    return _fail(f"--only: {exc}" if only is not None else str(exc))
        finally:
            Stopwatch.listener = None
        try:
            result.write(args.out)
        except OutputError as exc:
            return _fail(f"{args.out}/{exc}")
    if not args.quiet:
        for derived in result.derived:
            print(format_table(derived, result.seconds[derived.robot.name]))
            for note in skipped(derived.robot):
                print(f"{derived.robot.name}: {note}\n")
            selection = derived.robot.urdf
            if selection is not None and selection.frozen:
                values = ", ".join(f"{name} = {value:g}" for name, value in selection.frozen)
                print(
                    f"{derived.robot.name}: the URDF's chain to {selection.tip}; the joints off "
                    f"it frozen (their bodies lumped): {values}\n"
                )
            if derived.robot.snapped is not None:
                print(snap_summary(derived.robot.name, derived.robot.snapped))
    return 0


def snap_summary(name: str, report: SnapReport) -> str:
    """Each number taken as an exact value, and what they change together."""
    lines = [
        f"{name}: {len(report.snaps)} number{'s' if len(report.snaps) != 1 else ''} of the file "
        "taken as exact values (--no-snap keeps them as written); together they change fk by "
        f"at most {report.fk_position:.1e} m and {report.fk_rotation:.1e} rad, A by "
        f"{report.mass_matrix:.1e} and G by {report.gravity:.1e} (relative) over the joint "
        "limits:"
    ]
    lines += [f"  {s.field}: {s.written} -> {s.exact}" for s in report.snaps]
    return "\n".join(lines) + "\n"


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


def format_table(derived: Derived, split: tuple[float, float, float]) -> str:
    """One row per function: op counts by kind, temporaries, and the baseline where known;
    `split`: wall seconds of the derivation, CPU seconds of its CSE, wall seconds after."""
    seconds = sum(split[::2])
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
