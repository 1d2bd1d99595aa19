"""`python -m verify [ROBOT ...]`: run the harness, print one table, exit 1 on any failure."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from verify import (
    arm_angle_checks,
    checks,
    contract_checks,
    derivative_checks,
    dynamics_checks,
    free_joint_checks,
    ik_checks,
    ik_solve_checks,
    inverse_checks,
    model_checks,
    pruning_checks,
    redundancy_checks,
    samples,
    step_checks,
    task_space_checks,
)
from verify import reference as ref
from verify import reference_dynamics as rd
from verify.backends import (
    C_OPTIMISATION,
    Backend,
    CasadiBackend,
    CBackend,
    CompileError,
    NumpyBackend,
)
from verify.exact_numbers import Rounding
from verify.robot_data import NumericRobot, read_robot
from verify.urdf_data import read_urdf

BACKENDS = ("c-double", "c-float", "casadi", "numpy")


def make_backends(
    robot_name: str, generated: Path, names: tuple[str, ...], optimisation: str = C_OPTIMISATION
) -> list[Backend]:
    """The backends named (BACKENDS), in that order; the C ones compile the robot's code."""
    made: list[Backend] = []
    for name in BACKENDS:
        if name not in names:
            continue
        if name.startswith("c-"):
            made.append(CBackend(robot_name, generated / "c", name[2:], None, optimisation))
        elif name == "casadi":
            made.append(CasadiBackend(robot_name, generated / "python"))
        else:
            made.append(NumpyBackend(robot_name, generated / "python"))
    return made


def run(
    robot_name: str,
    generated: Path,
    entry: dict[str, Any],
    count: int,
    fd_count: int,
    backend_names: tuple[str, ...] = BACKENDS,
    optimisation: str = C_OPTIMISATION,
) -> list[checks.Row]:
    """All checks of one robot on every backend (or those named)."""
    source = entry["source"]
    snap = Rounding.from_manifest(entry)
    if source.lower().endswith(".urdf"):
        chain = entry.get("urdf") or {}
        selection = (chain.get("tip"), chain.get("frozen"), chain.get("frames"))
        tree = bool(chain.get("tree", False))
        robot = read_urdf(source, *selection, snap=snap, tree=tree)
        # the file's numbers as written: needed only when the generator snapped some
        as_written = read_urdf(source, *selection, tree=tree) if "snapped" in entry else robot
    else:
        robot = read_robot(source, snap)
        as_written = read_robot(source) if "snapped" in entry else robot
    manifest = entry["functions"]
    q_random = samples.random_configurations(robot, count)
    edges = samples.edge_configurations(robot)
    edge_q = np.vstack(list(edges.values()))
    q = np.vstack([q_random, edge_q])
    stretched = np.vstack([np.zeros((1, robot.n)), edge_q])  # zero even outside the limits
    labels = [f"sample {i}" for i in range(count)] + list(edges)
    singular = samples.rpy_singular_configurations(robot, 8)
    backends = make_backends(robot_name, generated, backend_names, optimisation)
    states = dynamics_checks.dynamic_states(robot, count)
    fd_states = {k: v[:fd_count] for k, v in states.items()}
    q_fall = edges["zero"] + np.where(robot.prismatic, 0.0, 0.1)
    singular_q = (
        inverse_checks.singular_configurations(robot, 16, "singularity_factors" in manifest)
        if "jacobian_inverse" in manifest
        else {}
    )
    rows = snap_change(as_written, robot, entry, q)
    task_singular = (
        task_space_checks.singular_configurations(
            robot, np.vstack([stretched, *singular_q.values()])
        )
        if any(f in manifest for f in task_space_checks.FUNCTIONS)
        else np.zeros((0, robot.n))
    )
    for backend in backends:
        rows += checks.against_reference(robot, backend, manifest, q, labels)
        rows += checks.singular_status(backend, manifest, singular)
        rows += checks.urdf_frames(robot, backend, manifest, q)
        rows += inverse_checks.against_reference(robot, backend, manifest, q)
        rows += inverse_checks.singular_status(robot, backend, manifest, singular_q)
        rows += redundancy_checks.against_reference(robot, backend, manifest, q)
        rows += redundancy_checks.singular_status(robot, backend, manifest, stretched)
        rows += ik_checks.check_ik(robot, backend, manifest, count)
        rows += ik_checks.wrist_singular(robot, backend, manifest)
        rows += ik_checks.solution_count(robot, backend, manifest, count)
        rows += arm_angle_checks.check_arm_angle_ik(robot, backend, manifest, count)
        rows += arm_angle_checks.solution_family(robot, backend, manifest, count)
        rows += free_joint_checks.check_free_joint_ik(robot, backend, manifest, count)
        rows += free_joint_checks.solution_count(robot, backend, manifest, count)
        rows += contract_checks.check_arguments(backend, manifest)
        if "ik_solve" in entry.get("solvers", {}) and backend.name != "CasADi":
            # C and numpy: the template-written solver is a loop, with no CasADi form
            signature = entry["solvers"]["ik_solve"]
            rows += ik_solve_checks.check_ik_solve(backend, signature, robot, count)
        if backend.precision == "double":
            rows += checks.finite_differences(
                robot, backend, manifest, q[:fd_count], labels[:fd_count]
            )
        rows += model_checks.against_reference(robot, backend, manifest, states)
        rows += pruning_checks.certified_bounds(robot, backend, manifest)
        rows += derivative_checks.check_derivatives(robot, backend, manifest, fd_states)
        rows += derivative_checks.check_rates(robot, backend, manifest, fd_states)
        rows += step_checks.check_steps(robot, backend, manifest, fd_states)
        rows += task_space_checks.check_task_space(
            robot, backend, manifest, fd_states, task_singular
        )
        rows += dynamics_checks.against_reference(robot, backend, manifest, states)
        if backend.name.startswith("C "):
            # the fall on the C code, double and float: the CasADi and numpy code print the
            # same program (against_reference checks their values on every backend), and in
            # double their drift matched C double's to every printed digit
            rows += dynamics_checks.energy_conservation(robot, backend, manifest, q_fall)
        if backend.precision == "double":
            rows += dynamics_checks.finite_difference_identities(
                robot, backend, manifest, fd_states
            )
    checked = {r.function for r in rows}
    # a subset (dhgen generate --only) may lack the functions a check compares against
    why = "no check" if "only" not in entry else "no check: it needs the full set generated"
    for function in sorted(set(manifest) - checked):
        rows.append(checks.Row(function, "all", "is checked by the harness", 1.0, 0.0, why))
    return rows


# The manifest records the largest change the snapped numbers make to fk, A and G over the
# generator's 256 configurations; the harness' own samples may see up to this multiple of it.
SNAP_MARGIN = 2


def snap_change(
    written: NumericRobot, snapped: NumericRobot, entry: dict[str, Any], q: np.ndarray
) -> list[checks.Row]:
    """How far the generated model (the file's numbers as the generator took them, by the
    manifest's rule) is from the file's numbers as written: within the manifest's record."""
    record = (entry.get("snapped") or {}).get("largest_change")
    if not record:
        return []

    def change_of(a: np.ndarray, b: np.ndarray) -> float:
        """max |a - b| over max(1, max |b|), both over all samples (the manifest's measure:
        relative to each sample's own G, an upright arm's would make it noise)."""
        return float(np.abs(a - b).max() / max(1.0, float(np.abs(b).max())))

    change = np.array(
        [
            float(checks.relative_error(ref.fk(snapped, q), ref.fk(written, q)).max()),
            change_of(rd.mass_matrix(snapped, q), rd.mass_matrix(written, q)),
            change_of(rd.gravity_torque(snapped, q), rd.gravity_torque(written, q)),
        ]
    )
    tolerance = SNAP_MARGIN * max(record.values()) + checks.TOL_DOUBLE
    where = f"{len(entry['snapped']['numbers'])} numbers snapped"
    return [
        checks.Row(
            "fk",
            "all",
            "snapped file vs as written (fk, A, G)",
            float(change.max()),
            tolerance,
            where,
        )
    ]


def format_rows(robot: str, rows: list[checks.Row], samples_used: int) -> str:
    lines = [
        f"{robot}: {samples_used} random in-limit configurations + edge cases",
        f"{'function':<18} {'backend':<9} {'check':<30} {'max error':>10} {'tol':>8}"
        "  result  worst at",
    ]
    for r in rows:
        verdict = "pass" if r.passed else "FAIL"
        lines.append(
            f"{r.function:<18} {r.backend:<9} {r.check:<30} {r.error:>10.2e} {r.tolerance:>8.0e}"
            f"  {verdict:<6}  {r.where}"
        )
    return "\n".join(lines)


def float_accuracy(rows: list[checks.Row]) -> str:
    """Per function, the largest error of the float C build over its checks with a nonzero
    tolerance (errors against the double reference, relative to the largest entry unless the
    check says otherwise), for the table's summary."""
    worst: dict[str, checks.Row] = {}
    for r in rows:
        better = r.function not in worst or r.error > worst[r.function].error
        if r.backend == "C float" and r.tolerance > 0 and better:
            worst[r.function] = r
    lines = ["float build accuracy (worst check per function):"]
    lines += [f"  {name:<24} {r.error:9.2e}  {r.check}" for name, r in sorted(worst.items())]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m verify", description=__doc__)
    parser.add_argument("robots", nargs="*", help="robot names (default: all in the manifest)")
    parser.add_argument("--generated", type=Path, default=Path("generated"))
    parser.add_argument("--samples", type=int, default=2000, help="random configurations per robot")
    parser.add_argument("--fd-samples", type=int, default=300, help="configurations for FD checks")
    parser.add_argument(
        "--backends",
        default=",".join(BACKENDS),
        help=f"comma-separated, of {', '.join(BACKENDS)} (default: all)",
    )
    parser.add_argument(
        "--c-optimisation",
        choices=("-O0", "-O1", "-O2", "-O3", "-Os"),
        default=C_OPTIMISATION,
        help="the C compiler's optimisation level, e.g. --c-optimisation=-O0 (default: "
        f"{C_OPTIMISATION}; the tests use -O0, which builds faster and computes the same values)",
    )
    args = parser.parse_args(argv)
    backend_names = tuple(b.strip() for b in args.backends.split(",") if b.strip())
    unknown = sorted(set(backend_names) - set(BACKENDS))
    if unknown or not backend_names:
        print(
            f"verify: error: --backends: unknown {', '.join(unknown) or '(none given)'}; "
            f"expected some of {', '.join(BACKENDS)}",
            file=sys.stderr,
        )
        return 2
    manifest = json.loads((args.generated / "manifest.json").read_text(encoding="utf-8"))
    names = args.robots or sorted(manifest)
    failed = 0
    for name in names:
        if name not in manifest:
            print(
                f"verify: error: {name!r} is not in {args.generated / 'manifest.json'}",
                file=sys.stderr,
            )
            return 2
        start = time.perf_counter()
        try:
            rows = run(
                name,
                args.generated,
                manifest[name],
                args.samples,
                args.fd_samples,
                backend_names,
                args.c_optimisation,
            )
        except CompileError as exc:
            print(f"verify: error: {exc}", file=sys.stderr)
            return 1
        print(format_rows(name, rows, args.samples))
        print(float_accuracy(rows))
        bad = [r for r in rows if not r.passed]
        failed += len(bad)
        print(
            f"{name}: {len(rows) - len(bad)} passed, {len(bad)} failed"
            f" ({time.perf_counter() - start:.1f} s)\n"
        )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
