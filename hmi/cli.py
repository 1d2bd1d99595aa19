"""`dhgen view ROBOT` / `python -m hmi ROBOT`: start the HMI server and print its address."""

from __future__ import annotations

import argparse
import sys

from hmi.robots import available_robots
from hmi.server import make_server, vendor_missing

DEFAULT_PORT = 8560


def parser() -> argparse.ArgumentParser:
    """The command line: robot, --host, --port, --verbose."""
    robots = available_robots()
    p = argparse.ArgumentParser(
        prog="dhgen view", description="Serve the HMI page: draw, jog and simulate a robot."
    )
    default = "puma560" if "puma560" in robots else robots[0]
    p.add_argument("robot", nargs="?", default=default, help=f"one of {', '.join(robots)}")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=DEFAULT_PORT, help="port (0: any free port)")
    p.add_argument("--verbose", action="store_true", help="log every request to stderr")
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the server until Ctrl-C; 2 on a bad robot name or an address that cannot be bound."""
    args = parser().parse_args(argv)
    if args.robot not in available_robots():
        print(
            f"dhgen view: error: unknown robot {args.robot!r}; "
            f"available: {', '.join(available_robots())}",
            file=sys.stderr,
        )
        return 2
    if not 0 <= args.port <= 65535:
        print(f"dhgen view: error: port {args.port} out of range", file=sys.stderr)
        return 2
    try:
        server = make_server(args.robot, args.host, args.port, args.verbose)
    except OSError as error:
        print(f"dhgen view: error: cannot bind {args.host}:{args.port}: {error}", file=sys.stderr)
        return 2
    missing = vendor_missing()
    if missing:
        print(
            f"dhgen view: warning: three.js not installed ({missing[0]}): run `npm ci`",
            file=sys.stderr,
        )
    address, port = server.server_address[:2]
    host = address.decode() if isinstance(address, bytes | bytearray) else address
    shown = f"[{host}]" if ":" in host else host
    print(
        f"dhgen view: serving {args.robot} at http://{shown}:{port}/ (Ctrl-C to stop)", flush=True
    )
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
    return 0
