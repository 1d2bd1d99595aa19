"""Output: the manifest record of a robot and the atomic write of a generated tree (all
files and the merged generated/manifest.json, or nothing)."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

from derive import __version__
from derive.optimise.ir import OP_KINDS
from derive.status import STATUS_CODES
from derive.targets.c import CONTROL_NEEDS, CONTROL_STEPS, IK_SOLVE, IK_SOLVE_NEEDS
from derive.targets.c.stack_usage import StackUsage
from derive.targets.render import Derived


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
    record: dict[str, Any] = {
        "source": derived.source,
        "sha256": source_bytes_sha256,
        "dhgen_version": __version__,
        "nq": robot.n,
        "convention": robot.convention,
        "status_codes": {k: v for k, (v, _) in STATUS_CODES.items()},
        "functions": functions,
        "controller_steps": _controller_steps(derived, sizes),
        "solvers": _solvers(derived, sizes),
        "stack_measured_with": None if stack is None else stack.measured_with,
        "stack_source_sha256": None if stack is None else stack.source_sha256,
    }
    if robot.snapped is not None:
        # the numbers taken as exact values and their effect, which the harness (checking
        # against the file's numbers as written) adds to its tolerances
        record["snapped"] = robot.snapped.record()
    if robot.urdf is not None:
        # what verify needs to read the same chain from the URDF
        record["urdf"] = {
            "tip": robot.urdf.tip,
            "frozen": dict(robot.urdf.frozen),
            "frames": dict(robot.urdf.frames),
        }
        if robot.urdf.tree:  # every moving joint, not the chain to the tip
            record["urdf"]["tree"] = True
        if robot.urdf.notes:  # how the file was read where it is not literal (warned)
            record["urdf"]["notes"] = list(robot.urdf.notes)
    return record


def _controller_steps(derived: Derived, sizes: dict[str, dict[str, int]]) -> dict[str, Any]:
    """The template-written controller steps (when gravity and inverse_dynamics are
    generated), each with its stack bytes when measured."""
    if not set(CONTROL_NEEDS) <= {f.spec.name for f in derived.functions}:
        return {}
    name = derived.robot.name
    return {
        step: {"stack_bytes": sizes[f"{name}_{step}"]} if f"{name}_{step}" in sizes else {}
        for step in CONTROL_STEPS
    }


def _solvers(derived: Derived, sizes: dict[str, dict[str, int]]) -> dict[str, Any]:
    """The template-written solvers (ik_solve when fk and jacobian0 are generated): signature,
    the functions each iteration calls and the stack bytes of its own frame."""
    if not set(IK_SOLVE_NEEDS) <= {f.spec.name for f in derived.functions}:
        return {}
    n = derived.robot.n
    entry: dict[str, Any] = {
        "inputs": [{"name": "T", "shape": [4, 4]}, {"name": "q_seed", "shape": [n]}],
        "outputs": [{"name": "q", "shape": [n], "dtype": "real"}],
        "returns_status": True,
        "calls": list(IK_SOLVE_NEEDS),
    }
    name = f"{derived.robot.name}_{IK_SOLVE}"
    if name in sizes:
        entry["stack_bytes"] = sizes[name]
    return {IK_SOLVE: entry}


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
        manifest = read_manifest(tree / "manifest.json")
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


def read_manifest(path: Path) -> dict[str, Any]:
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
