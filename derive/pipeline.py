"""The pipeline, the library's one entry: a robot file is loaded into a frozen Robot
(derive.model), its functions are derived group by group (kinematics, inverse models,
dynamics, then the control-cycle model built on them; derive.functions), each optimised by CSE
and op counting (derive.optimise), rendered by every target (derive.targets) and written
atomically with its manifest entry (derive.output).

    robot = load_robot_file("robots/puma560.yaml")
    generate(robot).write("generated")
"""

from __future__ import annotations

import contextlib
import functools
import gc
import sys
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from derive import parallel
from derive.functions import FUNCTION_NAMES, GROUP_OF, GROUPS, STAGES, skipped
from derive.kinematics.functions import FRAME_FUNCTIONS
from derive.model import load_robot_file
from derive.model.robot import Robot
from derive.optimise.cse import OptimizedFunction
from derive.output import manifest_entry, read_manifest, write_outputs
from derive.spec import Group
from derive.targets import TARGET_NAMES, TARGETS
from derive.targets.c import stack_usage
from derive.targets.render import Derived, Printed, render

__all__ = ["Generated", "Progress", "derive_functions", "generate", "load_robot_file"]


class Progress:
    """Where the pipeline reports what it does: `stage` for each step, `detail` for timings
    (both print nothing here; the CLI prints them); `warning` always prints."""

    def stage(self, text: str) -> None:
        """A step starts."""

    def detail(self, text: str) -> None:
        """A step's figures."""

    def warning(self, text: str) -> None:
        """Something the user should know: always printed, on stderr."""
        print(f"dhgen: warning: {text}", file=sys.stderr)


@dataclass(frozen=True)
class Generated:
    """The files of one or more robots ({path under the output folder: text}) and their
    manifest entries; `write` puts them into a folder, all or nothing."""

    files: dict[str, str]
    manifest: dict[str, dict[str, Any]]
    derived: tuple[Derived, ...] = ()
    # paths of files an earlier generation may have left that this one does not make
    stale: tuple[str, ...] = ()
    seconds: dict[str, tuple[float, float, float]] = field(default_factory=dict)

    def write(self, out_dir: str | Path) -> None:
        """Write the files and merge the manifest entries into out_dir/manifest.json (other
        robots' entries and files are kept), atomically."""
        write_outputs(Path(out_dir), self.files, self.manifest, self.stale)

    def __add__(self, other: Generated) -> Generated:
        return Generated(
            {**self.files, **other.files},
            {**self.manifest, **other.manifest},
            self.derived + other.derived,
            self.stale + other.stale,
            {**self.seconds, **other.seconds},
        )


def generate(
    robot: Robot,
    functions: Iterable[str] | None = None,
    targets: Sequence[str] | None = None,
    precision: str = "double",
    source: str | None = None,
    previous: Mapping[str, Any] | None = None,
    progress: Progress | None = None,
    measure_stack: bool = False,
) -> Generated:
    """Derive, optimise and render one robot's functions (all, or `functions` and what they
    need) for every target (or `targets`); `precision` is the C header's default real type;
    `source` the robot file's path as written in the files (default: the robot's own);
    `previous` the robot's earlier manifest entry, whose stack figures are kept when the C
    is unchanged; `measure_stack` has gcc measure them otherwise (it compiles the whole C at
    -O2 twice, often longer than the derivation of a small arm). ValueError names a function
    or target that cannot be made."""
    progress = progress or Progress()
    only = None if functions is None else _known(functions)
    _check_frame_names(robot)
    for joint, master, multiplier, offset in robot.urdf.mimics if robot.urdf else ():
        where = (
            "in the tree it is modelled as a joint of its own, so give it that value in q "
            "(a mimic follows its master only on a chain, --tip, whose joints off it are "
            "frozen)"
            if robot.urdf is not None and robot.urdf.tree
            else "its master is on the chain too, so it is modelled as a joint of its own: "
            "give it that value in q (a mimic follows its master when the master is frozen)"
        )
        progress.warning(
            f"{robot.source_path}: joint {joint} mimics {master} ({joint} = {multiplier:g} * "
            f"{master} + {offset:g}); {where}"
        )
    for note in robot.urdf.notes if robot.urdf else ():
        progress.warning(f"{robot.source_path} {note}")
    empty = _without_inertia(robot)
    required = only is not None  # the functions asked for must all be made
    # a robot file's `mass: 0` is deliberate (a massless link); a URDF's missing <inertial>
    # may not be, so its links are named even when others carry bodies
    if empty and only is None and (len(empty) == robot.n or robot.urdf is not None):
        none = len(empty) == robot.n
        progress.warning(
            f"{robot.name}: no inertial data (mass, inertia or motor inertia) for "
            f"{'any link' if none else 'links'}: {', '.join(empty)}"
            + (
                "; the dynamics are left out (name them with --only to generate them anyway)"
                if none
                else "; their bodies are zero"
            )
        )
        if none:
            only = frozenset(f for f in FUNCTION_NAMES if GROUP_OF[f].stage != "dynamics")
            only -= {"model"}
    if targets is not None and not set(targets) <= set(TARGET_NAMES):
        bad = sorted(set(targets) - set(TARGET_NAMES))
        raise ValueError(f"unknown target {bad[0]!r}; valid targets: {', '.join(TARGET_NAMES)}")
    if precision not in ("double", "float"):
        raise ValueError(f"precision: expected double or float, got {precision!r}")
    start = time.perf_counter()
    with rare_collections():
        made, optimising = derive_functions(robot, only, progress, required)
        derived = Derived(robot, source or robot.source_path, tuple(made))
        derived_at = time.perf_counter()
        with _frozen():
            files, stack = _rendered(derived, targets, precision, previous, progress, measure_stack)
    entry = manifest_entry(derived, robot.source_sha256, stack)
    if only is not None:
        entry["only"] = sorted(f.spec.name for f in made)
    every = {
        r.output.format(name=robot.name)
        for t in TARGETS
        if targets is None or t.name in targets
        for r in t.files
    }
    end = time.perf_counter()
    progress.detail(f"stack use and rendering: {end - derived_at:.2f} s")
    return Generated(
        files,
        {robot.name: entry},
        (derived,),
        tuple(sorted(every - set(files))),
        {robot.name: (derived_at - start, optimising, end - derived_at)},
    )


def _rendered(
    derived: Derived,
    targets: Sequence[str] | None,
    precision: str,
    previous: Mapping[str, Any] | None,
    progress: Progress,
    measure_stack: bool,
) -> tuple[dict[str, str], stack_usage.StackUsage | None]:
    """generate's files, and the C's stack use: the previous entry's figures when the C is
    unchanged, else measured when `measure_stack` (None when not measured)."""
    robot = derived.robot
    printed: Printed = {}
    files = render(derived, targets, printed, precision)
    if targets is not None and "c" not in targets:
        return files, None
    # measured (and keyed) on the double header: -D<P>_REAL compiles both reals anyway
    c_files = (
        {path: text for path, text in files.items() if path.startswith("c/")}
        if precision == "double"
        else render(derived, targets=("c",), printed=printed)
    )
    stack = stack_usage.recorded(previous, c_files, robot.name)
    if stack is None and not measure_stack:
        progress.detail("stack use: not measured (--stack-usage measures it)")
    elif stack is None:
        progress.stage(f"measuring stack use with {stack_usage.COMPILER} ...")
        stack = stack_usage.measure(c_files, robot.prefix)
        if stack is None:
            progress.warning(
                f"{stack_usage.COMPILER} could not compile {robot.name}'s C: stack "
                "use not measured, not stated in the manifest"
            )
    else:
        progress.detail("stack use: the C is unchanged, the recorded figures kept")
    return files, stack


def _without_inertia(robot: Robot) -> list[str]:
    """The links that carry no mass, inertia or motor inertia (a URDF's links without
    <inertial>), by their URDF names when the robot came from one."""
    names = robot.urdf.bodies if robot.urdf is not None and robot.urdf.bodies else ()
    return [
        names[i] if i < len(names) and names[i] else f"links[{i}]"
        for i, link in enumerate(robot.links)
        if link.mass == 0 and link.motor_inertia == 0 and all(v == 0 for v in link.inertia)
    ]


def _known(names: Iterable[str]) -> frozenset[str]:
    wanted = frozenset(names)
    unknown = sorted(wanted - set(FUNCTION_NAMES))
    if unknown or not wanted:
        what = f"unknown function {unknown[0]!r}" if unknown else "no function names"
        raise ValueError(f"{what}; valid names: {', '.join(FUNCTION_NAMES)}")
    return wanted


def _check_frame_names(robot: Robot) -> None:
    """ValueError when a named frame's function would take a generated function's name."""
    for frame in robot.frames:
        for base in FRAME_FUNCTIONS:
            if f"{base}_{frame.name}" in FUNCTION_NAMES:
                raise ValueError(
                    f"{robot.source_path}: frames.{frame.name}: a frame name whose functions "
                    f"do not clash with the generated ones ({base}_{frame.name} is one); "
                    "rename the frame"
                )


def registered(function: OptimizedFunction) -> str:
    """The registry's name of a function: its own, or for a named frame's function the one
    it is a version of (fk for fk_tool0)."""
    return str(dict(function.spec.record).get("frame_of", function.spec.name))


def derive_functions(
    robot: Robot,
    only: frozenset[str] | None = None,
    progress: Progress | None = None,
    required: bool = True,
) -> tuple[list[OptimizedFunction], float]:
    """The robot's functions (those in `only` when given) in the order the generated files
    list them, and the CPU seconds their CSE and op counting took. The groups are
    independent and run side by side (derive.parallel); a group built on others (the
    control-cycle model) starts as soon as those are done. ValueError when a function of
    `only` is not made for this robot, with the reason (unless not `required`)."""
    progress = progress or Progress()
    names = (
        None if only is None else only | {u for g in GROUPS if only & set(g.names) for u in g.uses}
    )
    jobs: list[tuple[Group, parallel.Job]] = []
    for group in (g for g in GROUPS if not g.uses):
        wanted = frozenset(group.names) if names is None else names & set(group.names)
        if wanted:
            jobs.append(
                (group, parallel.Job(group.name, functools.partial(group.build, robot, (), wanted)))
            )
    processes = parallel.workers()
    progress.stage(
        f"deriving {', '.join(job.name for _, job in jobs)} on {processes} process"
        + ("es" if processes != 1 else "")
    )
    followers = [
        parallel.Follower(
            frozenset(job.name for g, job in jobs if set(g.names) & set(group.uses)),
            functools.partial(_follower_job, group, robot, names),
        )
        for group in GROUPS
        if group.uses and (names is None or names & set(group.names))
    ]
    # the jobs the followers need start first, then the others in their groups' start order
    needed = set().union(*(f.needs for f in followers))
    order = sorted(
        range(len(jobs)), key=lambda k: (jobs[k][1].name not in needed, jobs[k][0].start)
    )
    results = parallel.run([jobs[k][1] for k in order], followers)
    done = dict(zip(order, results[: len(jobs)], strict=True))
    made: list[OptimizedFunction] = []
    optimising = 0.0
    for result in [done[k] for k in range(len(jobs))] + results[len(jobs) :]:
        progress.detail(
            f"{result.name}: {_count(len(result.functions))} in {result.seconds:.2f} s "
            f"(CSE and op counting {result.optimising:.2f} s)"
        )
        made += result.functions
        optimising += result.optimising
    made.sort(key=_listed_order)
    if only is None:
        return made, optimising
    made_names = {f.spec.name for f in made}
    for name in sorted(only - made_names) if required else ():
        notes = [note for note in skipped(robot) if name in note.split(" skipped")[0]]
        why = f" ({notes[0]})" if notes else ""
        raise ValueError(f"{robot.name} has no function {name!r}{why}")
    return [f for f in made if registered(f) in only], optimising


def _follower_job(
    group: Group, robot: Robot, names: frozenset[str] | None, done: list[parallel.Done]
) -> parallel.Job:
    """The job of a group built on others, given their results: only the functions it uses
    go to its worker process."""
    used = [f for d in done for f in d.functions if f.spec.name in group.uses]
    return parallel.Job(group.name, functools.partial(group.build, robot, used, names))


def _listed_order(function: OptimizedFunction) -> tuple[int, int]:
    """Stage order; within a stage split into several groups, registry order (whichever
    group made the function); else the order the group made them (a stable sort)."""
    name = registered(function)
    group = GROUP_OF[name]
    split = sum(g.stage == group.stage for g in GROUPS) > 1
    return STAGES.index(group.stage), FUNCTION_NAMES.index(name) if split else 0


def _count(functions: int) -> str:
    return f"{functions} function" + ("" if functions == 1 else "s")


@contextlib.contextmanager
def rare_collections() -> Iterator[None]:
    """Python's cyclic garbage collector run every 50,000 net allocations instead of 700 (and
    its older generations less often) while deriving and writing: sympy makes millions of
    short-lived objects and few cycles, so the default scans cost time and find little."""
    previous = gc.get_threshold()
    gc.set_threshold(50_000, 20, 100)
    try:
        yield
    finally:
        gc.set_threshold(*previous)


@contextlib.contextmanager
def _frozen() -> Iterator[None]:
    """Every object alive now kept out of the collector's scans within the block: the
    derivation's results (millions of IR nodes) live until the files are written. Not when
    the caller has frozen objects of its own (unfreezing would release theirs too)."""
    if gc.get_freeze_count():
        yield
        return
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


def previous_entries(out_dir: str | Path) -> dict[str, Any]:
    """The manifest already in out_dir ({} when there is none); OutputError when it could not
    be merged into (read before deriving, so a bad one fails at once)."""
    return read_manifest(Path(out_dir) / "manifest.json")
