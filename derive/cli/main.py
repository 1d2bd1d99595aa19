"""Command line: `dhgen COMMAND ...` (also `python -m derive COMMAND ...`).

Commands: generate, verify, info, new, import, view. The old form `dhgen ROBOT.yaml ... --out DIR`,
without a command word, is `dhgen generate`.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn

from derive import __version__
from derive.cli import generate as cli_generate
from derive.cli import info as cli_info
from derive.cli import new as cli_new
from derive.cli.generate import display_path, format_table
from derive.errors import RobotFileError
from derive.model.urdf import urdf_to_yaml

__all__ = ["display_path", "format_table", "main"]

DESCRIPTION = """\
dhgen turns a serial robot arm described by its Denavit-Hartenberg table and link inertias
(a small YAML file, see `dhgen new`) into exact symbolic models: dependency-free C99 for
firmware, CasADi functions and vectorised numpy functions (forward kinematics, Jacobians,
inverse kinematics, dynamics), and checks them against an independent reference.
"""

EPILOG = """\
a first session:
  dhgen new my_arm                          write robots/my_arm.yaml, a commented template
  dhgen generate robots/my_arm.yaml         derive it: generated/c, generated/python
  dhgen info my_arm                         its DH table and generated functions
  dhgen verify my_arm --samples 100         check the generated code numerically
  dhgen view my_arm                         draw and jog it in the browser

`dhgen COMMAND --help` explains each command.
"""

VERIFY_DESCRIPTION = """\
Run the verification harness on generated code: every function in the C (double and float),
CasADi and numpy backends against an independent numpy reference, finite differences,
singular configurations and argument checks. Prints one table per robot; the exit status is
1 when any check fails, 2 when a robot is not in DIR/manifest.json.
"""

VERIFY_EPILOG = """\
examples:
  dhgen verify                      every robot in generated/manifest.json (a few minutes)
  dhgen verify puma560 --samples 200
  dhgen verify my_arm --generated build/gen
"""

VIEW_DESCRIPTION = """\
Serve the HMI, a local web page on http://127.0.0.1:8560/ that draws the arm with its DH
frames, jogs it in joint and Cartesian space and runs simulated controllers. `dhgen view
--help` lists its options (--host, --port, --verbose).
"""


def _generate_parser(prog: str) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=prog,
        description=cli_generate.DESCRIPTION,
        epilog=cli_generate.EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    cli_generate.add_arguments(parser)
    return parser


def parser() -> argparse.ArgumentParser:
    """`dhgen` with one subparser per command."""
    raw = argparse.RawDescriptionHelpFormatter
    top = argparse.ArgumentParser(
        prog="dhgen", description=DESCRIPTION, epilog=EPILOG, formatter_class=raw
    )
    top.add_argument("--version", action="version", version=f"dhgen {__version__}")
    commands = top.add_subparsers(dest="command", metavar="COMMAND", required=True)

    def command(
        name: str,
        summary: str,
        description: str,
        epilog: str,
        add: Callable[[argparse.ArgumentParser], None],
    ) -> None:
        sub = commands.add_parser(
            name, help=summary, description=description, epilog=epilog, formatter_class=raw
        )
        add(sub)

    command(
        "generate",
        "derive a robot file and write C, CasADi and numpy code",
        cli_generate.DESCRIPTION,
        cli_generate.EPILOG,
        cli_generate.add_arguments,
    )
    command(
        "verify",
        "check the generated code against a reference",
        VERIFY_DESCRIPTION,
        VERIFY_EPILOG,
        _verify_arguments,
    )
    command(
        "info",
        "show a robot's DH table and its generated functions",
        cli_info.DESCRIPTION,
        cli_info.EPILOG,
        cli_info.add_arguments,
    )
    command(
        "new",
        "write a commented template robot file",
        cli_new.DESCRIPTION,
        cli_new.EPILOG,
        cli_new.add_arguments,
    )
    command(
        "import",
        "convert a URDF to a robot file (modified DH)",
        IMPORT_DESCRIPTION,
        "example:\n  dhgen import robots/urdf/ur5.urdf -o my_ur5.yaml",
        _import_arguments,
    )
    commands.add_parser(
        "view",
        help="serve the HMI page: draw, jog and simulate a robot",
        description=VIEW_DESCRIPTION,
        add_help=False,
    )
    return top


def _verify_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "robots", nargs="*", metavar="ROBOT", help="robot names (default: every generated one)"
    )
    parser.add_argument(
        "--samples",
        type=int,
        default=2000,
        metavar="N",
        help="random configurations per robot (default: 2000)",
    )
    parser.add_argument(
        "--fd-samples",
        type=int,
        default=300,
        metavar="N",
        help="configurations for the finite-difference checks (default: 300)",
    )
    parser.add_argument(
        "--backends",
        default="c-double,c-float,casadi,numpy",
        metavar="LIST",
        help="comma-separated backends to check: c-double, c-float, casadi, numpy (default: all)",
    )
    cli_info.add_generated_argument(parser)


IMPORT_DESCRIPTION = """\
Read a URDF (a tree of revolute, continuous, prismatic and fixed joints; its chain to --tip,
fixed joints merged into the link before them, the subtrees off the chain lumped with their
joints frozen) and write the equivalent robot file in modified DH, with
the URDF's joint variables, limits, inertias, damping and friction. `dhgen generate` also
reads a .urdf directly; the robot file is for editing (gravity, motor inertias) and review."""


def _import_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("urdf", type=Path, metavar="ROBOT.urdf", help="the URDF to convert")
    parser.add_argument(
        "-o", "--output", type=Path, metavar="FILE", help="write here (default: standard output)"
    )
    cli_generate.add_urdf_arguments(parser)
    cli_generate.add_frames_argument(parser)
    cli_generate.add_snap_argument(parser)


def import_urdf(args: argparse.Namespace) -> int:
    """The robot file of a URDF, to stdout or (atomically) to --output."""
    try:
        tip, freeze = cli_generate.urdf_options(args)
        frames = cli_generate.frame_option(args)
        text = urdf_to_yaml(args.urdf, tip, freeze, frames, snap=not args.no_snap)
    except ValueError as exc:
        print(f"dhgen import: error: {exc}", file=sys.stderr)
        return 2
    except RobotFileError as exc:
        print(f"dhgen import: error: {exc}", file=sys.stderr)
        return 2
    if args.output is None:
        sys.stdout.write(text)
        return 0
    partial = args.output.with_name(f".{args.output.name}.partial")
    partial.write_text(text, encoding="utf-8")
    partial.replace(args.output)
    print(f"wrote {args.output}")
    return 0


def verify(args: argparse.Namespace) -> int:
    """The harness (python -m verify) on DIR; 2 when there is nothing generated there."""
    manifest = args.generated / "manifest.json"
    if not manifest.is_file():
        print(f"dhgen verify: error: {manifest} not found: run dhgen generate", file=sys.stderr)
        return 2
    if args.samples < 1 or args.fd_samples < 1:
        print("dhgen verify: error: --samples and --fd-samples must be >= 1", file=sys.stderr)
        return 2
    from verify.__main__ import main as harness

    argv = [*args.robots, "--generated", str(args.generated), "--samples", str(args.samples)]
    fd = str(min(args.fd_samples, args.samples))
    return harness([*argv, "--fd-samples", fd, "--backends", args.backends])


def view(argv: list[str]) -> int:
    # the HMI imports generated/python as the package `generated`, from the checkout
    # (the `dhgen` script does not put the working directory on sys.path as -m does)
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    from hmi.cli import main as serve

    return serve(argv)


COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {
    "generate": cli_generate.run,
    "verify": verify,
    "info": cli_info.run,
    "new": cli_new.run,
    "import": import_urdf,
}


def main(argv: list[str] | None = None) -> int:
    """`dhgen COMMAND ...`; a first argument that is no command (a robot file, an option
    such as --out) is the old form of `dhgen generate`."""
    try:
        return _dispatch(sys.argv[1:] if argv is None else argv)
    except BrokenPipeError:
        # `dhgen info puma560 | head`: the reader left; stop quietly, as other tools do
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


def run_and_exit() -> NoReturn:
    """The `dhgen` and `python -m derive` entry: main(), then exit without tearing down the
    interpreter's objects one by one (after a generation, millions of them: a third of a
    second). The output streams are flushed first; every file is closed by then."""
    status = main()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


def _dispatch(args_in: list[str]) -> int:
    """Run the command that args_in names."""
    if not args_in:
        parser().print_help()
        return 2
    first = args_in[0]
    if first == "view":
        return view(args_in[1:])
    if first in COMMANDS or first in ("-h", "--help", "--version"):
        args = parser().parse_args(args_in)
        return COMMANDS[args.command](args)
    return cli_generate.run(_generate_parser("dhgen").parse_args(args_in))
