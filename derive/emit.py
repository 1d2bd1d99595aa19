"""Emission: every target's files rendered from templates/ by one render function, then
written atomically together with generated/manifest.json."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jinja2
import numpy as np

from derive import __version__
from derive.ir import OP_KINDS, Call, Node
from derive.optimize import Assignment, OptimizedFunction
from derive.printers import CasadiPrinter, CPrinter, NumpyPrinter, Printer
from derive.robot import Robot
from derive.spec import size
from derive.stack_usage import StackUsage
from derive.status import STATUS_CODES, TOLERANCES

TEMPLATES = Path(__file__).resolve().parent.parent / "templates"


@dataclass(frozen=True)
class Target:
    """A target language: its printer and the (template, output path) pairs it renders."""

    name: str
    printer: Callable[[Robot], Printer]
    files: tuple[tuple[str, str], ...]


# the controller steps of c/control.c.jinja (their names, without the robot prefix)
CONTROL_STEPS = ("pid_reset", "pid_step", "pid_gravity_step", "computed_torque_step")

TARGETS: tuple[Target, ...] = (
    Target(
        "c",
        lambda robot: CPrinter(robot.prefix),
        (
            ("c/robot.h.jinja", "c/{name}.h"),
            ("c/robot.c.jinja", "c/{name}.c"),
            ("c/control.h.jinja", "c/{name}_control.h"),
            ("c/control.c.jinja", "c/{name}_control.c"),
            ("c/CMakeLists.txt.jinja", "c/CMakeLists.txt"),
        ),
    ),
    Target(
        "casadi",
        lambda robot: CasadiPrinter(),
        (("python/robot_casadi.py.jinja", "python/{name}_casadi.py"),),
    ),
    Target(
        "numpy",
        lambda robot: NumpyPrinter(),
        (("python/robot_numpy.py.jinja", "python/{name}_numpy.py"),),
    ),
)


@dataclass(frozen=True)
class Derived:
    """A robot and its optimised functions: everything the templates need."""

    robot: Robot
    source: str
    functions: tuple[OptimizedFunction, ...]


def _environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )


# each function's printed code per target, {(target, function): context}: kept by the caller
# across the renderings of one robot (before and after the stack measurement)
Printed = dict[tuple[str, str], dict[str, Any]]


def render(
    derived: Derived,
    stack: StackUsage | None = None,
    targets: tuple[str, ...] | None = None,
    printed: Printed | None = None,
) -> dict[str, str]:
    """All files of one robot for every target (or the named `targets` only), as {relative
    path: text}; `stack`, measured on a first rendering of the C, puts each function's stack
    use in its comments; `printed` keeps the printed code for the next rendering."""
    env = _environment()
    files: dict[str, str] = {}
    for target in TARGETS:
        if targets is not None and target.name not in targets:
            continue
        printer = target.printer(derived.robot)
        known = {} if printed is None else printed
        contexts = {}
        for f in derived.functions:
            key = (target.name, f.spec.name)
            if key not in known:
                known[key] = _function_context(f, printer)
            contexts[f.spec.name] = known[key]
        context = _context(derived, contexts, stack)
        for template, output in target.files:
            files[output.format(name=derived.robot.name)] = env.get_template(template).render(
                **context
            )
    return files


def _context(
    derived: Derived, functions: dict[str, dict[str, Any]], stack: StackUsage | None
) -> dict[str, Any]:
    robot = derived.robot

    def stack_note(function: str) -> str:
        return "" if stack is None else stack.describe(f"{robot.name}_{function}")

    # every status-returning function and controller step checks its arguments and results
    used_status = {"OK", "E_INVALID_ARGUMENT", "E_OVERFLOW"}
    used_status |= {g.status for f in derived.functions for g in f.spec.guards}
    used_status |= {code for f in derived.functions for code in f.spec.codes}
    used_tols = {g.tolerance for f in derived.functions for g in f.spec.guards}
    used_tols |= {name for f in derived.functions for name in f.macros}
    return {
        "version": __version__,
        "source": derived.source,
        "sha256": robot.source_sha256,
        "robot": robot,
        "name": robot.name,
        "P": robot.prefix,
        "nq": robot.n,
        "status_codes": [(k, v, doc) for k, (v, doc) in STATUS_CODES.items() if k in used_status],
        "tolerances": [(k, *TOLERANCES[k]) for k in sorted(used_tols)],
        "functions": [
            {**functions[f.spec.name], "stack": stack_note(f.spec.name)} for f in derived.functions
        ],
        "control_stack": {step: stack_note(step) for step in CONTROL_STEPS},
        "lower": [_literal(link.limits[0]) for link in robot.links],
        "upper": [_literal(link.limits[1]) for link in robot.links],
        "torque_limit": _torque_limits(robot),
    }


def _literal(value: object) -> str:
    """A number as a round-tripping decimal literal."""
    return repr(float(value))  # type: ignore[arg-type]


def _torque_limits(robot: Robot) -> list[str] | None:
    """The actuator limits when the robot file gives one for every joint, else None."""
    limits = [link.torque_limit for link in robot.links]
    return None if any(v is None for v in limits) else [_literal(v) for v in limits]


def _function_context(function: OptimizedFunction, printer: Printer) -> dict[str, Any]:
    spec = function.spec
    guard_names = [a.name for a in function.guard_temps]
    guard_texts = [printer.print(a.node) for a in function.guard_temps]
    names = [a.name for a in function.temps]
    texts = [printer.print(a.node) for a in function.temps]
    outputs = []
    for out, nodes in function.outputs:
        entries = [
            (index, tuple(int(i) for i in np.unravel_index(index, out.shape)), printer.print(node))
            for index, node in enumerate(nodes)
        ]
        outputs.append(
            {
                "name": out.name,
                "shape": out.shape,
                "size": size(out.shape),
                "doc": out.doc,
                "entries": entries,
                "int": out.dtype == "int",
            }
        )
    return {
        "name": spec.name,
        "summary": spec.summary,
        "details": spec.details,
        "inputs": [
            {
                "name": a.name,
                "shape": a.shape,
                "size": size(a.shape),
                "doc": a.doc,
                "used": a.name in function.used_inputs,
            }
            for a in spec.inputs
        ],
        "outputs": outputs,
        "guard_temps": list(zip(guard_names, guard_texts, strict=True)),
        "c_guard_temps": _statements(function.guard_temps, guard_texts, printer),
        "c_temps": _statements(function.temps, texts, printer),
        "guards": [
            {
                "expr": printer.print(node),
                "status": g.status,
                "tolerance": g.tolerance,
                "meaning": g.meaning,
            }
            for node, g in function.guards
        ],
        "temps": list(zip(names, texts, strict=True)),
        "ops": function.ops,
        "n_temps": function.n_temps,
        "returns_status": spec.returns_status,
        "returns_int": spec.returns_int,
        "returns": _returned(function, printer),
        # the functions that report a status reject non-finite arguments; those whose status
        # marks their outputs valid also reject non-finite results (ik's count does not)
        "checks_arguments": spec.returns_int and bool(spec.inputs),
        "checks_result": spec.returns_status
        or (spec.returns is not None and spec.returns.name == "status"),
    }


def _statements(
    temps: Sequence[Assignment], texts: Sequence[str], printer: Printer
) -> list[tuple[str, tuple[str, ...], str]]:
    """The C statements of temporaries (`texts`: their printed values): ("value", (name,),
    text), or ("sincos", (s, c), angle) where one temporary is the sine and another the
    cosine of the same angle, at the first of the two (the angle is defined before either),
    for the SINCOS hook."""
    where: dict[tuple[str, Node], int] = {}
    for index, a in enumerate(temps):
        if isinstance(a.node, Call) and a.node.fn in ("sin", "cos"):
            where.setdefault((a.node.fn, a.node.args[0]), index)
    pairs: dict[int, tuple[str, str, Node]] = {}  # at the first of the two: s, c, angle
    later: set[int] = set()
    for (fn, angle), sine in where.items():
        cosine = where.get(("cos", angle)) if fn == "sin" else None
        if cosine is not None:
            pairs[min(sine, cosine)] = (temps[sine].name, temps[cosine].name, angle)
            later.add(max(sine, cosine))
    statements: list[tuple[str, tuple[str, ...], str]] = []
    for index, a in enumerate(temps):
        if index in pairs:
            s, c, angle = pairs[index]
            statements.append(("sincos", (s, c), printer.print(angle)))
        elif index not in later:
            statements.append(("value", (a.name,), texts[index]))
    return statements


def _returned(function: OptimizedFunction, printer: Printer) -> dict[str, str] | None:
    returns = function.spec.returns
    if returns is None or function.returned is None:
        return None
    return {"name": returns.name, "doc": returns.doc, "text": printer.print(function.returned)}


GENERATOR_SOURCES = (Path(__file__).resolve().parent, TEMPLATES)


def generator_sha256() -> str:
    """sha256 over the generator's own sources (derive/*.py and templates/), so that the
    drift check can tell a changed generator from a changed robot file."""
    digest = hashlib.sha256()
    for root in GENERATOR_SOURCES:
        for path in sorted(
            p for p in root.rglob("*") if p.is_file() and p.suffix in (".py", ".jinja")
        ):
            digest.update(path.relative_to(root.parent).as_posix().encode())
            digest.update(b"\0")
            digest.update(path.read_bytes())
    return digest.hexdigest()


def manifest_entry(
    derived: Derived, source_bytes_sha256: str, stack: StackUsage | None = None
) -> dict[str, Any]:
    """The manifest record of one robot: source, version and per-function signature, ops and
    stack bytes (when measured)."""
    name = derived.robot.name
    sizes = {} if stack is None else stack.bytes
    functions = {}
    for f in derived.functions:
        spec = f.spec
        entry: dict[str, Any] = {
            "ops": {k: f.ops[k] for k in (*OP_KINDS, "total")},
            "temporaries": f.n_temps,
            "inputs": [{"name": a.name, "shape": list(a.shape)} for a in spec.inputs],
            "outputs": [
                {"name": o.name, "shape": list(o.shape), "dtype": o.dtype} for o in spec.outputs
            ],
            "returns_status": spec.returns_status,
            "returns": None if spec.returns is None else spec.returns.name,
            "form": spec.form,
        }
        if spec.baseline_ops is not None:
            entry["baseline_plain_chain_ops"] = spec.baseline_ops
        entry.update(dict(spec.record))
        if f"{name}_{spec.name}" in sizes:
            entry["stack_bytes"] = sizes[f"{name}_{spec.name}"]
        functions[spec.name] = entry
    robot = derived.robot
    return {
        "source": derived.source,
        "sha256": source_bytes_sha256,
        "generator_sha256": generator_sha256(),
        "dhgen_version": __version__,
        "nq": robot.n,
        "convention": robot.convention,
        "status_codes": {k: v for k, (v, _) in STATUS_CODES.items()},
        "functions": functions,
        "controller_steps": {
            step: {"stack_bytes": sizes[f"{name}_{step}"]}
            for step in CONTROL_STEPS
            if f"{name}_{step}" in sizes
        },
        "stack_measured_with": None if stack is None else stack.measured_with,
        "stack_source_sha256": None if stack is None else stack.source_sha256,
    }


def write_outputs(
    out_dir: Path,
    files: dict[str, str],
    manifest_update: dict[str, Any],
    remove: tuple[str, ...] = (),
) -> None:
    """Write `files` and merge `manifest_update` into out_dir/manifest.json, all or nothing:
    the new tree is assembled in a staging folder next to out_dir, then swapped in. The
    relative paths in `remove` (stale files of a robot generated again) are deleted."""
    out_dir = out_dir.resolve()
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.staging-", dir=out_dir.parent))
    try:
        tree = staging / "tree"
        if out_dir.exists():
            shutil.copytree(out_dir, tree, symlinks=True)
        else:
            tree.mkdir()
        manifest = _read_manifest(tree / "manifest.json")
        for relative in remove:
            (tree / relative).unlink(missing_ok=True)
        manifest.update(manifest_update)
        files = {**files, "manifest.json": json.dumps(manifest, indent=2, sort_keys=True) + "\n"}
        for relative, text in files.items():
            path = tree / relative
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8")
        old = staging / "old"
        if out_dir.exists():
            os.replace(out_dir, old)
        os.replace(tree, out_dir)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


class OutputError(Exception):
    """The output folder holds something dhgen will not overwrite blindly."""


def check_manifest(out_dir: Path) -> dict[str, Any]:
    """out_dir's manifest (empty when there is none); OutputError now if it could not be
    merged into later."""
    return _read_manifest(out_dir / "manifest.json")


def _read_manifest(path: Path) -> dict[str, Any]:
    """The existing manifest; a corrupt one is an error (overwriting it would silently drop
    the entries of the other robots already generated there)."""
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise OutputError(f"{path.name}: expected valid JSON ({exc}); fix or delete it") from None
    if not isinstance(data, dict):
        raise OutputError(f"{path.name}: expected a JSON object; fix or delete it")
    return data
