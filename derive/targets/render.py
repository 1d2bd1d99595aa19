"""Rendering: every target's files from its templates (derive/targets/<lang>/templates) by
one render function with the same context, each function printed by the target's printer."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import jinja2
import numpy as np

from derive import __version__
from derive.model.robot import Robot
from derive.optimise.cse import Assignment, OptimizedFunction
from derive.optimise.ir import Call, Node
from derive.spec import size
from derive.status import STATUS_CODES, TOLERANCES
from derive.targets import TARGETS
from derive.targets.c import IK_SOLVE_NEEDS
from derive.targets.config import TargetConfig
from derive.targets.printer import Printer


@dataclass(frozen=True)
class Derived:
    """A robot and its optimised functions: everything the templates need."""

    robot: Robot
    source: str
    functions: tuple[OptimizedFunction, ...]


def _environment(target: TargetConfig) -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(target.templates),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )


# each function's printed code per target, {(target, function): context}: kept by the caller
# across the renderings of one robot (the C for the stack measurement, then every file)
Printed = dict[tuple[str, str], dict[str, Any]]


def render(
    derived: Derived,
    targets: Sequence[str] | None = None,
    printed: Printed | None = None,
    precision: str = "double",
) -> dict[str, str]:
    """All files of one robot for every target (or the named `targets` only), as {relative
    path: text}; a file whose template needs functions the robot lacks is left out. The text
    depends on the robot and the generator alone (measured figures such as the stack use go
    to the manifest); `printed` keeps the printed code for the next rendering; `precision` is
    the C header's default real type."""
    made = {f.spec.name for f in derived.functions}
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
        context = {**_context(derived, contexts), "precision": precision}
        env = _environment(target)
        for rendered in target.files:
            if set(rendered.needs) <= made:
                path = rendered.output.format(name=derived.robot.name)
                files[path] = env.get_template(rendered.template).render(**context)
    return files


def _context(derived: Derived, functions: dict[str, dict[str, Any]]) -> dict[str, Any]:
    robot = derived.robot
    # every status-returning function and controller step checks its arguments and results
    used_status = {"OK", "E_INVALID_ARGUMENT", "E_OVERFLOW"}
    used_status |= {g.status for f in derived.functions for g in f.spec.guards}
    used_status |= {code for f in derived.functions for code in f.spec.codes}
    ik_solve = set(IK_SOLVE_NEEDS) <= {f.spec.name for f in derived.functions}
    if ik_solve:
        used_status |= {"E_SINGULAR", "E_JOINT_LIMIT", "E_NOT_CONVERGED"}  # ik_solve's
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
        "functions": [functions[f.spec.name] for f in derived.functions],
        "ik_solve": ik_solve,  # the C and numpy targets write it from templates
        "reach": _literal(arm_length(robot)),
        "lower": [_literal(link.limits[0]) for link in robot.links],
        "upper": [_literal(link.limits[1]) for link in robot.links],
        "torque_limit": _torque_limits(robot),
    }


def arm_length(robot: Robot) -> float:
    """A length of the arm's size (m), ik_solve's weight of rotation errors against position
    ones: its link lengths and offsets, prismatic strokes and the tool offset, summed (1 m
    for an arm with none)."""
    total = sum(abs(float(link.a)) + abs(float(link.d)) for link in robot.links)
    total += sum(
        max(abs(float(v)) for v in link.limits) for link in robot.links if link.joint == "prismatic"
    )
    total += sum(abs(float(v)) for v in robot.tool.xyz) + sum(abs(float(v)) for v in robot.base.xyz)
    return total if total > 0 else 1.0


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
