"""`dhgen info ROBOT`: a robot's DH table, inertial data and generated functions as text."""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import sympy as sp

from derive.cli.generate import add_urdf_arguments, urdf_options
from derive.errors import RobotFileError
from derive.functions import skipped
from derive.model import load_robot_file
from derive.model.robot import Link, Robot
from derive.model.urdf import tree_outline
from derive.optimise.ir import OP_KINDS

DESCRIPTION = """\
Describe a robot: its Denavit-Hartenberg table (joint type, a, alpha, d, theta and the joint
limits, angles in degrees and lengths in metres), the masses and torque limits, and, when it
has been generated, every generated function with its operation counts (mul, add, div, trig,
sqrt), the exact form that was kept and the C stack frame in bytes (double/float), read from
DIR/manifest.json. Nothing is derived, so it is instant.
"""

EPILOG = """\
examples:
  dhgen info puma560                 a robot generated in generated/ (by name)
  dhgen info robots/stanford.yaml    a robot file (plus its functions, if generated)
  dhgen info my_arm --generated build/gen
"""


def add_generated_argument(parser: argparse.ArgumentParser) -> None:
    """--generated DIR, the output folder that info and verify read."""
    parser.add_argument(
        "--generated",
        type=Path,
        default=Path("generated"),
        metavar="DIR",
        help="the folder `dhgen generate` wrote (default: generated)",
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "robot", metavar="ROBOT", help="a robot name in DIR/manifest.json or a robot file path"
    )
    add_generated_argument(parser)
    add_urdf_arguments(parser)


class InfoError(Exception):
    """The robot cannot be found or read; one line for the user."""


def table(headers: Sequence[str], rows: Sequence[Sequence[str]], align: str) -> str:
    """Aligned plain-text columns under a rule; `align` has one letter per column, l or r."""
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(headers)]

    def line(cells: Sequence[str]) -> str:
        parts = [
            c.ljust(w) if a == "l" else c.rjust(w)
            for c, w, a in zip(cells, widths, align, strict=True)
        ]
        return "  ".join(parts).rstrip()

    rule = "  ".join("-" * w for w in widths)
    return "\n".join([line(headers), rule, *(line(r) for r in rows)])


def _number(value: sp.Expr) -> str:
    text = f"{float(value):.6g}"
    return "0" if text == "-0" else text


def _degrees(value: sp.Expr) -> str:
    return _number(value * 180 / sp.pi)


def _variable(name: str, offset: str) -> str:
    """The joint variable plus its constant offset, e.g. q2 - 90."""
    if offset == "0":
        return name
    return f"{name} - {offset[1:]}" if offset.startswith("-") else f"{name} + {offset}"


def _link_row(i: int, link: Link) -> list[str]:
    revolute = link.joint == "revolute"
    q = f"q{i + 1}"
    theta, d = _degrees(link.theta), _number(link.d)
    limit = _degrees if revolute else _number
    return [
        str(i + 1),
        link.joint,
        _number(link.a),
        _degrees(link.alpha),
        d if revolute else _variable(q, d),
        _variable(q, theta) if revolute else theta,
        "continuous" if link.continuous else f"{limit(link.limits[0])} .. {limit(link.limits[1])}",
        "" if link.continuous else "deg" if revolute else "m",
        _number(link.mass),
        "-" if link.torque_limit is None else _number(link.torque_limit),
    ]


def describe_robot(robot: Robot) -> str:
    """Convention, gravity, base and tool, and the DH table with masses and torque limits."""
    n = robot.n
    lines = [
        f"{robot.name}: {robot.description or '(no description)'}",
        f"  {n} joint{'s' if n != 1 else ''}, {robot.convention} DH "
        + (
            "(each link: Rz(theta) Tz(d) Tx(a) Rx(alpha))"
            if robot.convention == "standard"
            else "(a tree: each link Rz(gamma) Tz(b) Rx(alpha) Tx(a) Rz(theta) Tz(d) in the "
            f"frame of its parent; the tool on link {n}, moved by joints "
            f"{', '.join(str(j + 1) for j in robot.path(n - 1))})"
            if robot.is_tree
            else "(each link: Rx(alpha) Tx(a) Rz(theta) Tz(d))"
        ),
        f"  gravity [{', '.join(_number(g) for g in robot.gravity)}] m/s^2 in the base frame",
        f"  file {robot.source_path}",
    ]
    for label, placement in (("base", robot.base), ("tool", robot.tool)):
        if not placement.is_identity:
            xyz = ", ".join(_number(v) for v in placement.xyz)
            rpy = ", ".join(_degrees(v) for v in placement.rpy)
            lines.append(f"  {label}: xyz [{xyz}] m, rpy [{rpy}] deg")
    if robot.urdf is not None and robot.urdf.tree:
        lines.append(f"  URDF tree, every moving joint modelled; fk is {robot.urdf.tip}'s pose")
    elif robot.urdf is not None:
        frozen = ", ".join(f"{name} = {value:g}" for name, value in robot.urdf.frozen)
        lines.append(
            f"  URDF chain to {robot.urdf.tip}" + (f"; frozen: {frozen}" if frozen else "")
        )
    links = dict(robot.urdf.frames) if robot.urdf is not None else {}
    for frame in robot.frames:
        xyz = ", ".join(_number(v) for v in frame.placement.xyz)
        rpy = ", ".join(_degrees(v) for v in frame.placement.rpy)
        urdf_link = f" (URDF link {links[frame.name]})" if frame.name in links else ""
        lines.append(
            f"  frame {frame.name}{urdf_link}: on link {frame.link}, xyz [{xyz}] m, rpy [{rpy}] deg"
        )
    headers = [
        "joint",
        "type",
        "a (m)",
        "alpha (deg)",
        "d (m)",
        "theta (deg)",
        "limits",
        "",
        "mass (kg)",
        "torque limit",
    ]
    rows = [_link_row(i, link) for i, link in enumerate(robot.links)]
    align = "llrrrrrlrr"
    if robot.is_tree:  # Khalil-Kleinfinger's parent, gamma and b after the joint type
        headers[2:2] = ["parent", "gamma (deg)", "b (m)"]
        for row, link, parent in zip(rows, robot.links, robot.parents, strict=True):
            row[2:2] = [str(parent + 1), _degrees(link.gamma), _number(link.b)]
        align = "llrrr" + align[2:]
    lines += ["", table(headers, rows, align)]
    lines.append("(q1, q2, ... are the joint variables; torque limits in N m, N for prismatic)")
    return "\n".join(lines)


def describe_tree(robot: Robot) -> str:
    """A URDF robot's tree: every link under the joint that moves it, the modelled chain,
    the frozen joints and the named frames marked."""
    assert robot.urdf is not None
    frozen = dict(robot.urdf.frozen)
    frames = {link: name for name, link in robot.urdf.frames}
    chain = set(robot.urdf.bodies) | {robot.urdf.tip}
    outline = tree_outline(robot.source_path)
    modelled = "the modelled tree's moving links" if robot.urdf.tree else "the modelled chain"
    lines = [f"URDF tree ({len(outline)} links; * {modelled}):"]
    for node in outline:
        notes = []
        if node.joint in frozen:
            notes.append(f"frozen at {frozen[node.joint]:g}")
        if node.link == robot.urdf.tip:
            notes.append("tip: fk")
        if node.link in frames:
            notes.append(f"frame: fk_{frames[node.link]}")
        joint = f"  ({node.kind} {node.joint})" if node.joint else ""
        mark = "*" if node.link in chain else " "
        note = f"  [{', '.join(notes)}]" if notes else ""
        lines.append(f"  {mark} {'  ' * node.depth}{node.link}{joint}{note}")
    return "\n".join(lines)


def describe_functions(entry: dict[str, Any]) -> str:
    """The manifest's functions: op counts by kind, form and stack bytes (double/float)."""
    headers = ["function", *OP_KINDS, "total", "form", "stack B (double/float)"]
    rows = []
    for name, f in sorted(entry["functions"].items()):
        stack = f.get("stack_bytes")
        stack_text = "-" if stack is None else f"{stack['double']}/{stack['float']}"
        ops = [str(f["ops"][k]) for k in (*OP_KINDS, "total")]
        rows.append([name, *ops, f.get("form") or "-", stack_text])
    lines = table(headers, rows, "l" + "r" * (len(OP_KINDS) + 1) + "lr").splitlines()
    measured = entry.get("stack_measured_with")
    note = f"stack frames measured with {measured}" if measured else "stack use not measured"
    only = entry.get("only")
    subset = f"; generated with --only {','.join(only)}" if only else ""
    return "\n".join([f"{len(rows)} generated functions ({note}{subset}):", *lines])


def _manifest(folder: Path) -> dict[str, Any]:
    path = folder / "manifest.json"
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InfoError(f"{path}: expected valid JSON ({exc})") from None
    return data if isinstance(data, dict) else {}


def _find(
    spec: str, folder: Path, tip: str | None = None, freeze: dict[str, float] | None = None
) -> tuple[Robot, dict[str, Any] | None]:
    manifest = _manifest(folder)
    as_path = Path(spec)
    if spec in manifest and not as_path.is_file():
        entry = manifest[spec]
        source = Path(entry.get("source", ""))
        if not source.is_file():
            raise InfoError(
                f"{spec}: its robot file {source} (from {folder / 'manifest.json'}) is not "
                "found; run from the folder it was generated in, or give the file's path"
            )
        urdf = entry.get("urdf") or {}
        frames = list((urdf.get("frames") or {}).values()) if urdf else None
        return load_robot_file(source, urdf.get("tip"), urdf.get("frozen"), frames), entry
    if as_path.is_file() or as_path.suffix in (".yaml", ".yml", ".urdf"):
        robot = load_robot_file(as_path, tip, freeze)
        return robot, manifest.get(robot.name)
    known = ", ".join(sorted(manifest)) or "none"
    raise InfoError(
        f"{spec!r} is neither a robot file nor a robot in {folder / 'manifest.json'} "
        f"(generated robots: {known})"
    )


def run(args: argparse.Namespace) -> int:
    try:
        robot, entry = _find(args.robot, args.generated, *urdf_options(args))
    except (InfoError, RobotFileError, ValueError) as exc:
        print(f"dhgen info: error: {exc}", file=sys.stderr)
        return 2
    parts = [describe_robot(robot)]
    if robot.urdf is not None:
        parts.append(describe_tree(robot))
    if entry is None:
        parts.append(f"not generated in {args.generated}/ (dhgen generate {robot.source_path})")
    else:
        source = Path(robot.source_path).read_bytes()
        if entry.get("sha256") != hashlib.sha256(source).hexdigest():
            parts.append(f"note: {robot.source_path} changed since it was generated")
        parts.append(describe_functions(entry))
    notes = skipped(robot)
    if notes:
        parts.append("\n".join(f"note: {note}" for note in notes))
    print("\n\n".join(parts))
    return 0
