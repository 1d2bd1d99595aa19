"""Command line: run every controller on every reference, write figures and summary tables."""

from __future__ import annotations

import argparse
from pathlib import Path

from sim.experiments import HEADER, run, table_rows
from sim.robot import DEFAULT_ROBOT, available_robots, load_robot


def main(argv: list[str] | None = None) -> int:
    """Parse the options, run the experiments, print the summary table and the reports."""
    parser = argparse.ArgumentParser(prog="python -m sim", description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("results/experiments"), help="folder")
    parser.add_argument("--quick", action="store_true", help="3 s runs, smaller workspace cloud")
    parser.add_argument(
        "--robot",
        choices=available_robots(),
        default=DEFAULT_ROBOT,
        help="generated robot to simulate (default %(default)s; the thesis' Cartesian "
        "references only for it)",
    )
    args = parser.parse_args(argv)
    outcome = run(args.out, quick=args.quick, robot=load_robot(args.robot))
    cells = [HEADER, *table_rows(outcome.rows)]
    widths = [max(len(row[i]) for row in cells) for i in range(len(HEADER) - 2)]
    for row in cells:
        fixed = "  ".join(c.ljust(w) for c, w in zip(row, widths, strict=False))
        print(f"{fixed}  {row[-2]}  [{row[-1]}]")
    print()
    for line in outcome.reports:
        print(line)
    print(f"\n{len(outcome.figures)} figures, summary.csv and summary.md in {args.out}")
    print(f"wall time {outcome.seconds:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
