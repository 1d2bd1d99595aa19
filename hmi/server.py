"""The HMI's HTTP server (stdlib ThreadingHTTPServer): the page's fixed set of static files,
three.js from node_modules, and the JSON API of hmi.api.

Only the files listed in FILES are ever served (no path is built from a request); bodies are
capped at 64 KiB and need a Content-Length; at most two simulations run at once.
"""

from __future__ import annotations

import json
import math
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, urlsplit

from hmi import api
from hmi.robots import ROOT
from hmi.validation import MAX_BODY

STATIC = Path(__file__).resolve().parent / "static"
THREE = ROOT / "node_modules" / "three"
FILES: dict[str, tuple[Path, str]] = {
    "/": (STATIC / "index.html", "text/html; charset=utf-8"),
    "/index.html": (STATIC / "index.html", "text/html; charset=utf-8"),
    "/style.css": (STATIC / "style.css", "text/css; charset=utf-8"),
    "/app.js": (STATIC / "app.js", "text/javascript; charset=utf-8"),
    "/scene.js": (STATIC / "scene.js", "text/javascript; charset=utf-8"),
    "/plots.js": (STATIC / "plots.js", "text/javascript; charset=utf-8"),
    "/vendor/three.module.js": (THREE / "build" / "three.module.js", "text/javascript"),
    "/vendor/three.core.js": (THREE / "build" / "three.core.js", "text/javascript"),
    "/vendor/OrbitControls.js": (
        THREE / "examples" / "jsm" / "controls" / "OrbitControls.js",
        "text/javascript",
    ),
}
MAX_SIMULATIONS = 2


def finite(value: Any) -> Any:
    """The value with every non-finite float replaced by None (JSON has no NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, list):
        return [finite(v) for v in value]
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    return value


class Handler(BaseHTTPRequestHandler):
    """One request: a static file, or an API call answered by hmi.api.handle."""

    server_version = "dhgen-hmi"
    timeout = 30  # s without data and the connection is dropped
    default_robot = "puma560"
    simulations = threading.BoundedSemaphore(MAX_SIMULATIONS)
    quiet = True

    def do_GET(self) -> None:
        """Static files and the GET endpoints."""
        url = urlsplit(self.path)
        if url.path.startswith("/api/"):
            self._api("GET", url.path, parse_qs(url.query), b"")
        elif url.path in FILES:
            self._file(*FILES[url.path])
        else:
            self._json(404, {"error": f"not found: {url.path[:80]}"})

    def do_POST(self) -> None:
        """The POST endpoints; the body must have a Content-Length of at most 64 KiB."""
        url = urlsplit(self.path)
        length = self.headers.get("Content-Length")
        if self.headers.get("Transfer-Encoding"):
            self.close_connection = True
            self._json(400, {"error": "chunked bodies are not accepted; send Content-Length"})
            return
        if length is None or not length.strip().isdigit():
            self.close_connection = True
            self._json(411, {"error": "a Content-Length header is required"})
            return
        if int(length) > MAX_BODY:
            self.close_connection = True
            self._json(413, {"error": f"request body larger than {MAX_BODY} bytes"})
            return
        raw = self.rfile.read(int(length))
        if url.path == "/api/simulate":
            if not self.simulations.acquire(blocking=False):
                self._json(503, {"error": "two simulations are running; try again"})
                return
            try:
                self._api("POST", url.path, parse_qs(url.query), raw)
            finally:
                self.simulations.release()
        else:
            self._api("POST", url.path, parse_qs(url.query), raw)

    def _other(self) -> None:
        """Every other method."""
        self._json(405, {"error": f"method {self.command} not allowed"})

    do_PUT = do_DELETE = do_PATCH = _other

    def _api(self, method: str, path: str, query: dict[str, list[str]], raw: bytes) -> None:
        """Answer an API request."""
        status, payload = api.handle(method, path, query, raw, self.default_robot)
        self._json(status, payload)

    def _json(self, status: int, payload: dict[str, Any]) -> None:
        """Send a JSON response."""
        data = json.dumps(finite(payload), allow_nan=False, separators=(",", ":")).encode()
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(data)

    def _file(self, path: Path, content_type: str) -> None:
        """Send one of the listed files (503 when three.js is not installed)."""
        try:
            data = path.read_bytes()
        except OSError:
            self._json(503, {"error": f"{path.name} missing: run `npm ci` (make view does)"})
            return
        self.send_response(200)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)

    def log_message(self, format: str, *args: Any) -> None:
        """Quiet unless the server was started with --verbose."""
        if not self.quiet:
            super().log_message(format, *args)


def make_server(robot: str, host: str, port: int, verbose: bool = False) -> ThreadingHTTPServer:
    """A server bound to (host, port) whose default robot is `robot` (port 0: any free one)."""
    handler = type("BoundHandler", (Handler,), {"default_robot": robot, "quiet": not verbose})
    server = ThreadingHTTPServer((host, port), handler)
    server.daemon_threads = True
    return server


def vendor_missing() -> list[str]:
    """The three.js files the page needs that are not installed."""
    return [
        url for url, (path, _) in FILES.items() if url.startswith("/vendor/") and not path.exists()
    ]
