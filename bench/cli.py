"""`python -m bench`: measure every generated function of every robot in the manifest, the
PUMA 560 side by side with Pinocchio and CasADi's code generation; print and write tables."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from bench import (
    callgrind,
    cortex_m4,
    cortex_m4_timing,
    ik_solve,
    ilqr_m4,
    manifest,
    report,
    scaling,
    snapshot,
    urdf_survey,
)
from bench.build import BuildError
from bench.config import FULL, QUICK, REPO, Settings
from bench.pipeline import Run
from bench.system import machine


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """The command line."""
    parser = argparse.ArgumentParser(prog="python -m bench", description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer and shorter repetitions")
    parser.add_argument("--out", type=Path, default=REPO / "results" / "bench")
    parser.add_argument("--generated", type=Path, default=REPO / "generated")
    parser.add_argument("--robots", help="comma-separated robots (default: all in the manifest)")
    parser.add_argument("--functions", help="comma-separated functions (default: all)")
    parser.add_argument(
        "--compare", default="puma560", help="robot compared with Pinocchio and CasADi"
    )
    parser.add_argument("--no-pinocchio", action="store_true")
    parser.add_argument("--no-casadi", action="store_true")
    parser.add_argument("--no-numpy", action="store_true")
    parser.add_argument("--no-callgrind", action="store_true")
    parser.add_argument("--no-generation", action="store_true", help="skip timing the generator")
    parser.add_argument("--no-cortex-m4", action="store_true", help="skip the Cortex-M4F build")
    parser.add_argument(
        "--no-scaling", action="store_true", help="skip the n = 2..12 random-chain table"
    )
    parser.add_argument(
        "--no-ik-solve", action="store_true", help="skip ik_solve's solve rates and ikpy"
    )
    parser.add_argument(
        "--no-urdf-survey",
        action="store_true",
        help="skip reading every URDF of the example-robot-data package",
    )
    parser.add_argument(
        "--urdf-generate",
        action="store_true",
        help="also generate the package's URDFs of up to 9 joints (minutes)",
    )
    return parser.parse_args(argv)


def _selection(args: argparse.Namespace) -> dict[str, list[manifest.Function]]:
    """The robots and functions to measure, in manifest order."""
    robots = manifest.load(args.generated / "manifest.json")
    wanted = args.robots.split(",") if args.robots else list(robots)
    names = args.functions.split(",") if args.functions else None
    selection = {}
    for robot in wanted:
        functions = [f for n, f in robots[robot].items() if names is None or n in names]
        if functions:
            selection[robot] = functions
    if not selection:
        raise SystemExit("bench: no function selected")
    return selection


def _snapshot(args: argparse.Namespace) -> tuple[Path, list[str]]:
    """Copy the selected robots' generated files, retrying while the generator is writing them."""
    # a copy whose C op comments disagree with the manifest was taken mid-write: retry
    robots = manifest.load(args.generated / "manifest.json")
    wanted = args.robots.split(",") if args.robots else list(robots)
    unknown = [r for r in wanted if r not in robots]
    if unknown:
        raise SystemExit(f"bench: not in the manifest: {', '.join(unknown)}")
    destination = args.out / "work" / "generated"
    for attempt in range(3):
        copy = snapshot.take(args.generated, wanted, destination)
        functions = [f for r in wanted for f in manifest.load(copy / "manifest.json")[r].values()]
        stale = snapshot.mismatches(copy, functions)
        if not stale:
            return copy, []
        if attempt < 2:
            time.sleep(10)
    return copy, [f"generated/ changed while it was copied: op counts differ for {stale}"]


def manifest_json(generated: Path) -> dict[str, Any]:
    return dict(json.loads((generated / "manifest.json").read_text(encoding="utf-8")))


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and write bench.md and bench.json under --out."""
    args = parse_args(argv)
    settings: Settings = QUICK if args.quick else FULL
    start = time.perf_counter()
    args.out.mkdir(parents=True, exist_ok=True)
    args.generated, notes = _snapshot(args)
    selection = _selection(args)
    info = machine()
    out: Path = args.out
    run = Run(settings, args.generated, out, selection, args)
    run.notes.extend(notes)
    if not args.no_callgrind and not callgrind.available():
        run.notes.append("valgrind not found: no instruction counts")
        args.no_callgrind = True
    try:
        run.prepare()
        run.build()
    except BuildError as error:
        print(f"bench: build failed: {error}", file=sys.stderr)
        return 1
    results = run.measure(info)
    if cortex_m4.available() and not args.no_cortex_m4:
        functions = manifest_json(args.generated)[args.compare]["functions"]
        results["cortex_m4"] = cortex_m4.results(args.generated, args.compare, functions)
        results["cortex_m4"]["instructions"] = cortex_m4_timing.results(
            args.generated, args.compare, functions
        )
        if args.compare == "puma560":
            ilqr = ilqr_m4.run(args.generated)
            results["cortex_m4"]["ilqr"] = {
                "iterations": ilqr.iterations,
                "instructions_per_iteration": ilqr.instructions_per_iteration,
                "reached": ilqr.reached,
            }
    elif not args.no_cortex_m4:
        results["notes"].append(
            "arm-none-eabi-gcc or qemu-system-arm not found: no Cortex-M4F figures"
        )
    if not args.no_scaling:
        results["scaling"] = scaling.results(REPO)
    if not args.no_ik_solve:
        poses = (1000, 20) if args.quick else (ik_solve.POSES, ik_solve.IKPY_POSES)
        results["ik_solve"] = ik_solve.results(args.generated, REPO, list(selection), *poses)
    if not args.no_urdf_survey:
        survey = urdf_survey.results(REPO, args.urdf_generate)
        if survey is None:
            results["notes"].append("example-robot-data not installed: no URDF survey")
        else:
            results["urdf_survey"] = survey
    results["machine"]["load_end"] = machine()["load_start"]
    results["wall_s"] = time.perf_counter() - start
    text = report.markdown(results)
    print(text)
    (out / "bench.md").write_text(text, encoding="utf-8")
    (out / "bench.json").write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    print(f"bench: wrote {out / 'bench.md'} and {out / 'bench.json'} in {results['wall_s']:.0f} s")
    return 0
